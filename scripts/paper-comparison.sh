#!/usr/bin/env bash
# Produces every figure of docs/paper-comparison.md: the paper's scenarios
# (examples/paper/scenarios/) on full-density simulations of its set-up, with the paper's
# robot (preset paper) and a CNC (preset cnc). About 45 minutes on 2 cores.
#   bash scripts/paper-comparison.sh [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
LPCAL=${BUILD_DIR:-build}/tools/lpcal
OUT=${1:-out/paper-comparison}
SC=examples/paper/scenarios
mkdir -p "$OUT"
for preset in paper cnc; do
  [[ -f "$OUT/$preset/scans.json" ]] ||
    "$LPCAL" simulate --preset "$preset" --seed 1 --out-dir "$OUT/$preset" 2>/dev/null
done
# Figure 9: DEV, skewness and kurtosis per set of optimized parameters (paper robot).
for s in fig9-A-extrinsics fig9-B-f-L-alpha fig9-C-all; do
  echo "== $s (paper robot)"
  "$LPCAL" calibrate --scans "$OUT/paper/scans.json" --config "$SC/$s.json" \
    --truth "$OUT/paper/truth.json" --out "$OUT/$s.result.json" --report "$OUT/$s.html" \
    --quiet | grep -E '^(DEV|deviations|converged|NOT)' || true
done
# Table 1: 8 calibrations of the same scans from hand-eye starts +-5 deg, +-7.5 mm.
for s in table1-1-all table1-2-without-cU-cV-theta table1-3-without-cU-cV-theta-k2-p1; do
  echo "== $s: 8 starts (paper robot)"
  "$LPCAL" montecarlo --mode starts --preset paper --profiles 426 --runs 8 --config "$SC/$s.json" \
    --out "$OUT/$s.starts.json" 2>/dev/null || true
done
# Noise realizations (Figure 12's repetitions) and set-ups with the hand-eye changed (Table 2).
echo "== noise realizations, paper robot, 20 runs"
"$LPCAL" montecarlo --mode noise --preset paper --profiles 426 --runs 20 \
  --out "$OUT/noise-paper.json" 2>/dev/null || true
echo "== hand-eye changed, paper robot, 5 set-ups"
"$LPCAL" montecarlo --mode hand-eye --preset paper --profiles 426 --runs 5 \
  --out "$OUT/hand-eye-paper.json" 2>/dev/null || true
# Robot against CNC with the project's default set, the GUM budget in each result.
for preset in paper cnc; do
  echo "== default set, $preset"
  "$LPCAL" calibrate --scans "$OUT/$preset/scans.json" --config "$OUT/$preset/config.json" \
    --truth "$OUT/$preset/truth.json" --out "$OUT/$preset.result.json" \
    --report "$OUT/$preset.html" --quiet | grep -E '^(DEV|deviations|converged|NOT)' || true
done
# Table 3: a second plate, turned 90 deg about Z_B, located with the calibration.
[[ -f "$OUT/second/scans.json" ]] ||
  "$LPCAL" simulate --preset paper --seed 2 --plate-pose 700,900,-239.7,0.8,-0.3,90.5 \
    --out-dir "$OUT/second" 2>/dev/null
echo "== locate the second plate"
"$LPCAL" locate --scans "$OUT/second/scans.json" --calibration "$OUT/paper.result.json" \
  --config "$OUT/second/config.json" --truth "$OUT/second/truth.json" \
  --out "$OUT/second.located.json" --quiet || true
python3 scripts/paper-comparison-tables.py "$OUT"
