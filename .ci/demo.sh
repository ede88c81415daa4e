#!/usr/bin/env bash
# The README's run command: install what is missing, build Release, open ChainMailViewer on
# the default dataset (the MR head of insighttoolkit5-examples, built and ready to drag; with
# no display the same viewer runs under Xvfb, plays Data/viewer_moves.txt and saves
# out/viewer.png), then deform the shipped tissue phantom, the block, and a real MR brain scan
# with its atlas with the command-line tool, reporting what it did.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$root/.ci/install-deps.sh"
cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$root/build" --target chainmail ChainMailViewer
mkdir -p "$root/out"
cd "$root"
if [ -n "${DISPLAY:-}" ] && [ -z "${CI:-}" ]; then
  echo "ChainMailViewer on the default dataset (close the window to go on):"
  build/bin/ChainMailViewer || echo "ChainMailViewer exited with status $?"
else
  echo "No display: ChainMailViewer under Xvfb, scripted (--play Data/viewer_moves.txt):"
  xvfb-run -a -s "-screen 0 1600x1000x24" build/bin/ChainMailViewer --size 1400x860 \
    --play Data/viewer_moves.txt --screenshot out/viewer.png --quit
  echo "The viewer's window after the scripted drag: out/viewer.png"
fi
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
