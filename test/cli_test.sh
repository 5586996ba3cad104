#!/usr/bin/env bash
# The lpcal executable end to end at small size: simulate -> calibrate -> reconstruct, exit
# codes (0 ok, 1 not converged, 2 bad input/usage), and messages for bad input.
set -u
LPCAL=$1
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
expect_exit() {  # expected_code description command...
  local want=$1 what=$2; shift 2
  "$@" >"$WORK/out" 2>"$WORK/err"; local got=$?
  [ "$got" -eq "$want" ] || { cat "$WORK/out" "$WORK/err"; fail "$what: exit $got, expected $want"; }
}
expect_msg() {  # pattern description
  grep -q -- "$1" "$WORK/err" || { cat "$WORK/err"; fail "$2: message lacks '$1'"; }
}

expect_exit 0 "simulate" "$LPCAL" simulate --preset detection-only --profiles 20 --out-dir "$WORK"
for f in scans.json truth.json config.json; do [ -s "$WORK/$f" ] || fail "simulate did not write $f"; done
expect_exit 0 "calibrate" "$LPCAL" calibrate --scans "$WORK/scans.json" --config "$WORK/config.json" \
  --out "$WORK/result.json" --truth "$WORK/truth.json"
grep -q '"format": "lpcal-result/1"' "$WORK/result.json" || fail "result format"
grep -q '"converged": true' "$WORK/result.json" || fail "result not converged"
grep -q "final-truth" "$WORK/out" || fail "calibrate did not print the truth column"
grep -q "stage 1/" "$WORK/err" || fail "no progress on stderr"
expect_exit 0 "reconstruct" "$LPCAL" reconstruct --scans "$WORK/scans.json" \
  --calibration "$WORK/result.json" --out "$WORK/cloud.ply"
head -c 200 "$WORK/cloud.ply" | grep -q "format binary_little_endian 1.0" || fail "ply header"
# A result is accepted as a configuration (warm start).
expect_exit 0 "calibrate from result" "$LPCAL" calibrate --scans "$WORK/scans.json" \
  --config "$WORK/result.json" --out "$WORK/result2.json" --quiet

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

# Not converged: DEV_max far below what the data allow -> exit 1 with the service warning.
sed 's/"dev_max_mm": 0.11/"dev_max_mm": 0.001/' "$WORK/config.json" > "$WORK/strict.json"
expect_exit 1 "not converged" "$LPCAL" calibrate --scans "$WORK/scans.json" --config "$WORK/strict.json" --out "$WORK/r5.json" --quiet
grep -q "service warning" "$WORK/out" || fail "no service warning"
grep -q '"converged": false' "$WORK/r5.json" || fail "status not false"
echo "cli_test: all checks passed"
