#!/usr/bin/env bash
# Runs every check CI runs: formatting, lints (with and without the default `app` feature), the
# tests (release build) and that the benchmarks compile. Installs missing system packages first.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/deps.sh test

# Headless machines: software rendering and a private runtime folder for Mesa.
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
chmod 700 "$XDG_RUNTIME_DIR"

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy --all-targets -- -D warnings"
cargo clippy --all-targets --quiet -- -D warnings
echo "== without the app feature: cargo clippy --no-default-features --all-targets -- -D warnings"
cargo clippy --no-default-features --all-targets --quiet -- -D warnings
echo "== the library and program as dependents build them (no test fixtures): cargo clippy --lib --bins"
cargo clippy --lib --bins --quiet -- -D warnings
cargo clippy --no-default-features --lib --bins --quiet -- -D warnings
echo "== the documentation's links: cargo doc --no-deps with -D warnings"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --quiet
echo "== without the app feature, no window or audio device crates"
tree=$(cargo tree --no-default-features -e normal --prefix none)
if grep -E "^(eframe|egui|egui-wgpu|rodio|rfd|cpal|winit) " <<<"$tree"; then
    echo "the library without the app feature depends on the crates above" >&2
    exit 1
fi
echo "== cargo test --release"
RUSTDOCFLAGS="-D warnings" cargo test --release --quiet
echo "== cargo bench --no-run"
cargo bench --no-run --quiet
echo "all checks passed"
