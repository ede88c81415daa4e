#!/usr/bin/env bash
# The pictures of Documentation/UserGuide.md: the real ChainMailViewer driven by --play and
# --screenshot under Xvfb, so that they stay current. Usage (after building):
#   bash Testing/Scripts/userguide_screenshots.sh [BUILD_DIR]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${1:-$root/build}
viewer="$build/bin/ChainMailViewer"
out="$root/Documentation/images"
mkdir -p "$out"
cd "$root"
run() {
  xvfb-run -a -s "-screen 0 1600x1000x24" "$viewer" --size 1400x860 --quit "$@"
}
scan=$(dpkg -L insighttoolkit5-examples 2>/dev/null | grep 'KmeansTest_T1UCharRaw.nii.gz$' | head -1)

run --panel data --screenshot "$out/viewer_start.png"
run --panel deform --play Data/viewer_moves.txt --screenshot "$out/viewer_dragged.png"
run --panel deform --color displacement --play Data/viewer_moves.txt \
  --screenshot "$out/viewer_displacement.png"
run --panel tissues --screenshot "$out/viewer_tissues.png"
run --panel build --stride 2 --screenshot "$out/viewer_stride2.png"
if [ -n "$scan" ]; then
  run "$scan" --panel segment --screenshot "$out/viewer_scan_only.png"
fi
echo "Pictures in $out:"
ls -1 "$out"
