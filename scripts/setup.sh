#!/usr/bin/env bash
# Idempotent set-up: installs only what is missing for building, serving and testing bodyfuse.
# Safe to run again at any time; every step checks first and skips what is already there.
set -euo pipefail
cd "$(dirname "$0")/.."

log() { printf '[setup] %s\n' "$*" >&2; }

WASM_PACK_VERSION=0.15.1
# The wasm-bindgen CLI must match the wasm-bindgen crate in Cargo.lock exactly.
WASM_BINDGEN_VERSION=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

if ! command -v cargo >/dev/null 2>&1; then
  log "cargo is missing: install Rust with rustup (https://rustup.rs) and run this again"; exit 1
fi
export PATH="$HOME/.cargo/bin:$PATH"

# wasm32-unknown-unknown: the browser package; wasm32-wasip1: benchmarks as WebAssembly under Node.
for target in wasm32-unknown-unknown wasm32-wasip1; do
  if rustup target list --installed | grep -qx "$target"; then
    log "$target target: present"
  else
    log "adding the $target target"; rustup target add "$target"
  fi
done

if [ "$(wasm-pack --version 2>/dev/null)" = "wasm-pack $WASM_PACK_VERSION" ]; then
  log "wasm-pack $WASM_PACK_VERSION: present"
else
  log "installing wasm-pack $WASM_PACK_VERSION (a few minutes)"
  cargo install wasm-pack --locked --version "$WASM_PACK_VERSION"
fi

if [ "$(wasm-bindgen --version 2>/dev/null)" = "wasm-bindgen $WASM_BINDGEN_VERSION" ]; then
  log "wasm-bindgen-cli $WASM_BINDGEN_VERSION: present"
else
  # Without --locked: the CLI's own lock file names crates the registry mirror may not have yet.
  log "installing wasm-bindgen-cli $WASM_BINDGEN_VERSION (several minutes)"
  cargo install wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION" --force
fi

if command -v chromium >/dev/null 2>&1 && command -v chromedriver >/dev/null 2>&1; then
  log "chromium and chromedriver: present"
else
  log "installing chromium and chromium-driver (apt)"
  as_root apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver
fi

if [ -d node_modules ] && [ node_modules/.package-lock.json -nt package-lock.json ]; then
  log "npm packages: present"
else
  log "installing npm packages"
  npm ci --no-audit --no-fund
fi
log "done"
