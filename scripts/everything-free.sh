#!/usr/bin/env bash
# Reproduces docs/model.md, "The gauge": every parameter free against the default
# configuration, side by side on the same scans (the paper preset), the wall time of each
# calibration, whether it converged, and what the solve held.
# Usage: scripts/everything-free.sh [profiles per scan] [seed]   (default 426, the full
# density: ~2 minutes on 2 cores; 40: ~15 s)
set -euo pipefail
cd "$(dirname "$0")/.."
PROFILES=${1:-426}
SEED=${2:-1}
LPCAL=${BUILD_DIR:-build}/tools/lpcal
[ -x "$LPCAL" ] || bash scripts/build.sh
OUT=${OUT:-out/everything-free}/p$PROFILES-s$SEED
mkdir -p "$OUT"
"$LPCAL" simulate --preset paper --seed "$SEED" --profiles "$PROFILES" --out-dir "$OUT" 2>&1 |
  tail -1
# Every parameter of the image_v model free (sx, sz belong to sensor_xz scans).
python3 - "$OUT/config.json" "$OUT/config-free.json" <<'EOF'
import json, sys
c = json.load(open(sys.argv[1]))
for name, p in c["parameters"].items():
    if isinstance(p, dict) and name not in ("sx", "sz"):
        p["optimize"] = True
json.dump(c, open(sys.argv[2], "w"), indent=1)
EOF
for run in default free; do
  config="$OUT/config.json"
  [ "$run" = free ] && config="$OUT/config-free.json"
  start=$(date +%s.%N)
  rc=0
  "$LPCAL" calibrate --scans "$OUT/scans.json" --config "$config" --out "$OUT/$run.json" \
    --truth "$OUT/truth.json" --quiet > "$OUT/$run.txt" 2>&1 || rc=$?
  end=$(date +%s.%N)
  printf '%-8s wall %6.1f s  exit %d  ' "$run" "$(echo "$end - $start" | bc)" "$rc"
  python3 - "$OUT/$run.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
s = r["solver"]
held = ", ".join("%s (%s, %.2g)" % (h["parameter"], "null" if h["null"] else "near",
                                    h["relative_singular_value"]) for h in s["gauge"])
print("converged %s  DEV %.5f mm  iterations %d  held: %s" % (
    r["status"]["converged"], r["dev_mm"], s["iterations"], held or "none"))
EOF
done
