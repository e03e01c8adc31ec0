#!/usr/bin/env bash
# Builds the studio for the browser into target/studio-web (index.html, the
# wasm module and its JS glue). Needs the wasm32 target and wasm-bindgen-cli
# at the version in Cargo.lock; installs both when they are missing.
#   bash scripts/build-web.sh && node crates/armature-studio/web/serve.mjs
set -euo pipefail
cd "$(dirname "$0")/.."
out=target/studio-web
profile=${STUDIO_WEB_PROFILE:-release}
want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
    echo "installing the wasm32-unknown-unknown target" >&2
    rustup target add wasm32-unknown-unknown
fi
have=$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }' || true)
if [ "$have" != "$want" ]; then
    # Not --locked: wasm-bindgen-cli's own lock file pins a webpki-roots that conflicts.
    echo "installing wasm-bindgen-cli $want (found '${have:-none}')" >&2
    cargo install wasm-bindgen-cli --version "$want" --force
fi
flag=--release
[ "$profile" = dev ] && flag=
cargo build $flag --target wasm32-unknown-unknown -p armature-studio --lib
dir=release
[ "$profile" = dev ] && dir=debug
rm -rf "$out"
mkdir -p "$out"
wasm-bindgen --target web --no-typescript --out-dir "$out" \
    "target/wasm32-unknown-unknown/$dir/armature_studio.wasm"
cp crates/armature-studio/web/index.html "$out/"
ls -l "$out" >&2
echo "built $out: serve it with  node crates/armature-studio/web/serve.mjs $out 8080" >&2
