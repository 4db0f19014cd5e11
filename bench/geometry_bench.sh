#!/usr/bin/env bash
# Builds and runs bench/geometry_bench.cpp (Loop subdivision: meshlod vs OpenMesh vs CGAL) against the library of a
# Release build directory. There is no bench/CMakeLists.txt yet, so this compiles with one direct command.
# Usage: bench/geometry_bench.sh [BUILD_DIR] [benchmark flags...]     (default BUILD_DIR: build-geometry)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build-geometry}
shift || true
cmake --build "$build" --target meshlod -j2
g++ -std=c++20 -O3 -DNDEBUG -frounding-math -I"$root/include" -I/usr/include/eigen3 \
    "$root/bench/geometry_bench.cpp" "$build/src/libmeshlod.a" \
    -lbenchmark -lOpenMeshTools -lOpenMeshCore -lfmt -ltbb -lgmp -lmpfr -pthread -o "$build/geometry_bench"
"$build/geometry_bench" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true "$@"
