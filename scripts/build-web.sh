#!/usr/bin/env bash
# Builds the web bundle into dist/: cargo (wasm32) → wasm-bindgen → wasm-opt (release) → index.html + loader.
#
#   scripts/build-web.sh [--release|--dev]     (default --release)
#
# Env: WASM_OPT=0 skips wasm-opt (it takes about 2 min); DIST=dir changes the output folder (default dist/);
#      WASM_SIMD=0 builds without -C target-feature=+simd128 (default 1; why: see below);
#      CARGO_TARGET_DIR is respected (the SIMD build goes into its wasm-simd/ subfolder so that both stay warm).
# Installs what it lacks, idempotently and only from the registries: the wasm32 target (rustup), wasm-bindgen-cli
# at exactly the version in Cargo.lock (crates.io, ~6 min once), and wasm-opt from npm binaryen (web/package-lock.json).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

MODE=release
for arg in "$@"; do
    case "$arg" in
        --release) MODE=release ;;
        --dev) MODE=dev ;;
        -h | --help) sed -n '2,9p' "$0"; exit 0 ;;
        *) echo "build-web: unknown argument '$arg' (use --release or --dev)" >&2; exit 2 ;;
    esac
done

DIST="${DIST:-$ROOT/dist}"
TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
# cargo install puts wasm-bindgen here; make sure a fresh shell finds it.
export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"

say() { echo "build-web: $*"; }
die() { echo "build-web: error: $*" >&2; exit 1; }

# --- tools -------------------------------------------------------------------------------------------------
command -v cargo >/dev/null || die "cargo not found (install Rust with rustup)"
if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
    say "adding the wasm32-unknown-unknown target"
    rustup target add wasm32-unknown-unknown
fi

# The CLI must be exactly the wasm-bindgen crate version the build links, or the glue it emits does not match.
WB_VERSION="$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)"
[ -n "$WB_VERSION" ] || die "could not read the wasm-bindgen version from Cargo.lock"
if [ "$(wasm-bindgen --version 2>/dev/null || true)" != "wasm-bindgen $WB_VERSION" ]; then
    say "installing wasm-bindgen-cli $WB_VERSION (takes about 6 minutes, once)"
    # No --locked: one of its locked dependencies is missing from the registry; unlocked it resolves and builds.
    cargo install wasm-bindgen-cli --version "$WB_VERSION"
fi

RUN_WASM_OPT=0
if [ "$MODE" = release ] && [ "${WASM_OPT:-1}" != 0 ]; then
    RUN_WASM_OPT=1
    WASM_OPT_BIN="$ROOT/web/node_modules/.bin/wasm-opt"
    if [ ! -x "$WASM_OPT_BIN" ]; then
        command -v npm >/dev/null || die "npm not found: install Node.js (apt-get install nodejs npm) or set WASM_OPT=0"
        say "installing npm binaryen (wasm-opt) and playwright-core into web/node_modules"
        # Never Debian's binaryen: its wasm-opt 108 produces output that throws at start-up.
        (cd web && npm ci --no-audit --no-fund)
    fi
    "$WASM_OPT_BIN" --version | grep -q "version 132" || die "web/node_modules has $("$WASM_OPT_BIN" --version), expected 132"
fi

# --- build -------------------------------------------------------------------------------------------------
if [ "$MODE" = release ]; then
    PROFILE_DIR=release
    CARGO_PROFILE=(--release)
else
    PROFILE_DIR=debug
    CARGO_PROFILE=()
fi
# SIMD128 (fixed-width 128-bit SIMD, on by default; WASM_SIMD=0 leaves it out) lets LLVM vectorise the core's loops.
# It does not change results (LLVM vectorises floating point only where IEEE semantics stay, no reassociation; the e2e
# test checks the digests against native on each build). Measured in headless Chromium (web/bench-compare.mjs, 1,000
# followers at dt = 1 ms, 1,000 steps, alternated rounds, e411dd3): AUVs 838-865 vs 999-1,048 ns per follower-step
# under WebGL2 flags (1.17-1.19x), 853-889 vs 1,018-1,031 under WebGPU flags, point masses 309-322 vs 332-334. When
# first measured, earlier in December 2026 and before the hot loops were reshaped, it was no faster (1,798 vs 1,803
# ns). Browsers without it (Safari < 16.4, Chrome < 91, Firefox < 89) get the loader's message naming WASM_SIMD=0. The
# flags apply to the wasm target only (build scripts and proc macros are unaffected); a separate target folder keeps
# both variants' caches warm.
WASM_TARGET_DIR="$TARGET_DIR"
if [ "${WASM_SIMD:-1}" != 0 ]; then
    export CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUSTFLAGS="-C target-feature=+simd128"
    WASM_TARGET_DIR="$TARGET_DIR/wasm-simd"
    SIMD_NOTE="simd128"
else
    unset CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUSTFLAGS
    SIMD_NOTE="no simd"
fi
say "cargo build ($MODE, wasm32-unknown-unknown, $SIMD_NOTE)"
CARGO_TARGET_DIR="$WASM_TARGET_DIR" cargo build "${CARGO_PROFILE[@]}" --target wasm32-unknown-unknown --bin containment
WASM_IN="$WASM_TARGET_DIR/wasm32-unknown-unknown/$PROFILE_DIR/containment.wasm"
[ -f "$WASM_IN" ] || die "cargo did not produce $WASM_IN"

mkdir -p "$DIST"
rm -f "$DIST/containment.js" "$DIST/containment_bg.wasm" "$DIST/index.html" "$DIST/loader.js"

say "wasm-bindgen → $DIST"
wasm-bindgen --target web --no-typescript --out-name containment --out-dir "$DIST" "$WASM_IN"
WASM_OUT="$DIST/containment_bg.wasm"
BINDGEN_BYTES="$(stat -c %s "$WASM_OUT")"

if [ "$RUN_WASM_OPT" = 1 ]; then
    say "wasm-opt -Oz (about 2 minutes; WASM_OPT=0 skips it)"
    "$WASM_OPT_BIN" -Oz "$WASM_OUT" -o "$WASM_OUT.opt"
    mv "$WASM_OUT.opt" "$WASM_OUT"
fi

# index.html is written for trunk; here its data-trunk link becomes our own module loader.
LOADER_TAG='<script type="module" src="./loader.js"></script>'
sed -E "s#<link data-trunk rel=\"rust\"[^>]*/>#$LOADER_TAG#" index.html >"$DIST/index.html"
grep -qF "$LOADER_TAG" "$DIST/index.html" || die "index.html has no <link data-trunk rel=\"rust\" ... /> to replace"
if [ "$SIMD_NOTE" = simd128 ]; then
    # The loader checks for SIMD128 first and names the fix where a browser lacks it.
    sed 's/^const NEEDS_SIMD = false;$/const NEEDS_SIMD = true;/' web/loader.js >"$DIST/loader.js"
    grep -q '^const NEEDS_SIMD = true;$' "$DIST/loader.js" || die "web/loader.js has no line 'const NEEDS_SIMD = false;'"
else
    cp web/loader.js "$DIST/loader.js"
fi
if [ -d assets ]; then
    mkdir -p "$DIST/assets"
    cp -r assets/. "$DIST/assets/"
fi

RAW_BYTES="$(stat -c %s "$WASM_OUT")"
GZ_BYTES="$(gzip -9 -c "$WASM_OUT" | wc -c)"
mib() { awk -v b="$1" 'BEGIN { printf "%.2f MiB", b / 1048576 }'; }
say "done: $DIST ($MODE, $SIMD_NOTE)"
say "wasm after wasm-bindgen: $BINDGEN_BYTES bytes ($(mib "$BINDGEN_BYTES"))"
say "wasm shipped:            $RAW_BYTES bytes ($(mib "$RAW_BYTES")), gzip -9: $GZ_BYTES bytes ($(mib "$GZ_BYTES"))"
