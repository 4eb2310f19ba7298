#!/usr/bin/env bash
# telewalk set-up: installs every Debian package the project uses (idempotent), then configures
# and builds a Release tree into build/ with two jobs. Usage: ./setup.sh [--no-build] [extra cmake args]
set -euo pipefail
cd "$(dirname "$0")"

PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev liburdfdom-dev libtinyxml-dev libsimbody-dev libmujoco-dev
  coinor-libipopt-dev libnlopt-cxx-dev libceres-dev
  libtomlplusplus-dev libcli11-dev libfmt-dev libspdlog-dev
  libgtest-dev libgmock-dev libbenchmark-dev libmatio-dev
  libzmq3-dev cppzmq-dev
  python3-numpy python3-scipy
  python3-matplotlib python3-pil libcpp-httplib-dev chromium
  clang libclang-rt-14-dev
  slurm-wlm munge
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
# apt-get update always runs first so that a fresh machine finds the packages.
$SUDO apt-get update -qq
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#PACKAGES[@]} Debian packages already installed"
fi

# The 3D view's browser side (three.js, urdf-loader; versions pinned by src/apps/view/package-lock.json)
# into src/apps/view/node_modules (git-ignored); skipped when those versions are already there.
view_modules_ok() {
  grep -qs '"version": "0.187.0"' src/apps/view/node_modules/three/package.json &&
    grep -qs '"version": "0.13.0"' src/apps/view/node_modules/urdf-loader/package.json
}
if view_modules_ok; then
  echo "setup: src/apps/view/node_modules up to date"
else
  (cd src/apps/view && npm ci --no-audit --no-fund --loglevel=error)
fi

if [ "${1:-}" = "--no-build" ]; then exit 0; fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build -j2
echo "setup: built build/bin/telewalk"
