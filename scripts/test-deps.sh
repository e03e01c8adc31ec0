#!/usr/bin/env bash
# Installs what the tests need; the README's test command runs it before
# `cargo test --workspace`.
#
# The differential tests run our curves and surfaces against OpenNURBS (rhino3dm) and
# geomdl through Python; they are part of the suite, never skipped, so the
# Python packages are installed first; so is the Khronos glTF validator (npm
# package gltf-validator, tests/gltf) that checks every glTF file we write,
# and three.js (npm package three, tests/gltf) that plays the morph-target
# animations we bake.
# The studio's tests (crates/armature-studio/tests) drive the app with
# egui_kittest and render snapshots with wgpu on mesa's software Vulkan
# adapter (llvmpipe): the Debian packages below provide it and what the
# eframe build links against.
# Set ARMATURE_PYTHON to use another interpreter than python3.
set -euo pipefail
cd "$(dirname "$0")/.."
debs=(pkg-config libwayland-dev libxkbcommon-dev mesa-vulkan-drivers)
missing=()
for deb in "${debs[@]}"; do
    dpkg -s "$deb" >/dev/null 2>&1 || missing+=("$deb")
done
if ((${#missing[@]})); then
    echo "installing Debian packages for the studio's tests: ${missing[*]}" >&2
    sudo=()
    [ "$(id -u)" -eq 0 ] || sudo=(sudo)
    "${sudo[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
PY="${ARMATURE_PYTHON:-python3}"
if ! "$PY" -c 'import rhino3dm, geomdl, trimesh, PIL' 2>/dev/null; then
    echo "installing the oracle's Python packages (tests/oracle/requirements.txt)" >&2
    "$PY" -m pip install --quiet --disable-pip-version-check -r tests/oracle/requirements.txt \
        || "$PY" -m pip install --quiet --disable-pip-version-check --break-system-packages \
            -r tests/oracle/requirements.txt
fi
if [ ! -d tests/gltf/node_modules/gltf-validator ] || [ ! -d tests/gltf/node_modules/three ]; then
    echo "installing the glTF validator and three.js (npm ci --prefix tests/gltf)" >&2
    npm ci --prefix tests/gltf --no-audit --no-fund --loglevel=error
fi
