#!/usr/bin/env bash
# Reproduces docs/validation.md: for each simulator preset, simulates the paper's set-up at full
# density (15 x 426 profiles, ~4.2 M points), calibrates from Table A1 (theta, cU, cV, k2, dU,
# dV fixed at the truth), compares with the truth, and benchmarks one calibration.
# Usage: scripts/validate.sh [seed]      (takes ~3 minutes on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
SEED=${1:-1}
LPCAL=${BUILD_DIR:-build}/tools/lpcal
[ -x "$LPCAL" ] || bash scripts/build.sh
OUT=${OUT:-out/validate}
for preset in detection-only cnc paper; do
  dir="$OUT/$preset-seed$SEED"
  mkdir -p "$dir"
  echo "=== $preset, seed $SEED"
  "$LPCAL" simulate --preset "$preset" --seed "$SEED" --out-dir "$dir" 2>&1 | tail -2
  rc=0
  "$LPCAL" calibrate --scans "$dir/scans.json" --config "$dir/config.json" \
    --out "$dir/result.json" --quiet > "$dir/calibrate.txt" || rc=$?
  grep -E "^DEV|iterations in|converged|warning" "$dir/calibrate.txt"
  echo "exit code $rc"
  "$LPCAL" compare --result "$dir/result.json" --reference "$dir/truth.json" | \
    grep -E "^(f|alpha|L|k1|p1|p2) |largest|DEV"
done
echo "=== bench (detection-only, full density)"
"$LPCAL" bench --single --scans "$OUT/detection-only-seed$SEED/scans.json" \
  --config "$OUT/detection-only-seed$SEED/config.json"
