#!/usr/bin/env bash
# Builds every feature plugin to plugins/dist/NAME.wasm, reproducibly, with Debian's Rust
# (rustc-web and cargo-web, pinned below) and build-std: the rustup toolchain has no wasm32
# standard library. Installs the Debian packages when they are missing (needs root or sudo).
#
#   plugins/build.sh           build into plugins/dist
#   plugins/build.sh --check   build into a temporary folder and fail if anything differs from
#                              plugins/dist (CI runs this)
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
pin="1.96.0+dfsg1-1~deb12u2"
plugins=(motion-edge hough-lines silhouette)

mode=build
case "${1:-}" in
  "") ;;
  --check) mode=check ;;
  *) echo "usage: plugins/build.sh [--check]" >&2; exit 2 ;;
esac

ensure_toolchain() {
  local missing=0 pkg v
  for pkg in rustc-web cargo-web rust-web-src; do
    v="$(dpkg-query -W -f='${Version}' "$pkg" 2>/dev/null || true)"
    [ "$v" = "$pin" ] || missing=1
  done
  [ "$missing" = 0 ] && return
  local sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo"
  echo "plugins: installing Debian's rustc-web, cargo-web, rust-web-src $pin" >&2
  if ! apt-cache madison rustc-web 2>/dev/null | grep -qF "$pin"; then
    $sudo apt-get update -qq
  fi
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq \
    "rustc-web=$pin" "cargo-web=$pin" "rust-web-src=$pin" >/dev/null
}

# The linker: rust-lld from the machine's rustup toolchain (Debian's rustc-web has none).
find_lld() {
  local rustc_path sysroot
  rustc_path="$(rustup which rustc 2>/dev/null || true)"
  [ -n "$rustc_path" ] || { echo "plugins: rustup's rustc not found (needed for rust-lld)" >&2; exit 1; }
  sysroot="$("$rustc_path" --print sysroot)"
  lld="$sysroot/lib/rustlib/x86_64-unknown-linux-gnu/bin/rust-lld"
  [ -x "$lld" ] || { echo "plugins: $lld not found" >&2; exit 1; }
}

build_into() {
  local out="$1" target="$2" p
  mkdir -p "$out"
  (
    cd "$here"
    unset CARGO_TARGET_DIR CARGO_BUILD_RUSTFLAGS
    export RUSTC=/usr/bin/rustc RUSTC_BOOTSTRAP=1 CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_LINKER="$lld"
    # Same bytes on every machine: no paths of this checkout, the cargo home or the sysroot.
    export RUSTFLAGS="-C target-feature=+simd128 --remap-path-prefix=$here=/ww/plugins --remap-path-prefix=${CARGO_HOME:-$HOME/.cargo}=/cargo --remap-path-prefix=/usr/lib/rustlib/src/rust=/rust"
    for p in "${plugins[@]}"; do
      /usr/bin/cargo rustc --quiet --locked --release --target wasm32-unknown-unknown -p "ww-plugin-$p" \
        --crate-type cdylib -Zbuild-std=core,alloc --target-dir "$target"
      cp "$target/wasm32-unknown-unknown/release/ww_plugin_${p//-/_}.wasm" "$out/$p.wasm"
    done
  )
}

ensure_toolchain
find_lld

if [ "$mode" = build ]; then
  build_into "$here/dist" "$here/target"
  for p in "${plugins[@]}"; do
    printf '%s  %s bytes  %s\n' "$(sha256sum "$here/dist/$p.wasm" | cut -c1-16)" "$(stat -c %s "$here/dist/$p.wasm")" "dist/$p.wasm"
  done
  exit 0
fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
build_into "$tmp/dist" "$tmp/target"
status=0
for p in "${plugins[@]}"; do
  if ! cmp -s "$tmp/dist/$p.wasm" "$here/dist/$p.wasm"; then
    echo "plugins: dist/$p.wasm differs from a fresh build: run plugins/build.sh and commit plugins/dist" >&2
    status=1
  fi
done
[ "$status" = 0 ] && echo "plugins: dist/ matches a fresh build (${plugins[*]})"
exit "$status"
