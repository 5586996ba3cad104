#!/usr/bin/env bash
# The calibration report: `lpcal calibrate --report` on a small simulation writes one HTML
# file that holds every section (io/report_html.h) and nothing from the network, `lpcal
# report` writes the same from the result file, the PLY coloured by deviation is written, and
# headless Chromium renders the report to a screenshot that is not blank and runs the 3D
# view's script (it draws every point it was given).
# Usage: report_test.sh LPCAL [CHROMIUM]
set -euo pipefail
LPCAL=$1
CHROMIUM=${2:-chromium}
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$LPCAL" simulate --preset paper --profiles 12 --seed 3 --out-dir "$W/sim" 2>/dev/null >/dev/null
"$LPCAL" calibrate --scans "$W/sim/scans.json" --config "$W/sim/config.json" \
  --truth "$W/sim/truth.json" --out "$W/result.json" --report "$W/report.html" \
  --ply "$W/dev.ply" --quiet >"$W/out.txt" 2>&1 || fail "calibrate: $(tail -3 "$W/out.txt")"
[[ -s "$W/report.html" ]] || fail "no report"
head -c 200 "$W/dev.ply" | grep -q "^ply" || fail "no PLY"
for id in summary parameters histogram deviation-map structure per-scan cloud-3d convergence \
  correlation gum identifiability; do
  grep -q "<section id=\"$id\">" "$W/report.html" || fail "section $id missing"
done
grep -q "skewness" "$W/report.html" || fail "no skewness"
grep -q "kurtosis" "$W/report.html" || fail "no kurtosis"
grep -q 'data:image/png;base64,iVBORw0KGgo' "$W/report.html" || fail "no inline PNG"
if grep -Eq '(src|href)="(https?:)?//' "$W/report.html"; then fail "refers to the network"; fi
if grep -q '<script[^>]*src' "$W/report.html"; then fail "loads a script"; fi
[[ $(grep -c '<script' "$W/report.html") -eq 1 ]] || fail "more than the 3D view's one script"
# 15 scans: one cloud per scan, each an inline PNG.
[[ $(grep -o '<figcaption>scan [0-9]*' "$W/report.html" | wc -l) -eq 15 ]] || fail "not 15 clouds"

# lpcal report from the files: the same sections.
"$LPCAL" report --result "$W/result.json" --scans "$W/sim/scans.json" --out "$W/again.html" \
  >/dev/null
for id in summary parameters gum identifiability; do
  grep -q "<section id=\"$id\">" "$W/again.html" || fail "lpcal report: section $id missing"
done
# With the plan the scans followed: the plan section.
"$LPCAL" plan --scans "$W/sim/scans.json" --config "$W/sim/config.json" --out "$W/plan.json" \
  >/dev/null 2>&1 || fail "plan"
"$LPCAL" report --result "$W/result.json" --scans "$W/sim/scans.json" --plan "$W/plan.json" \
  --out "$W/planned.html" >/dev/null || fail "report --plan"
grep -q '<section id="plan">' "$W/planned.html" || fail "lpcal report --plan: no plan section"
grep -q '<section id="plan">' "$W/again.html" && fail "a plan section without a plan"
# A scans file as the result: a clear error, exit 2, nothing written.
set +e
"$LPCAL" report --result "$W/sim/scans.json" --scans "$W/sim/scans.json" --out "$W/bad.html" \
  2>"$W/err.txt"
rc=$?
set -e
[[ $rc -eq 2 ]] || fail "report of a scans file: exit $rc"
grep -q "needs a calibration result" "$W/err.txt" || fail "report of a scans file: $(cat "$W/err.txt")"
[[ ! -e "$W/bad.html" ]] || fail "report of a scans file wrote a file"

# Headless Chromium: a screenshot of the report against one of an empty page of the same
# size. A blank render compresses to almost nothing; the report's images, tables and plots
# make its PNG many times larger (measured here at this window size: 340 kB against 13 kB).
shot() {
  "$CHROMIUM" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --user-data-dir="$W/profile-$RANDOM" --hide-scrollbars --window-size=1200,2400 \
    --screenshot="$2" "file://$1" >/dev/null 2>&1
}
echo '<!DOCTYPE html><html><body></body></html>' >"$W/blank.html"
shot "$W/report.html" "$W/report.png" || fail "chromium could not render the report"
shot "$W/blank.html" "$W/blank.png" || fail "chromium could not render a blank page"
# The 3D view's script ran: it sets data-drawn to the number of points it drew, which must be
# the number the page says it holds.
"$CHROMIUM" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --user-data-dir="$W/profile-dom" --dump-dom "file://$W/report.html" >"$W/dom.html" 2>/dev/null ||
  fail "chromium could not load the report"
drawn=$(grep -o 'data-drawn="[0-9]*"' "$W/dom.html" | grep -o '[0-9]*' || true)
held=$(grep -o '<p>[0-9]* of the [0-9]* points' "$W/report.html" | grep -o '^<p>[0-9]*' |
  grep -o '[0-9]*' || true)
[[ -n "$drawn" && "$drawn" == "$held" ]] || fail "the 3D view drew '$drawn' points, holds '$held'"
report_size=$(stat -c %s "$W/report.png")
blank_size=$(stat -c %s "$W/blank.png")
echo "screenshot: report $report_size bytes, blank page $blank_size bytes"
[[ $report_size -gt $((5 * blank_size)) ]] || fail "the screenshot looks blank"
echo "report test: passed"
