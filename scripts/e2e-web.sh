#!/usr/bin/env bash
# Browser end-to-end test: serves dist/ on a free loopback port and runs web/e2e.mjs in Debian's headless Chromium
# twice, once with the WebGL2 flag set and once with the WebGPU (SwiftShader) flag set, then the monkey test
# (web/monkey.mjs) with the WebGL2 flag set. All must pass.
#
#   scripts/e2e-web.sh            (E2E_OUT=dir for screenshots/JSON, default $CARGO_TARGET_DIR or target/ + /e2e;
#                                  E2E_MODES="webgl2 webgpu" to pick; WASM_OPT=0 to skip wasm-opt when it builds;
#                                  MONKEY_MODES="webgl2" (empty: no monkey), MONKEY_SECS=120, MONKEY_SEED=N to replay;
#                                  BENCH_FOLLOWERS=1000 (0: no browser bench), BENCH_STEPS=300)
#
# Before the browser starts, the native build's run digests (cargo example `digest`, release, no GUI) are written to
# $E2E_OUT/native-digests.json; the browser run must reproduce every one bit for bit (see web/e2e.mjs). The same
# binary writes Figs. 2–5 of demo-2d to 2 s into $E2E_OUT/figures-native, which the browser's SVGs must equal.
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

# --- native reference digests: the runs the wasm build must reproduce ------------------------------------------
# Every preset over its full horizon, and a small AUV swarm over 5 s (the same set as tests/golden.rs).
DIGEST_SPECS=(paper paper-double arms demo-2d paper-delay paper-directed swarm-auv-20@5)
say "native run digests (cargo example digest, release, no GUI)"
cargo build --release --no-default-features --example digest
DIGEST_BIN="$TARGET_DIR/release/examples/digest"
[ -x "$DIGEST_BIN" ] || die "cargo did not produce $DIGEST_BIN"
mkdir -p "$OUT"
"$DIGEST_BIN" "${DIGEST_SPECS[@]}" >"$OUT/native-digests.json" || die "the native digest run failed"
# Two whole-experiment links made natively (the paper with live-style edits at t = 2 s, and paper-delay at
# t = 1 s): the browser opens them from the address, Back/Forward move between them, and the state digest at the
# stored time must be the native run's.
{
    "$DIGEST_BIN" --link paper 2 controller.gains.alpha1=0.7 "followers[1].gains.k_s=[90, 100, 100, 1, 5, 70]"
    "$DIGEST_BIN" --link paper-delay 1
} >"$OUT/links.txt" || die "making the native links failed"
# Figs. 2–5 of demo-2d run to 2 s, drawn natively (the same code as `containment run demo-2d --t-end 2`): the
# browser's figures of the same run must be these files byte for byte.
rm -rf "$OUT/figures-native"
"$DIGEST_BIN" --figures demo-2d 2 "$OUT/figures-native" >/dev/null || die "writing the native figures failed"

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
    if node web/e2e.mjs --url "$URL" --mode "$mode" --out "$OUT" \
        --native-digests "$OUT/native-digests.json" --digest-bin "$DIGEST_BIN" --links "$OUT/links.txt" \
        --native-figures "$OUT/figures-native" \
        --bench-followers "${BENCH_FOLLOWERS:-1000}" --bench-steps "${BENCH_STEPS:-300}"; then
        RESULT[$mode]=PASS
    else
        RESULT[$mode]=FAIL
        failed=1
    fi
done

read -r -a MONKEY <<<"${MONKEY_MODES-webgl2}"
declare -A MONKEY_RESULT
for mode in "${MONKEY[@]}"; do
    say "monkey test, $mode, ${MONKEY_SECS:-120} s"
    seed_args=()
    [ -n "${MONKEY_SEED:-}" ] && seed_args=(--seed "$MONKEY_SEED")
    if node web/monkey.mjs --url "$URL" --mode "$mode" --out "$OUT" --monkey-secs "${MONKEY_SECS:-120}" "${seed_args[@]}"; then
        MONKEY_RESULT[$mode]=PASS
    else
        MONKEY_RESULT[$mode]=FAIL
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
        for (const d of r.digests ?? []) console.log(`       digest ${d.spec}: ${d.match ? "match" : "MISMATCH"}`);
        if (r.live_digest) console.log(`       live app at step ${r.live_digest.step_index}: app ${r.live_digest.app}, ` +
            `wasm ${r.live_digest.wasm_run}, native ${r.live_digest.native_run ?? "-"}`);
        const e = r.exports;
        // Under WebGPU the picture is refused (a string saying so) and no video is made.
        if (e) console.log(`       exports: figures ${e.figures_match ? "= native" : "DIFFER"}, ` +
            (typeof e.picture === "string" ? `picture ${e.picture}` :
                `PNG ${e.picture.width}x${e.picture.height}, WebM ${e.video.bytes} bytes ${e.video.width}x${e.video.height}`));
        if (r.bench) console.log(`       bench ${r.bench.followers} ${r.bench.model}, dt ${r.bench.dt_secs} s: ` +
            `${(r.bench.follower_steps_per_sec / 1e6).toFixed(3)} M follower-steps/s, rtf ${r.bench.real_time_factor.toFixed(3)} warm, ${r.bench.cold.real_time_factor.toFixed(3)} cold`);
    ' "$OUT/$mode.json" "${RESULT[$mode]}" || echo "  ${RESULT[$mode]} $mode (no result file)"
done
for mode in "${MONKEY[@]}"; do
    node -e '
        const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
        console.log(`  ${process.argv[2].padEnd(4)} monkey ${r.mode.padEnd(6)} seed=${r.seed} actions=${r.actions ?? "-"} ` +
            `secs=${r.wall_secs ?? "-"}` + (r.ok ? "" : `\n       ${r.error.split("\n")[0]}`));
    ' "$OUT/monkey-$mode.json" "${MONKEY_RESULT[$mode]}" || echo "  ${MONKEY_RESULT[$mode]} monkey $mode (no result file)"
done
if [ "$failed" -ne 0 ]; then
    die "at least one browser run failed (details in $OUT/*.json)"
fi
say "all passed"
