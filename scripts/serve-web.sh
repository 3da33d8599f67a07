#!/usr/bin/env bash
# Serves the web bundle in dist/ on http://127.0.0.1:PORT (loopback only: a secure context, so WebGPU is allowed,
# and nothing is exposed to the network). Builds it first (release) when dist/ has no bundle.
#
#   scripts/serve-web.sh [PORT]      (default 8080; DIST=dir serves another folder)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PORT="${1:-8080}"
DIST="${DIST:-$ROOT/dist}"
export DIST

case "$PORT" in
    '' | *[!0-9]*) echo "serve-web: PORT must be a number, got '$PORT'" >&2; exit 2 ;;
esac
command -v python3 >/dev/null || { echo "serve-web: python3 not found (apt-get install python3)" >&2; exit 1; }

if [ ! -f "$DIST/index.html" ] || [ ! -f "$DIST/containment_bg.wasm" ]; then
    echo "serve-web: no bundle in $DIST, building it"
    "$ROOT/scripts/build-web.sh" --release
fi

echo "serve-web: http://127.0.0.1:$PORT/ (Ctrl-C stops)"
exec python3 -m http.server "$PORT" --bind 127.0.0.1 --directory "$DIST"
