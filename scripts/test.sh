#!/usr/bin/env bash
# Every test layer, in order: native `cargo test`, the core in headless Chromium
# (`wasm-pack test`, page and dedicated worker), then the end-to-end browser test of the page.
# Installs what is missing first (scripts/setup.sh). Exits non-zero at the first failing layer.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"

summary=()
layer() {
  local name=$1; shift
  local start=$SECONDS
  printf '\n[test] === %s: %s\n' "$name" "$*" >&2
  "$@"
  summary+=("$(printf '%-28s %4ds' "$name" $((SECONDS - start)))")
}

layer "setup" bash scripts/setup.sh
layer "cargo test (native)" cargo test --locked
layer "wasm-pack test (chromium)" wasm-pack test --headless --chrome --mode no-install
layer "build wasm package" bash scripts/build-wasm.sh
layer "end-to-end (chromium)" node tests/e2e/run.mjs

printf '\n[test] all layers passed\n' >&2
printf '  %s\n' "${summary[@]}" >&2
