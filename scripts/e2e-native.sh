#!/usr/bin/env bash
# Native end-to-end smoke test: runs the app (target/release/containment, no subcommand) under a fresh Xvfb display
# for a few seconds, takes a screenshot of the screen, and checks the app is still alive, the picture is not blank,
# and a second screenshot 2 s later differs (the simulation is running, the window is not frozen).
#
#   scripts/e2e-native.sh        (E2E_OUT=dir, default target/e2e; NATIVE_SECS=8 how long to run;
#                                 WGPU_BACKEND=gl to use GL on llvmpipe instead of Vulkan on lavapipe;
#                                 CONTAINMENT_PRESET=swarm:1000:auv (or a preset name) to start the app
#                                 on that scenario; the status line then gives its fps and real-time factor)
#
# Rendering is software (Mesa lavapipe or llvmpipe): no GPU needed.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
OUT="${E2E_OUT:-$TARGET_DIR/e2e}"
SECS="${NATIVE_SECS:-8}"
BIN="$TARGET_DIR/release/containment"
SHOT="$OUT/native.png"
APP_LOG="$OUT/native.log"
MIN_COLOURS=32

say() { echo "e2e-native: $*"; }
die() { echo "e2e-native: error: $*" >&2; exit 1; }

"$ROOT/scripts/install-system-deps.sh"
say "cargo build --release --bin containment"
cargo build --release --bin containment
[ -x "$BIN" ] || die "no binary at $BIN"
mkdir -p "$OUT"
rm -f "$SHOT"

# --- a display nobody else uses --------------------------------------------------------------------------------
# Xvfb picks a free display itself and writes its number once it accepts connections (-displayfd): choosing one by
# its lock file and then waiting for `xdpyinfo` raced with other X servers starting or stopping meanwhile (once the
# app failed with "Failed to open connection to X server" right after xdpyinfo had answered).
DISPLAY_FILE="$OUT/xvfb.display"
: >"$DISPLAY_FILE"
# -noreset: the server does not reset when its last client (xdpyinfo below) disconnects, so the app never connects
# during a reset.
Xvfb -displayfd 3 -screen 0 1280x800x24 -nolisten tcp -noreset 3>"$DISPLAY_FILE" >"$OUT/xvfb.log" 2>&1 &
XVFB_PID=$!
APP_PID=""
XDG_TMP=""
cleanup() {
    if [ -n "$APP_PID" ]; then kill "$APP_PID" 2>/dev/null || true; wait "$APP_PID" 2>/dev/null || true; fi
    kill "$XVFB_PID" 2>/dev/null || true
    wait "$XVFB_PID" 2>/dev/null || true
    if [ -n "$XDG_TMP" ]; then rm -rf "$XDG_TMP"; fi
}
trap cleanup EXIT
# winit/wgpu look for a runtime dir (Wayland socket, shader caches); a headless shell often has none.
if [ -z "${XDG_RUNTIME_DIR:-}" ] || [ ! -d "$XDG_RUNTIME_DIR" ]; then
    XDG_TMP="$(mktemp -d -t e2e-native-xdg.XXXXXX)"
    chmod 700 "$XDG_TMP"
    export XDG_RUNTIME_DIR="$XDG_TMP"
fi
DISPLAY_NUM=""
for _ in $(seq 1 100); do
    DISPLAY_NUM="$(tr -dc 0-9 <"$DISPLAY_FILE")"
    [ -n "$DISPLAY_NUM" ] && break
    kill -0 "$XVFB_PID" 2>/dev/null || die "Xvfb exited; its log: $(cat "$OUT/xvfb.log")"
    sleep 0.1
done
[ -n "$DISPLAY_NUM" ] || die "Xvfb gave no display within 10 s; its log: $(cat "$OUT/xvfb.log")"
export DISPLAY=":$DISPLAY_NUM"
xdpyinfo >/dev/null 2>&1 || die "Xvfb on $DISPLAY does not answer; its log: $(cat "$OUT/xvfb.log")"
say "Xvfb on $DISPLAY (1280x800x24)"

# --- the app -----------------------------------------------------------------------------------------------------
# CONTAINMENT_STATUS_FILE: the app writes its status JSON there once a second (read below for fps/rtf).
STATUS_FILE="$OUT/native-status.json"
rm -f "$STATUS_FILE"
# Start the app and wait (up to 10 s) for its window; WIN stays empty if it exited first.
launch_app() {
    CONTAINMENT_STATUS_FILE="$STATUS_FILE" "$BIN" >"$APP_LOG" 2>&1 &
    APP_PID=$!
    say "started $BIN (pid $APP_PID), running ${SECS} s"
    WIN=""
    for _ in $(seq 1 100); do
        kill -0 "$APP_PID" 2>/dev/null || break
        WIN="$(xdotool search --pid "$APP_PID" 2>/dev/null | tail -n 1 || true)"
        [ -n "$WIN" ] && break
        sleep 0.1
    done
}
launch_app
# Twice in a few dozen runs (each time straight after cargo had rebuilt the binary) the app's XOpenDisplay failed
# although xdpyinfo had just answered on the same display and Xvfb was still alive seconds later. That is the X
# server's start-up, not the app: say so with both logs, and start the app once more. An app that cannot use the
# display fails again and the test fails.
if [ -z "$WIN" ] && ! kill -0 "$APP_PID" 2>/dev/null && grep -q "Failed to open connection to X server" "$APP_LOG"; then
    wait "$APP_PID" 2>/dev/null || true
    say "the app could not connect to $DISPLAY at start-up: $(tail -n 3 "$APP_LOG")"
    say "xdpyinfo now: $(xdpyinfo >/dev/null 2>&1 && echo answers || echo 'no answer'); Xvfb log: $(cat "$OUT/xvfb.log")"
    sleep 1
    say "starting the app once more"
    launch_app
fi
# No window manager: fill the screen with the app's window once it is mapped, so the screenshot shows a full UI.
if [ -n "$WIN" ]; then
    xdotool windowmove "$WIN" 0 0 windowsize "$WIN" 1280 800 || say "could not resize the window (kept its own size)"
fi
sleep "$SECS"

if ! kill -0 "$APP_PID" 2>/dev/null; then
    wait "$APP_PID" && rc=0 || rc=$?
    APP_PID=""
    tail -n 30 "$APP_LOG" >&2
    kill -0 "$XVFB_PID" 2>/dev/null || say "Xvfb ($DISPLAY) had exited too; its log: $(cat "$OUT/xvfb.log")"
    die "the app exited (code $rc) within ${SECS} s; log: $APP_LOG"
fi
[ -n "$WIN" ] || die "the app is running but mapped no window on $DISPLAY; log: $APP_LOG"

import -window root "$SHOT"
COLOURS="$(identify -format %k "$SHOT")"
say "screenshot $SHOT: $COLOURS distinct colours"
[ "$COLOURS" -ge "$MIN_COLOURS" ] || die "the screenshot looks blank ($COLOURS colours < $MIN_COLOURS): $SHOT"

# A second screenshot a little later must differ: the paper preset plays, so time label, plots and bodies move.
# (A frozen or hung window would pass the colour check but not this one.)
sleep 2
SHOT2="$OUT/native-later.png"
import -window root "$SHOT2"
CHANGED="$(compare -metric AE "$SHOT" "$SHOT2" null: 2>&1 || true)"
CHANGED="${CHANGED%% *}"
say "pixels changed over 2 s: $CHANGED"
case "$CHANGED" in
    '' | *[!0-9.e+]*) die "could not compare the two screenshots: $CHANGED" ;;
esac
awk -v c="$CHANGED" 'BEGIN { exit !(c > 0) }' || die "the window did not change in 2 s: is the app frozen or paused? ($SHOT, $SHOT2)"

# Still alive after the screenshots?
kill -0 "$APP_PID" 2>/dev/null || die "the app died while being screenshot; log: $APP_LOG"
if [ -s "$STATUS_FILE" ]; then
    say "app status: $(tr -d '\n' <"$STATUS_FILE")"
fi
if grep -qiE "panicked|\berror\b" "$APP_LOG"; then
    say "note: the app log mentions errors:"
    grep -iE "panicked|\berror\b" "$APP_LOG" | head -n 10
fi
if [ "${WGPU_BACKEND:-}" = gl ]; then RENDERER="GL on Mesa llvmpipe"; else RENDERER="wgpu default, Vulkan on Mesa lavapipe"; fi
say "PASS (software rendering: $RENDERER, under Xvfb); screenshot: $SHOT"
