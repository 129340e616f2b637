#!/usr/bin/env bash
# Builds the wasm package the page loads into www/pkg (release, no downloads, no wasm-opt: see
# DESIGN.md "Toolchain"). Usage: scripts/build-wasm.sh [extra wasm-pack build flags]
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
# The release profile keeps line tables for native profiling; the page's package goes without.
export CARGO_PROFILE_RELEASE_DEBUG=false CARGO_PROFILE_RELEASE_STRIP=debuginfo
wasm-pack build --target web --release --mode no-install --no-pack --out-dir www/pkg "$@"
ls -l www/pkg/*.wasm
