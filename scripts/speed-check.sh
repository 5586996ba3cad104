#!/usr/bin/env bash
# Side-by-side wall time and peak memory of full-density calibrations (docs/benchmarks.md,
# "Full density"): each lpcal binary given calibrates the same scans in turn, REPS times,
# with the default configuration (uncertainty included); prints one line per run and the
# medians. A binary built from an older commit may not read today's configuration keys: it
# gets the configuration its own `simulate` writes (same seed, same scans file); with -s every
# binary gets the first one's (the same estimator, as far as the newer ones read the older
# keys with the older meaning: give the oldest first).
#
# Usage: scripts/speed-check.sh [-r REPS] [-p PRESETS] [-o DIR] [-s] LPCAL [LPCAL ...]
#   e.g. scripts/speed-check.sh /tmp/old/build/tools/lpcal build/tools/lpcal
# PRESETS: comma-separated simulator presets (default detection-only,paper).
set -euo pipefail
reps=2
presets=detection-only,paper
out=out/speed-check
same=0
while getopts "r:p:o:s" opt; do
  case $opt in
    r) reps=$OPTARG ;;
    p) presets=$OPTARG ;;
    o) out=$OPTARG ;;
    s) same=1 ;;
    *) exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[ $# -ge 1 ] || { echo "usage: $0 [-r REPS] [-p PRESETS] [-o DIR] LPCAL [LPCAL ...]" >&2; exit 2; }
command -v /usr/bin/time > /dev/null || { echo "needs /usr/bin/time (Debian package time)" >&2; exit 2; }
mkdir -p "$out"
bins=("$@")
summary="$out/summary.txt"
: > "$summary"
IFS=, read -r -a preset_list <<< "$presets"
for preset in "${preset_list[@]}"; do
  data="$out/$preset"
  # The scans from the last binary (the newest); each binary's own configuration.
  "${bins[-1]}" simulate --preset "$preset" --seed 1 --out-dir "$data" > /dev/null
  for b in "${!bins[@]}"; do
    "${bins[$b]}" simulate --preset "$preset" --seed 1 --out-dir "$data/cfg$b" \
      --scans "$data/cfg$b/unused-scans.json" > /dev/null
    rm -f "$data/cfg$b/unused-scans.json"
  done
  for rep in $(seq 1 "$reps"); do
    for b in "${!bins[@]}"; do
      tag="bin$b-rep$rep"
      cfg=$b
      [ "$same" = 1 ] && cfg=0
      /usr/bin/time -f "%e %M" -o "$data/$tag.time" "${bins[$b]}" calibrate \
        --scans "$data/scans.json" --config "$data/cfg$cfg/config.json" \
        --out "$data/$tag.json" > "$data/$tag.log" 2>&1 || true
      read -r wall kb < "$data/$tag.time"
      printf '%s %s bin%d rep%d: %s s wall, %d MiB peak\n' "$preset" "${bins[$b]}" "$b" "$rep" \
        "$wall" $((kb / 1024)) | tee -a "$summary"
    done
  done
done
python3 - "$summary" <<'EOF'
import collections, statistics, sys
runs = collections.defaultdict(list)
for line in open(sys.argv[1]):
    head, rest = line.split(": ")
    preset, binary, b, _ = head.split()
    wall = float(rest.split()[0]); mib = int(rest.split(",")[1].split()[0])
    runs[(preset, b, binary)].append((wall, mib))
print("\npreset            binary                                   median wall   peak")
for (preset, b, binary), v in runs.items():
    print(f"{preset:17s} {binary[-40:]:40s} {statistics.median(w for w, _ in v):9.1f} s {max(m for _, m in v):5d} MiB")
EOF
