#!/usr/bin/env bash
# The main job on the built-in example: builds lpcal, simulates the paper's set-up at full
# density (15 scans x 426 profiles, ~4.2 M points, detection noise and the paper's robot
# error), calibrates from the paper's Table A1 initial values and prints initial, final and
# true values side by side, and writes the calibration report (out/paper/report.html).
# Output in out/paper/.  PRESET=cnc|detection-only to change.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
OUT=${OUT:-out/paper}
PRESET=${PRESET:-paper}
mkdir -p "$OUT"
LPCAL=${BUILD_DIR:-build}/tools/lpcal
"$LPCAL" simulate --preset "$PRESET" --seed 1 --out-dir "$OUT"
set +e
"$LPCAL" calibrate --scans "$OUT/scans.json" --config "$OUT/config.json" \
  --out "$OUT/result.json" --truth "$OUT/truth.json" --report "$OUT/report.html"
rc=$?
set -e
"$LPCAL" reconstruct --scans "$OUT/scans.json" --calibration "$OUT/result.json" \
  --out "$OUT/cloud_plate.ply" --frame plate
exit $rc
