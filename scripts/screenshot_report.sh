#!/usr/bin/env bash
# Renders a kessler report.html in headless Chromium (Debian's `chromium` package, installed
# here if missing), fails if the page logs anything to the console (the report has no script,
# so any console message is a broken resource or markup error), and saves a full-page
# screenshot.
#
#   scripts/screenshot_report.sh [REPORT_HTML] [OUT_PNG]
#   default: reproduce/report.html → docs/report-screenshot.png
#
# Not part of the test command: it needs root for apt and a few hundred MB for Chromium.
set -euo pipefail

REPORT=${1:-reproduce/report.html}
OUT=${2:-docs/report-screenshot.png}
[ -f "$REPORT" ] || { echo "error: $REPORT not found (run: cargo run --release -- reproduce)" >&2; exit 1; }

if ! command -v chromium >/dev/null 2>&1; then
    echo "installing Debian's chromium package..." >&2
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi

URL="file://$(realpath "$REPORT")"
PROFILE=$(mktemp -d)
trap 'rm -rf "$PROFILE"' EXIT
# Flags: no sandbox (root), no GPU, and no background networking (this machine's network is
# closed; Chromium would otherwise log refused connections).
FLAGS=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run
       --disable-background-networking --disable-component-update --disable-sync
       --hide-scrollbars --user-data-dir="$PROFILE")

LOG=$(mktemp)
chromium "${FLAGS[@]}" --enable-logging=stderr --v=0 --dump-dom "$URL" >/dev/null 2>"$LOG" || true
if grep -q "CONSOLE" "$LOG"; then
    echo "error: the report logged to the browser console:" >&2
    grep "CONSOLE" "$LOG" >&2
    exit 1
fi
rm -f "$LOG"

mkdir -p "$(dirname "$OUT")"
chromium "${FLAGS[@]}" --window-size=1280,2400 --screenshot="$(realpath -m "$OUT")" "$URL" 2>/dev/null
[ -s "$OUT" ] || { echo "error: no screenshot written" >&2; exit 1; }
echo "rendered $REPORT without console messages; screenshot: $OUT"
