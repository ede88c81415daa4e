#!/usr/bin/env bash
# The README's run command: install what is missing, build Release, and deform the shipped
# tissue phantom (scripted drags, tissue table, pins, relaxation), the block, and a real MR
# brain scan with its atlas, reporting what it did.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$root/.ci/install-deps.sh"
cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$root/build" --target chainmail
mkdir -p "$root/out"
cd "$root"
echo "chainmail deform Data/phantom.vts (tissue table Data/tissues/abdomen.json):"
build/bin/chainmail deform Data/phantom.vts -o out/phantom_deformed.vts \
  --moves Data/phantom_moves.txt --labels Label --tissues Data/tissues/abdomen.json \
  --pinned Pinned --relax 2 --release-relax 200 --stats
echo "chainmail deform Data/block.vts (uniform soft tissue, bottom face pinned):"
build/bin/chainmail deform Data/block.vts -o out/block_deformed.vts \
  --moves Data/block_moves.txt --pinned Pinned --stats
brain=/usr/share/mricron/templates
if [ -f "$brain/ch2.nii.gz" ] && [ -f "$brain/aal.nii.gz" ]; then
  echo "chainmail deform the Colin27 brain scan with the AAL atlas (mricron-data):"
  build/bin/chainmail info "$brain/ch2.nii.gz" --labels "$brain/aal.nii.gz" | head -8
  build/bin/chainmail deform "$brain/ch2.nii.gz" --labels "$brain/aal.nii.gz" \
    --tissues Data/tissues/aal_brain.json --crop labels --stride 2 \
    -o out/brain_deformed.vts --moves Data/brain_moves.txt \
    --deformed-image out/brain_deformed.nii.gz --stats
  echo "Deformed brain: out/brain_deformed.vts (grid), out/brain_deformed.nii.gz (resampled scan)"
else
  echo "mricron-data's Colin27 brain is missing; skipped the scan demo"
fi
echo "Deformed grids (with a Displacement array): out/phantom_deformed.vts, out/block_deformed.vts"
