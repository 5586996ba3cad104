#!/usr/bin/env bash
# The lpcal executable end to end at small size: simulate -> calibrate -> reconstruct, exit
# codes (0 ok, 1 not converged, 2 bad input/usage), and messages for bad input.
set -u
LPCAL=$1
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
ran=" "  # the commands run so far (every one of lpcal --help must be)
expect_exit() {  # expected_code description command...
  local want=$1 what=$2; shift 2
  [ "$1" = "$LPCAL" ] && [ $# -ge 2 ] && ran="$ran$2 "
  "$@" >"$WORK/out" 2>"$WORK/err"; local got=$?
  [ "$got" -eq "$want" ] || { cat "$WORK/out" "$WORK/err"; fail "$what: exit $got, expected $want"; }
}
expect_msg() {  # pattern description
  grep -q -- "$1" "$WORK/err" || { cat "$WORK/err"; fail "$2: message lacks '$1'"; }
}

expect_exit 0 "simulate" "$LPCAL" simulate --preset detection-only --profiles 20 --out-dir "$WORK"
for f in scans.json truth.json config.json; do [ -s "$WORK/$f" ] || fail "simulate did not write $f"; done
# A 6-axis arm's error (model/arm.h): its cell recorded in the truth; its flags on another
# preset are a usage error.
expect_exit 0 "simulate arm" "$LPCAL" simulate --preset arm --profiles 3 --cell-seed 4 \
  --out-dir "$WORK/arm"
grep -q '"cell_seed": 4' "$WORK/arm/truth.json" || fail "simulate arm: no cell in the truth"
expect_exit 2 "simulate cell-seed on paper" "$LPCAL" simulate --preset paper --cell-seed 4 \
  --out-dir "$WORK/arm2"
expect_msg "apply to --preset arm only" "simulate cell-seed on paper"
expect_exit 0 "calibrate" "$LPCAL" calibrate --scans "$WORK/scans.json" --config "$WORK/config.json" \
  --out "$WORK/result.json" --truth "$WORK/truth.json"
grep -q '"format": "lpcal-result/1"' "$WORK/result.json" || fail "result format"
grep -q '"converged": true' "$WORK/result.json" || fail "result not converged"
grep -q "final-truth" "$WORK/out" || fail "calibrate did not print the truth column"
grep -Eq '^f +mm +[0-9.]+ +[0-9.]+ +[0-9.e-]+ ' "$WORK/out" || fail "calibrate did not print f's std"
grep -q "stage 1/" "$WORK/err" || fail "no progress on stderr"
grep -q '"robot_frames": {' "$WORK/result.json" || fail "result without robot_frames"
grep -Eq '^tool: X [0-9.-]+  Y ' "$WORK/out" || fail "calibrate did not print the tool frame"
expect_exit 0 "reconstruct" "$LPCAL" reconstruct --scans "$WORK/scans.json" \
  --calibration "$WORK/result.json" --out "$WORK/cloud.ply"
head -c 200 "$WORK/cloud.ply" | grep -q "format binary_little_endian 1.0" || fail "ply header"
# "value": "auto" for both poses (../FORMATS.md): found from the data, the same minimum; the
# start is printed and recorded.
sed -E '/"(X|Y|Z|RX|RY|RZ)_(SZ|BR)": \{/,/\}/s/"value": [-0-9.e]+/"value": "auto"/' \
  "$WORK/config.json" > "$WORK/auto.json"
[ "$(grep -c '"value": "auto"' "$WORK/auto.json")" = 12 ] || fail "auto config not made"
expect_exit 0 "calibrate auto" "$LPCAL" calibrate --scans "$WORK/scans.json" --config "$WORK/auto.json" \
  --out "$WORK/result-auto.json"
grep -q "start: hand-eye auto, plate auto" "$WORK/out" || fail "auto start not printed"
grep -q "found hand-eye  X_SZ..RZ_SZ" "$WORK/out" || fail "found hand-eye not printed"
grep -q '"hand_eye": "auto"' "$WORK/result-auto.json" || fail "auto start not recorded"
grep -q '"dev_mm": '"$(grep -o '"dev_mm": [0-9.]*' "$WORK/result.json" | head -1 | cut -c11-15)" \
  "$WORK/result-auto.json" || fail "auto start ended at another DEV"
sed -E '/"RZ_SZ": \{/,/\}/s/"value": "auto"/"value": -130/' "$WORK/auto.json" > "$WORK/auto5.json"
expect_exit 2 "auto on five" "$LPCAL" calibrate --scans "$WORK/scans.json" --config "$WORK/auto5.json" \
  --out "$WORK/r-auto5.json"
grep -q 'goes on all six parameters of a pose or on none' "$WORK/err" || fail "auto on five not named"
[ ! -e "$WORK/r-auto5.json" ] || fail "refused auto config wrote a result"
# plan: the poses of the scans, the configuration's nominal cell; a predicted std per free
# parameter; an "auto" configuration has no nominal cell: refused, nothing written.
expect_exit 0 "plan" "$LPCAL" plan --scans "$WORK/scans.json" --config "$WORK/config.json" \
  --out "$WORK/plan.json"
grep -q '"format": "lpcal-plan/1"' "$WORK/plan.json" || fail "plan: not lpcal-plan/1"
grep -Eq '^f +mm +[0-9.e-]+' "$WORK/out" || fail "plan did not print f's std"
# plan --propose: N scans within the limits, written as a plan; simulate --plan makes exactly
# those scans (their count, ids and profiles).
expect_exit 0 "plan propose" "$LPCAL" plan --config "$WORK/config.json" --propose 4 --profiles 5 \
  --tilt-max 10 --out "$WORK/proposed.json"
grep -q "the criterion: geometric mean" "$WORK/out" || fail "plan --propose printed no criterion"
expect_exit 0 "simulate plan" "$LPCAL" simulate --preset detection-only --plan "$WORK/proposed.json" \
  --out-dir "$WORK/proposed"
[ "$(grep -c '"id": ' "$WORK/proposed/scans.json")" = 4 ] || fail "simulate --plan: not 4 scans"
grep -q "simulating the 4 scans of" "$WORK/err" || fail "simulate --plan did not say so"
# A plan as --scans: its poses alone, the same prediction as when it was proposed.
expect_exit 0 "plan of a plan" "$LPCAL" plan --scans "$WORK/proposed.json" --config "$WORK/config.json" \
  --out "$WORK/replanned.json"
# (The poses pass through the file's numbers: 1e-9 relative is far above their rounding.)
f1=$(grep -o '"f": [-0-9.e]*' "$WORK/proposed.json" | head -1 | cut -c6-)
f2=$(grep -o '"f": [-0-9.e]*' "$WORK/replanned.json" | head -1 | cut -c6-)
awk -v a="$f1" -v b="$f2" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(a > 0 && d <= 1e-9 * a) }' \
  || fail "plan of a plan: f's std $f2, proposed $f1"
# Scans from a pipe: read once (only a regular file is looked into for a plan), the same
# prediction as from the file; a plan through a pipe is refused as the wrong format.
expect_exit 0 "plan from a pipe" bash -c "cat '$WORK/scans.json' | '$LPCAL' plan --scans /dev/stdin \
  --config '$WORK/config.json' --out '$WORK/plan-pipe.json'"
f3=$(grep -o '"f": [-0-9.e]*' "$WORK/plan.json" | head -1 | cut -c6-)
f4=$(grep -o '"f": [-0-9.e]*' "$WORK/plan-pipe.json" | head -1 | cut -c6-)
[ -n "$f3" ] && [ "$f3" = "$f4" ] || fail "plan from a pipe: f's std $f4, from the file $f3"
expect_exit 2 "plan of a piped plan" bash -c "cat '$WORK/proposed.json' | '$LPCAL' plan \
  --scans /dev/stdin --config '$WORK/config.json' --out '$WORK/plan-pipe2.json'"
expect_msg 'plan file given as scans' "plan of a piped plan"
[ ! -e "$WORK/plan-pipe2.json" ] || fail "refused piped plan wrote a file"
expect_exit 2 "simulate plan profiles" "$LPCAL" simulate --plan "$WORK/proposed.json" --profiles 5 \
  --out-dir "$WORK/proposed2"
expect_msg "do not apply with --plan" "simulate plan profiles"
expect_exit 2 "plan propose with scans" "$LPCAL" plan --config "$WORK/config.json" --propose 4 \
  --scans "$WORK/scans.json" --out "$WORK/proposed3.json"
expect_msg "takes no --scans" "plan propose with scans"
expect_exit 2 "plan auto" "$LPCAL" plan --scans "$WORK/scans.json" --config "$WORK/auto.json" \
  --out "$WORK/plan-auto.json"
expect_msg 'a plan needs their nominal values' "plan auto"
[ ! -e "$WORK/plan-auto.json" ] || fail "refused plan wrote a file"
expect_exit 0 "init-config auto" "$LPCAL" init-config --auto-start both --out "$WORK/init-auto.json"
[ "$(grep -c '"value": "auto"' "$WORK/init-auto.json")" = 12 ] || fail "init-config --auto-start"
expect_exit 2 "init-config bad auto" "$LPCAL" init-config --auto-start some --out "$WORK/init-bad.json"
expect_msg "must be hand-eye, plate, both or none" "init-config --auto-start some"
# A result is accepted as a configuration (warm start).
expect_exit 0 "calibrate from result" "$LPCAL" calibrate --scans "$WORK/scans.json" \
  --config "$WORK/result.json" --out "$WORK/result2.json" --quiet

# The paper's optimizer, and the Powell/LM benchmark in its smoke mode.
expect_exit 0 "calibrate powell" "$LPCAL" calibrate --scans "$WORK/scans.json" --config "$WORK/config.json" \
  --out "$WORK/powell.json" --solver powell --reduction 32x4
grep -q '"method": "powell"' "$WORK/powell.json" || fail "powell result method"
grep -q "powell local minimization 1/" "$WORK/err" || fail "no powell progress on stderr"
expect_exit 0 "bench quick" "$LPCAL" bench --scans "$WORK/scans.json" --config "$WORK/config.json" \
  --truth "$WORK/truth.json" --out "$WORK/bench.json" --quick --reductions 32x8 --repetitions 2
grep -q '"format": "lpcal-bench/1"' "$WORK/bench.json" || fail "bench format"
grep -q "<svg" "$WORK/bench.svg" || fail "bench plot"
grep -q "32x8: Powell/LM median wall time" "$WORK/out" || fail "bench table lacks the time ratio"
grep -q "\[4/4\] 32x8 powell" "$WORK/err" || fail "bench progress"
expect_exit 0 "bench single" "$LPCAL" bench --single --scans "$WORK/scans.json" --config "$WORK/config.json"
grep -q "peak memory" "$WORK/out" || fail "bench --single"
# The per-stage table (one row per stage after its header) and the floor line.
grep -q "^stage .*resid s .*jacob s" "$WORK/out" || fail "bench --single: no stage table"
grep -Eq "^0 +[0-9.]+ +[0-9]+ +[0-9]+" "$WORK/out" || fail "bench --single: no stage row"
grep -Eq "^floor .*Jacobian [0-9.]+ s \([0-9]+ ns\)" "$WORK/out" || fail "bench --single: no floor"
# The basin: one near start here (a far one costs up to a minute; docs/benchmarks.md). Its
# farthest parameter lies 3.09 std out (k1; 18 free parameters on 20 profiles), so "within 10"
# judges the run, not the tail of the std.
expect_exit 0 "bench basin" "$LPCAL" bench --basin --starts 1 --rotation-spread 2 --translation-spread 3 \
  --within 10 --scans "$WORK/scans.json" --config "$WORK/config.json" --truth "$WORK/truth.json"
grep -q "basin: 1 of 1 starts reached the truth (every free parameter within 10 reported std)" "$WORK/out" ||
  fail "bench --basin summary"
grep -q "starts within +-2 deg / +-3 mm (hand-eye, plate)" "$WORK/out" || fail "bench --basin spreads"
for mode in single basin; do  # they write no file: --out is refused, not ignored
  expect_exit 2 "bench $mode --out" "$LPCAL" bench --$mode --scans "$WORK/scans.json" \
    --config "$WORK/config.json" --truth "$WORK/truth.json" --out "$WORK/b.json"
  expect_msg "--$mode prints its table on stdout and writes none" "bench $mode --out"
  [ -e "$WORK/b.json" ] && fail "bench $mode --out wrote a file"
done
expect_exit 2 "basin without truth" "$LPCAL" bench --basin --scans "$WORK/scans.json" --config "$WORK/config.json"
expect_msg "--basin needs --truth" "basin without truth"
expect_exit 2 "basin bad pose" "$LPCAL" bench --basin --poses hand-eye,flange --scans "$WORK/scans.json" \
  --config "$WORK/config.json" --truth "$WORK/truth.json"
expect_msg '--poses: "flange" is not hand-eye or plate' "basin bad pose"
expect_exit 2 "unknown solver" "$LPCAL" calibrate --scans "$WORK/scans.json" --config "$WORK/config.json" \
  --out "$WORK/r6.json" --solver newton
expect_msg '--solver must be "lm" or "powell" (is "newton")' "unknown solver"
expect_exit 2 "bad reduction list" "$LPCAL" bench --scans "$WORK/scans.json" --config "$WORK/config.json" \
  --out "$WORK/b2.json" --reductions 16x8,0x4
expect_msg "reduction must look like 16x8" "bad reduction list"

# Interrupted runs: SIGINT stops cleanly (exit 130, nothing written, the old result intact);
# SIGKILL cannot tear the result (it is renamed into place whole).
cp "$WORK/result.json" "$WORK/keep.json"
"$LPCAL" calibrate --scans "$WORK/scans.json" --config "$WORK/config.json" --solver powell \
  --out "$WORK/result.json" >"$WORK/out" 2>"$WORK/err" &
pid=$!
for _ in $(seq 300); do  # until the solve runs (its first progress line), at most 30 s
  grep -q "local minimization" "$WORK/err" && break; sleep 0.1
done
kill -INT $pid; wait $pid; code=$?
[ "$code" -eq 130 ] || { cat "$WORK/err"; fail "SIGINT: exit $code, expected 130"; }
expect_msg "interrupted; nothing written" "SIGINT"
cmp -s "$WORK/result.json" "$WORK/keep.json" || fail "SIGINT changed the old result"
"$LPCAL" calibrate --scans "$WORK/scans.json" --config "$WORK/config.json" --solver powell \
  --out "$WORK/result.json" --quiet >/dev/null 2>&1 &
pid=$!; sleep 1.5; kill -KILL $pid; wait $pid 2>/dev/null
cmp -s "$WORK/result.json" "$WORK/keep.json" || fail "SIGKILL changed or tore the old result"
rm -f "$WORK"/.result.json.tmp-* "$WORK"/*tmp-*  # what a killed writer may leave: never the result

# Reruns are identical: the result without its timing object, byte for byte.
for n in 1 2; do
  expect_exit 0 "rerun $n" "$LPCAL" calibrate --scans "$WORK/scans.json" --config "$WORK/config.json" \
    --out "$WORK/same.json" --quiet --threads 2
  sed '/"timing": {/,$d' "$WORK/same.json" > "$WORK/same$n.txt"
done
cmp -s "$WORK/same1.txt" "$WORK/same2.txt" || fail "two identical runs gave different results"
# The scans' SHA-256 (taken beside the parse, tools/common.cc) against coreutils' sha256sum.
sum=$(sha256sum "$WORK/scans.json" | cut -d' ' -f1)
grep -q "\"scans_sha256\": \"$sum\"" "$WORK/same.json" || fail "the scans' SHA-256 is not sha256sum's"
# The revision recorded is the tree's at the last build (cmake/GitRevision.cmake), not the
# one at the last configure: HEAD, "-dirty" if a tracked file was edited.
SRC=$(cd "$(dirname "$0")/.." && pwd)
if head=$(git -C "$SRC" rev-parse --short=12 HEAD 2>/dev/null); then
  grep -q "\"git_revision\": \"$head\(-dirty\)\?\"" "$WORK/same.json" ||
    fail "git_revision is not HEAD $head: $(grep -o '"git_revision": "[^"]*"' "$WORK/same.json")"
fi

# Usage and input errors: exit 2, a message, no output file.
expect_exit 2 "no command" "$LPCAL"
expect_exit 2 "unknown command" "$LPCAL" frobnicate
expect_exit 2 "unknown flag" "$LPCAL" calibrate --scan x
expect_msg "unknown flag --scan" "unknown flag"
expect_exit 2 "missing flag" "$LPCAL" calibrate --scans "$WORK/scans.json"
expect_msg "--config is required" "missing flag"
expect_exit 0 "help" "$LPCAL" calibrate --help
echo '{"format": "lpcal-scans/1", "image": {"width": 3}, "scans": [{"id": "s", "poses": [[0,0,0,0,0,0]], "profiles": [[1,2]]}]}' > "$WORK/bad.json"
expect_exit 2 "bad scans" "$LPCAL" calibrate --scans "$WORK/bad.json" --config "$WORK/config.json" --out "$WORK/r3.json"
expect_msg 'bad.json: scans\[0\] (id "s"): profiles\[0\]: has 2 values, expected 3' "bad scans"
[ ! -e "$WORK/r3.json" ] || fail "an output was written for bad input"
head -c 1000 "$WORK/scans.json" > "$WORK/truncated.json"
expect_exit 2 "truncated scans" "$LPCAL" calibrate --scans "$WORK/truncated.json" --config "$WORK/config.json" --out "$WORK/r4.json"
expect_msg "not valid JSON" "truncated"
expect_exit 2 "overwrite input" "$LPCAL" calibrate --scans "$WORK/scans.json" --config "$WORK/config.json" --out "$WORK/scans.json"
expect_msg "refusing to write" "overwrite input"
ls "$WORK" | grep -q tmp- && fail "a temporary file was left behind"
mkdir -p "$WORK/a-folder"
expect_exit 2 "folder as scans" "$LPCAL" calibrate --scans "$WORK/a-folder" --config "$WORK/config.json" --out "$WORK/r6.json"
expect_msg "a-folder: is a folder, not a file" "folder as scans"
expect_exit 2 "folder as config" "$LPCAL" calibrate --scans "$WORK/scans.json" --config "$WORK/a-folder" --out "$WORK/r6.json"
expect_msg "a-folder: is a folder, not a file" "folder as config"
expect_exit 2 "missing scans file" "$LPCAL" calibrate --scans "$WORK/nope.json" --config "$WORK/config.json" --out "$WORK/r6.json"
expect_msg "nope.json: cannot be opened (No such file or directory)" "missing scans file"
[ ! -e "$WORK/r6.json" ] || fail "an output was written for a folder or a missing file"
# simulate makes its output folder.
expect_exit 0 "simulate into a new folder" "$LPCAL" simulate --preset detection-only --profiles 3 --out-dir "$WORK/new/deeper"
[ -s "$WORK/new/deeper/scans.json" ] || fail "simulate did not create --out-dir"

# Not converged: DEV_max far below what the data allow -> exit 1 with the service warning.
sed 's/"dev_max_mm": 0.11/"dev_max_mm": 0.001/' "$WORK/config.json" > "$WORK/strict.json"
expect_exit 1 "not converged" "$LPCAL" calibrate --scans "$WORK/scans.json" --config "$WORK/strict.json" --out "$WORK/r5.json" --quiet
grep -q "service warning" "$WORK/out" || fail "no service warning"
grep -q '"converged": false' "$WORK/r5.json" || fail "status not false"
# Another robot's convention: the tool and user frame printed in KUKA's form. The same poses
# labelled xyz_fixed_deg: the fit fails, the check names kuka_abc, exit 2, nothing written.
expect_exit 0 "simulate kuka" "$LPCAL" simulate --preset detection-only --profiles 8 \
  --pose-convention kuka_abc --out-dir "$WORK/kuka"
expect_exit 0 "calibrate kuka" "$LPCAL" calibrate --scans "$WORK/kuka/scans.json" \
  --config "$WORK/kuka/config.json" --out "$WORK/kuka/result.json" --quiet
grep -q 'KUKA $config.dat: TOOL_DATA\[n\]={X [0-9.-]*,Y ' "$WORK/out" || fail "no KUKA TOOL_DATA line"
grep -q '"convention": "kuka_abc"' "$WORK/kuka/result.json" || fail "robot_frames not in kuka_abc"
sed 's/"pose_convention": "kuka_abc"/"pose_convention": "xyz_fixed_deg"/' "$WORK/kuka/scans.json" \
  > "$WORK/kuka/mislabelled.json"
expect_exit 2 "mislabelled convention" "$LPCAL" calibrate --scans "$WORK/kuka/mislabelled.json" \
  --config "$WORK/kuka/config.json" --out "$WORK/kuka/r.json" --quiet
expect_msg 'mislabelled.json: pose_convention: the robot poses fit the plate when read as "kuka_abc"' \
  "mislabelled convention"
[ ! -e "$WORK/kuka/r.json" ] || fail "a result was written from mislabelled poses"
# A factory-calibrated profilometer's (x, z) pairs: simulate with a scale error, calibrate
# with sx, sz free (they must move from 1 toward the truth), locate and reconstruct on them.
expect_exit 0 "simulate sensor_xz" "$LPCAL" simulate --preset detection-only --profiles 20 \
  --points sensor_xz --factory-scale-error 0.001,-0.002 --out-dir "$WORK/xz"
grep -q '"points": "sensor_xz"' "$WORK/xz/scans.json" || fail "simulate wrote no sensor_xz scans"
sed -e '/"sx": {/,/}/s/"optimize": false/"optimize": true/' \
    -e '/"sz": {/,/}/s/"optimize": false/"optimize": true/' "$WORK/xz/config.json" > "$WORK/xz/free.json"
expect_exit 0 "calibrate sensor_xz" "$LPCAL" calibrate --scans "$WORK/xz/scans.json" \
  --config "$WORK/xz/free.json" --out "$WORK/xz/result.json" --truth "$WORK/xz/truth.json" --quiet \
  --report "$WORK/xz/report.html"
grep -q 'id="robot-frames"' "$WORK/xz/report.html" || fail "sensor_xz report without the robot frames"
expect_msg "sensor_xz scans: the camera intrinsics f ... dV do not apply" "sensor_xz note"
# sx truth 1/1.001 = 0.999001: the fit within 1e-4 of it (the library test's bound).
awk '$1 == "sx" || $1 == "sz" { d = $4 - $6; if (d < 0) d = -d; n++; if (!(d < 1e-4)) bad++ }
     END { exit !(n == 2 && bad == 0) }' "$WORK/out" || { cat "$WORK/out"; fail "sx, sz not recovered"; }
expect_exit 0 "locate sensor_xz" "$LPCAL" locate --scans "$WORK/xz/scans.json" \
  --calibration "$WORK/xz/result.json" --out "$WORK/xz/located.json" --quiet
expect_exit 0 "reconstruct sensor_xz" "$LPCAL" reconstruct --scans "$WORK/xz/scans.json" \
  --calibration "$WORK/xz/result.json" --out "$WORK/xz/cloud.ply"
# A camera parameter stated free for pair scans: refused, naming it in the configuration.
sed '/"f": {/,/}/s/"optimize": false/"optimize": true/' "$WORK/xz/config.json" > "$WORK/xz/f-free.json"
expect_exit 2 "f free for sensor_xz" "$LPCAL" calibrate --scans "$WORK/xz/scans.json" \
  --config "$WORK/xz/f-free.json" --out "$WORK/xz/r.json" --quiet
expect_msg "f-free.json: parameters.f: is free, but sensor_xz scans have no camera model" \
  "f free for sensor_xz"
# import: a generic CSV of (x, z) points and a KUKA poses CSV into a sensor_xz scans file;
# a profile without a pose is refused naming the poses file, nothing written.
printf 'scan,profile,x,z\na,0,-1.5,10.25\na,0,0.5,10.5\na,1,-1.0,11\nb,0,2.0,12\n' > "$WORK/points.csv"
printf 'scan,profile,x,y,z,a,b,c\na,0,500,0,300,90,0,0\na,1,501,0,300,90,0,0\nb,0,500,10,300,0,90,0\n' \
  > "$WORK/poses.csv"
expect_exit 0 "import" "$LPCAL" import --profiles "$WORK/points.csv" --poses "$WORK/poses.csv" \
  --pose-convention kuka_abc --out "$WORK/imported.json"
grep -q "2 scans, 3 profiles, 4 points (kuka_abc)" "$WORK/out" || { cat "$WORK/out"; fail "import counts"; }
grep -q '"points": "sensor_xz"' "$WORK/imported.json" || fail "import wrote no sensor_xz scans"
head -n 3 "$WORK/poses.csv" > "$WORK/short-poses.csv"
expect_exit 2 "import missing pose" "$LPCAL" import --profiles "$WORK/points.csv" \
  --poses "$WORK/short-poses.csv" --pose-convention kuka_abc --out "$WORK/imported2.json"
expect_msg 'short-poses.csv: no pose for scan "b", profile 0' "import missing pose"
[ ! -e "$WORK/imported2.json" ] || fail "import wrote a file from unmatched poses"
# locate on the calibration's own scans: the plate starts at the calibration's pose, which is
# that fit's optimum, so it must stay there (within a tenth of its std from the fit).
expect_exit 0 "locate" "$LPCAL" locate --scans "$WORK/scans.json" --calibration "$WORK/result.json" \
  --out "$WORK/located.json" --quiet
grep -q '"locate": {' "$WORK/located.json" || fail "locate wrote no locate section"
awk '$1 ~ /_BR$/ { d = $4 - $3; if (d < 0) d = -d; n++; if (!(d < 0.1 * $5)) bad++ }
     END { exit !(n == 6 && bad == 0) }' "$WORK/out" || { cat "$WORK/out"; fail "locate moved the plate"; }
# verify: fresh scans of the same cell hold (exit 0); the hand-eye moved 1 mm does not
# (exit 1, the hand-eye named); a configuration as the calibration is bad input (exit 2).
expect_exit 0 "simulate again" "$LPCAL" simulate --preset detection-only --profiles 20 --seed 2 \
  --out-dir "$WORK/v2"
expect_exit 0 "verify" "$LPCAL" verify --scans "$WORK/v2/scans.json" --calibration "$WORK/result.json" \
  --out "$WORK/verify.json" --plate-unmoved --report "$WORK/verify.html"
grep -q "^HOLDS" "$WORK/out" || fail "verify did not print its decision"
grep -q '"format": "lpcal-verify/1"' "$WORK/verify.json" || fail "verify: not lpcal-verify/1"
for id in decision tests scans parameters plate; do
  grep -q "<section id=\"$id\">" "$WORK/verify.html" || fail "verify page: section $id missing"
done
expect_exit 0 "report verify" "$LPCAL" report --verify "$WORK/verify.json" --out "$WORK/verify2.html"
cmp -s "$WORK/verify.html" "$WORK/verify2.html" || fail "report --verify: not the verify page"
grep -q '"holds": true' "$WORK/verify.json" || fail "verify: the same cell did not hold"
he=$(grep -A1 '"X_SZ": {' "$WORK/v2/truth.json" | grep -o '"value": [-0-9.e]*' | cut -c10-)
rest=$(for k in Y_SZ Z_SZ RX_SZ RY_SZ RZ_SZ; do
  grep -A1 "\"$k\": {" "$WORK/v2/truth.json" | grep -o '"value": [-0-9.e]*' | cut -c10-; done | paste -sd,)
expect_exit 0 "simulate moved" "$LPCAL" simulate --preset detection-only --profiles 20 --seed 3 \
  --hand-eye "$(awk -v x="$he" 'BEGIN { print x + 1 }'),$rest" --out-dir "$WORK/v3"
expect_exit 1 "verify moved" "$LPCAL" verify --scans "$WORK/v3/scans.json" \
  --calibration "$WORK/result.json" --out "$WORK/verify3.json"
grep -q '"likely_cause": "hand_eye"' "$WORK/verify3.json" || fail "verify: the hand-eye not named"
grep -q "most likely the hand-eye moved" "$WORK/out" || fail "verify did not say what moved"
expect_exit 2 "verify a configuration" "$LPCAL" verify --scans "$WORK/v2/scans.json" \
  --calibration "$WORK/config.json" --out "$WORK/verify4.json"
[ ! -e "$WORK/verify4.json" ] || fail "refused verify wrote a file"
expect_exit 2 "locate without calibration" "$LPCAL" locate --scans "$WORK/scans.json" --out "$WORK/l2.json"
expect_msg "--calibration is required" "locate without calibration"

# init-config writes every default; it is a usable configuration.
expect_exit 0 "init-config" "$LPCAL" init-config --out "$WORK/init.json"
grep -q '"format": "lpcal-config/1"' "$WORK/init.json" || fail "init-config format"
grep -q '"method": "lm"' "$WORK/init.json" || fail "init-config lacks the solver method"
# ...and it reads back with the paper's Table A1 start: f 8, L 30, alpha 12, RZ_SZ -130.
expect_exit 0 "compare init-config" "$LPCAL" compare --result "$WORK/init.json" --reference "$WORK/truth.json"
awk '$1 == "f" && $3 == "8.000000" { a++ } $1 == "L" && $3 == "30.000000" { a++ }
     $1 == "alpha" && $3 == "12.000000" { a++ } $1 == "RZ_SZ" && $3 == "-130.000000" { a++ }
     END { exit !(a == 4) }' "$WORK/out" || { cat "$WORK/out"; fail "init-config is not Table A1"; }

# compare: a result against itself differs by nothing; against the truth, each row's
# difference is its result minus its reference (as printed, to the printed 6 decimals), for
# all 26 parameters.
expect_exit 0 "compare self" "$LPCAL" compare --result "$WORK/result.json" --reference "$WORK/result.json"
grep -q "largest difference: translations 0.0000 mm, rotations 0.0000 deg" "$WORK/out" || fail "compare self"
expect_exit 0 "compare truth" "$LPCAL" compare --result "$WORK/result.json" --reference "$WORK/truth.json"
awk 'NF == 5 && $2 ~ /^(mm|deg|pix|1)$/ { n++; d = $3 - $4 - $5; if (d < 0) d = -d; if (d > 2e-6) bad++ }
     END { exit !(n == 26 && bad == 0) }' "$WORK/out" || { cat "$WORK/out"; fail "compare rows"; }
expect_exit 2 "compare missing file" "$LPCAL" compare --result "$WORK/nope.json" --reference "$WORK/truth.json"
expect_msg "nope.json: cannot be opened" "compare missing file"

# montecarlo: two tiny re-simulations, each calibrated; the report and the table.
expect_exit 0 "montecarlo" "$LPCAL" montecarlo --mode noise --preset detection-only --profiles 5 \
  --runs 2 --out "$WORK/mc.json"
grep -q '"format": "lpcal-montecarlo/1"' "$WORK/mc.json" || fail "montecarlo format"
grep -q "2 of 2 runs converged" "$WORK/out" || fail "montecarlo runs"
expect_exit 2 "montecarlo mode" "$LPCAL" montecarlo --mode sideways --out "$WORK/mc2.json"
expect_msg '--mode must be "noise", "starts", "hand-eye" or "stated" (is "sideways")' "montecarlo mode"
expect_exit 0 "montecarlo stated" "$LPCAL" montecarlo --mode stated --u cU=1 --preset detection-only \
  --profiles 5 --runs 2 --out "$WORK/mc3.json"
grep -q "std stated" "$WORK/out" || fail "montecarlo stated: no std stated column"
grep -q '"std_stated"' "$WORK/mc3.json" || fail "montecarlo stated: no std_stated"
expect_exit 2 "montecarlo stated without u" "$LPCAL" montecarlo --mode stated --out "$WORK/mc4.json"
expect_msg "mode stated needs a fixed parameter with a stated uncertainty u" "montecarlo stated without u"
expect_exit 2 "montecarlo bad u" "$LPCAL" montecarlo --u cX=1 --out "$WORK/mc4.json"
expect_msg '"cX=1" is not NAME=U' "montecarlo bad u"

# cU, cV left out take the scans' image centre, ((659 - 1) / 2, (494 - 1) / 2); init-config
# leaves them out.
! grep -q '"cU"' "$WORK/init.json" || fail "init-config states cU"
sed -e '/"cU": {/,/}/d' -e '/"cV": {/,/}/d' "$WORK/config.json" > "$WORK/no-cu.json"
! grep -q '"cV"' "$WORK/no-cu.json" || fail "no-cu config not made"
expect_exit 0 "calibrate image centre" "$LPCAL" calibrate --scans "$WORK/scans.json" \
  --config "$WORK/no-cu.json" --out "$WORK/result-nocu.json"
expect_exit 0 "compare image centre" "$LPCAL" compare --result "$WORK/result-nocu.json" \
  --reference "$WORK/truth.json"
awk '$1 == "cU" && $3 == "329.000000" { a++ } $1 == "cV" && $3 == "246.500000" { a++ }
     END { exit !(a == 2) }' "$WORK/out" || { cat "$WORK/out"; fail "cU, cV not at the image centre"; }
# "u" beside the fixed cU: counted in the std (std_stated) and in the GUM budget's stated row.
sed '/"cU": {/a\      "u": 1.0,' "$WORK/config.json" > "$WORK/u.json"
expect_exit 0 "calibrate stated u" "$LPCAL" calibrate --scans "$WORK/scans.json" \
  --config "$WORK/u.json" --out "$WORK/result-u.json"
grep -q '"std_stated"' "$WORK/result-u.json" || fail "stated u: no std_stated"
grep -q '"stated": {' "$WORK/result-u.json" || fail "stated u: no GUM stated row"
# The arm model of the robot's error (uncertainty.robot_model "arm"): recorded in the result and
# its GUM line; an arm that cannot reach the poses refuses the covariance, naming scan and
# profile (the generic arm's long links at a tenth: 0.3 m of reach for a plate 1.2 m out).
sed 's/"robot_model": "rigid_per_scan"/"robot_model": "arm"/' "$WORK/config.json" > "$WORK/arm.json"
expect_exit 0 "calibrate arm model" "$LPCAL" calibrate --scans "$WORK/scans.json" \
  --config "$WORK/arm.json" --out "$WORK/result-arm.json"
grep -q '"robot_model": "arm"' "$WORK/result-arm.json" || fail "arm model not recorded"
grep -q '"u_joint_offset_deg": 0.01' "$WORK/result-arm.json" || fail "arm errors not recorded"
grep -A1 '"std_robot": {' "$WORK/result-arm.json" | grep -q '"f": [0-9]' || fail "arm model: no std"
grep -c '"robot_model": "arm"' "$WORK/result-arm.json" | grep -q '^3$' ||
  fail "arm model: not in the configuration, the uncertainty and the GUM budget"
sed -E 's/^( *)(260|675|680|670)\.0(,?)$/\1\2e-1\3/' "$WORK/arm.json" > "$WORK/arm-short.json"
expect_exit 0 "calibrate arm out of reach" "$LPCAL" calibrate --scans "$WORK/scans.json" \
  --config "$WORK/arm-short.json" --out "$WORK/result-arm-short.json"
grep -q 'does not reach the recorded pose of scan 0, profile' "$WORK/result-arm-short.json" ||
  fail "unreachable arm not named"
# verify takes the robot's error per scan: an arm calibration is refused (exit 2, saying what
# to give instead), nothing written. plan --propose holds the arm's shared error.
expect_exit 2 "verify arm" "$LPCAL" verify --scans "$WORK/scans.json" \
  --calibration "$WORK/result-arm.json" --out "$WORK/verify-arm.json"
expect_msg "verify's tests take the robot's error as one rigid error per scan" "verify arm"
[ ! -e "$WORK/verify-arm.json" ] || fail "refused verify wrote a file"
expect_exit 0 "plan propose arm" "$LPCAL" plan --propose 4 --profiles 5 --config "$WORK/arm.json" \
  --out "$WORK/plan-arm.json"
grep -q '"robot_model": "arm"' "$WORK/plan-arm.json" || fail "plan propose arm: arm not recorded"
expect_exit 2 "plan propose arm out of reach" "$LPCAL" plan --propose 4 --profiles 5 \
  --config "$WORK/arm-short.json" --out "$WORK/plan-arm-short.json"
expect_msg "does not reach the paper plan's scan" "plan propose arm out of reach"
[ ! -e "$WORK/plan-arm-short.json" ] || fail "refused plan wrote a file"
expect_exit 0 "plan arm" "$LPCAL" plan --scans "$WORK/scans.json" --config "$WORK/arm.json" \
  --out "$WORK/plan-arm-scans.json"  # the prediction of given scans holds the arm's term

# report: the HTML page from a result and its scans (report_test.sh renders it in Chromium).
expect_exit 0 "report" "$LPCAL" report --result "$WORK/result.json" --scans "$WORK/scans.json" \
  --out "$WORK/report.html"
grep -q "</html>" "$WORK/report.html" || fail "report is not a whole HTML page"

# Every command of lpcal --help was run above (the one command table, tools/command_table.cc).
for c in $("$LPCAL" --help | awk '/^commands:/ { on = 1; next } on && NF == 0 { on = 0 } on { print $1 }'); do
  case "$ran" in *" $c "*) ;; *) fail "command $c of lpcal --help is run by no test here";; esac
done
echo "cli_test: all checks passed"
