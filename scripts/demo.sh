#!/usr/bin/env bash
# Installs what meshlod needs, builds it, and simplifies the built-in trefoil-knot model to 5% of its faces,
# printing the statistics and the error measured against the original.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh build
cmake --preset release >/dev/null
cmake --build --preset release -j"$(nproc)" --target meshlod_cli
out=build/release/demo
mkdir -p "$out"
bin=build/release/apps/meshlod/meshlod
"$bin" generate trefoil "$out/trefoil.ply"
"$bin" info "$out/trefoil.ply"
"$bin" simplify "$out/trefoil.ply" "$out/trefoil-5pct.ply" --ratio 0.05 --measure
"$bin" info "$out/trefoil-5pct.ply" --reference "$out/trefoil.ply"
