#!/usr/bin/env bash
# Installs the Debian packages that the native and browser end-to-end tests need:
# Xvfb + Mesa (lavapipe/llvmpipe) for the native app, ImageMagick and xdotool for screenshots
# and input, Debian's chromium for the browser tests. Idempotent: does nothing when all are present.
set -euo pipefail

PACKAGES=(xvfb mesa-vulkan-drivers libgl1-mesa-dri imagemagick xdotool chromium chromium-driver)

missing=()
for pkg in "${PACKAGES[@]}"; do
    # dpkg -s exits 0 for removed-but-configured packages too, so check the status line.
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$pkg")
    fi
done

if [ ${#missing[@]} -eq 0 ]; then
    echo "install-system-deps: all present (${PACKAGES[*]})"
    exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then
        SUDO="sudo"
    else
        echo "install-system-deps: need root (or sudo) to install: ${missing[*]}" >&2
        exit 1
    fi
fi

echo "install-system-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
# Another apt run (a colleague, unattended-upgrades) may hold the lock: wait for it rather than fail.
APT_WAIT=(-o DPkg::Lock::Timeout=600)
log="$(mktemp -t install-system-deps.XXXXXX.log)"
# dpkg's progress is long: keep it in a log and show its tail only when something fails.
if ! { $SUDO apt-get "${APT_WAIT[@]}" update -qq \
        && $SUDO apt-get "${APT_WAIT[@]}" install -y -qq --no-install-recommends "${missing[@]}"; } >"$log" 2>&1; then
    tail -n 40 "$log" >&2
    echo "install-system-deps: apt-get failed (full log: $log)" >&2
    exit 1
fi
rm -f "$log"
echo "install-system-deps: done"
