#!/usr/bin/env bash
# Browser end-to-end test: serves dist/ on a free loopback port and runs web/e2e.mjs in Debian's headless Chromium
# twice, once with the WebGL2 flag set and once with the WebGPU (SwiftShader) flag set. Both must pass.
#
#   scripts/e2e-web.sh            (E2E_OUT=dir for screenshots/JSON, default $CARGO_TARGET_DIR or target/ + /e2e;
#                                  E2E_MODES="webgl2 webgpu" to pick; WASM_OPT=0 to skip wasm-opt when it builds)
#
# Installs what it lacks (Debian chromium, npm playwright-core from web/package-lock.json) and builds the release
# bundle when dist/ is missing or older than the sources. Rendering is software (SwiftShader): no GPU needed.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
OUT="${E2E_OUT:-$TARGET_DIR/e2e}"
DIST="${DIST:-$ROOT/dist}"
export DIST
read -r -a MODES <<<"${E2E_MODES:-webgl2 webgpu}"

say() { echo "e2e-web: $*"; }
die() { echo "e2e-web: error: $*" >&2; exit 1; }

"$ROOT/scripts/install-system-deps.sh"
command -v node >/dev/null || die "node not found (apt-get install nodejs npm)"

# --- the bundle: rebuild when any input is newer than the shipped wasm ---------------------------------------
WASM="$DIST/containment_bg.wasm"
if [ ! -f "$WASM" ] || [ ! -f "$DIST/index.html" ] \
    || [ -n "$(find src Cargo.toml Cargo.lock index.html web/loader.js -newer "$WASM" -print -quit)" ]; then
    say "building the web bundle (release)"
    "$ROOT/scripts/build-web.sh" --release
else
    say "dist/ is up to date with the sources"
fi

# --- node deps: exactly the lockfile ---------------------------------------------------------------------------
if [ ! -d web/node_modules/playwright-core ] || [ web/package-lock.json -nt web/node_modules/.package-lock.json ]; then
    say "npm ci in web/ (playwright-core; no browser download: the test uses /usr/bin/chromium)"
    (cd web && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund)
fi

# --- server on a free loopback port ------------------------------------------------------------------------------
PORT="$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
mkdir -p "$OUT"
SERVER_LOG="$OUT/server.log"
python3 -m http.server "$PORT" --bind 127.0.0.1 --directory "$DIST" >"$SERVER_LOG" 2>&1 &
SERVER_PID=$!
stop_server() { kill "$SERVER_PID" 2>/dev/null || true; wait "$SERVER_PID" 2>/dev/null || true; }
trap stop_server EXIT
URL="http://127.0.0.1:$PORT/"
for _ in $(seq 1 50); do
    curl -sf -o /dev/null "$URL" && break
    kill -0 "$SERVER_PID" 2>/dev/null || die "the server exited; see $SERVER_LOG"
    sleep 0.2
done
curl -sf -o /dev/null "$URL" || die "the server at $URL does not answer; see $SERVER_LOG"
say "serving $DIST at $URL"

# --- both flag sets; run all, then judge -----------------------------------------------------------------------
declare -A RESULT
failed=0
for mode in "${MODES[@]}"; do
    say "running $mode"
    if node web/e2e.mjs --url "$URL" --mode "$mode" --out "$OUT"; then
        RESULT[$mode]=PASS
    else
        RESULT[$mode]=FAIL
        failed=1
    fi
done

echo
say "summary (headless Chromium, software rendering on SwiftShader)"
for mode in "${MODES[@]}"; do
    node -e '
        const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
        const f = (x, d) => (typeof x === "number" ? x.toFixed(d) : "-");
        console.log(`  ${process.argv[2].padEnd(4)} ${r.mode.padEnd(6)} backend=${r.backend ?? "-"} ` +
            `first_frame=${f(r.first_frame_ms, 0)}ms fps=${f(r.fps, 1)} rtf=${f(r.real_time_factor, 2)} ` +
            `screenshot=${r.screenshot}` + (r.ok ? "" : `\n       ${r.error.split("\n")[0]}`));
    ' "$OUT/$mode.json" "${RESULT[$mode]}" || echo "  ${RESULT[$mode]} $mode (no result file)"
done
if [ "$failed" -ne 0 ]; then
    die "at least one browser run failed (details in $OUT/*.json)"
fi
say "all passed"
