#!/usr/bin/env bash
# Installs telewalk from build/ into a prefix, builds examples/ against the installed package (a
# separate CMake project, as another project would) and runs each example; each checks its own result.
# Usage: examples/run.sh [PREFIX]   (default: build/install)
set -euo pipefail
cd "$(dirname "$0")/.."
prefix="$(realpath -m "${1:-build/install}")"
cmake --install build --prefix "$prefix" > build/install.log
cmake -S examples -B build/examples -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > build/examples.log
cmake --build build/examples -j2 >> build/examples.log || { tail -40 build/examples.log; exit 1; }
for e in solve_qp embed_controller custom_backend; do
  echo "examples: $e"
  build/examples/$e
done
echo "examples: all three built against $prefix and passed"
