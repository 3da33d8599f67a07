#!/usr/bin/env bash
# Every test of the project, headless: formatting, lints, the core and CLI tests without any GUI
# crate, the core built for wasm32, the app's egui_kittest UI tests, then the native app under
# Xvfb, the Python package (pytest) and the web build in headless Chromium (WebGL2 and WebGPU).
# The README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."
step() { printf '\n==> %s\n' "$*"; }

command -v rustup >/dev/null && rustup component list --installed 2>/dev/null | grep -q '^clippy' || rustup component add clippy rustfmt
rustup target list --installed | grep -q wasm32-unknown-unknown || rustup target add wasm32-unknown-unknown

step "cargo fmt --check"
cargo fmt --all -- --check
step "clippy (core only, and with the app)"
cargo clippy --no-default-features --all-targets -- -D warnings
cargo clippy --no-default-features --features parallel --all-targets -- -D warnings
cargo clippy --all-targets -- -D warnings
step "core compiles for wasm32 without the app (and the wasm bench harness)"
cargo check --no-default-features --lib --target wasm32-unknown-unknown
# … and the node harness over it (web/wasm-bench, its own package), linted as the rest.
cargo clippy --manifest-path web/wasm-bench/Cargo.toml --target wasm32-unknown-unknown -- -D warnings
step "core, CLI and figure tests (no GUI crates), bad-input tests and 60 s of fuzzing"
CONTAINMENT_FUZZ_SECS=60 cargo test --no-default-features --features parallel
step "app UI tests (egui_kittest, no GPU)"
cargo test --test app_ui
cargo test --test app_bad_input
cargo test --test app_compare
cargo test --test app_sweep
cargo test --test app_vehicle
cargo test --test app_network
cargo test --test app_link
cargo test --test app_equations
cargo test --test app_learn
step "the Export menu (figures = CLI files, window CSV, 3D-view PNG on a headless wgpu device)"
cargo test --test app_exports
step "one hour of simulated time, memory bounded (counting allocator)"
cargo test --test long_run
step "native app under Xvfb"
bash scripts/e2e-native.sh
step "Python package (pyo3 wheel, pytest)"
bash scripts/test-python.sh
step "web app in headless Chromium (WebGL2 and WebGPU)"
bash scripts/e2e-web.sh
step "all tests passed"
