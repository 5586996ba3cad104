#!/usr/bin/env bash
# The screenshots of docs/report.md: the report of a calibration rendered by headless Chromium,
# one picture of its structure and per-scan views and one of its 3D view (each a copy of the
# report with the other sections hidden).
# With VERIFY=FILE (an lpcal verify decision) also the verify page (docs/verify-page.png).
# Usage: scripts/report-screenshots.sh RESULT SCANS [OUT_DIR]   (default OUT_DIR: docs/)
set -euo pipefail
cd "$(dirname "$0")/.."
RESULT=$1
SCANS=$2
OUT=${3:-docs}
LPCAL=${BUILD_DIR:-build}/tools/lpcal
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
"$LPCAL" report --result "$RESULT" --scans "$SCANS" --out "$W/report.html" >/dev/null
only() {  # the report with only the sections $2.. shown, to $1
  local css="section{display:none}h1,h1+p{display:none}"
  local out=$1
  shift
  for id in "$@"; do css="$css#$id{display:block}"; done
  sed "s|</style>|$css</style>|" "$W/report.html" >"$out"
}
shot() {  # file, width, height, png
  chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --user-data-dir="$W/profile-$RANDOM" --hide-scrollbars --window-size="$2,$3" \
    --screenshot="$4" "file://$1" >/dev/null 2>&1
}
only "$W/structure.html" structure per-scan
only "$W/cloud.html" cloud-3d
shot "$W/structure.html" 1000 1760 "$OUT/report-structure.png"
shot "$W/cloud.html" 980 760 "$OUT/report-3d.png"
ls -l "$OUT/report-structure.png" "$OUT/report-3d.png"
if [ -n "${VERIFY:-}" ]; then
  "$LPCAL" report --verify "$VERIFY" --out "$W/verify.html" >/dev/null
  shot "$W/verify.html" 1000 1500 "$OUT/verify-page.png"
  ls -l "$OUT/verify-page.png"
fi
