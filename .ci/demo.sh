#!/usr/bin/env bash
# The README's run command: install what is missing, build Release, and deform the shipped
# tissue phantom (scripted drags, tissue table, pins, relaxation), reporting what it did.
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
echo "Deformed grids (with a Displacement array): out/phantom_deformed.vts, out/block_deformed.vts"
