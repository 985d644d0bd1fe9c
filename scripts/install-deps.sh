#!/usr/bin/env bash
# Installs the Debian 12 packages shade needs to build, test and benchmark, when they are
# missing. Uses sudo when not run as root. Safe to run again: it does nothing when all are there.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libtbb-dev libembree-dev libstb-dev libcli11-dev libopenexr-dev libpng-dev fonts-dejavu-core
  libassimp-dev libtinygltf-dev libdraco-dev nlohmann-json3-dev
  libgtest-dev libbenchmark-dev
  libopenmpi-dev openmpi-bin
  libglfw3-dev libimgui-dev xvfb xauth libgl1-mesa-dri
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# The viewer compiles Dear ImGui's GLFW and OpenGL 3 backends from the copies libimgui-dev ships
# under /usr/share/doc; container images that exclude /usr/share/doc from dpkg lose them, so the
# package is then (re)installed with that folder included.
backends=/usr/share/doc/libimgui-dev/examples/backends/imgui_impl_glfw.cpp
[ ${#missing[@]} -eq 0 ] && [ -f "$backends" ] && exit 0

echo "install-deps: installing ${missing[*]:-libimgui-dev (its backend sources)}" >&2
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
[ ${#missing[@]} -eq 0 ] || "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
if [ ! -f "$backends" ]; then
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends --reinstall \
    -o Dpkg::Options::="--path-include=/usr/share/doc/libimgui-dev/*" libimgui-dev
fi
