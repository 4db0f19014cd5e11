#!/usr/bin/env bash
# Installs the Debian 12 packages meshlod needs to build, test and benchmark.
# Usage: scripts/install-deps.sh [build|test|bench]   (each level includes the previous)
set -euo pipefail
level=${1:-build}

# libgdal-dev: GeoTIFF and the other GDAL rasters for `meshlod terrain` (optional at configure time; ~70 s to install)
build_pkgs=(cmake g++ make pkg-config libeigen3-dev libcli11-dev libfmt-dev libtinygltf-dev nlohmann-json3-dev
            libstb-dev libtbb-dev libgdal-dev)
# python3: scripts/fetch-data.sh converts the USGS DEM (.npz) to .asc with its standard library;
# gdal-bin: tests/integration/real_data.sh converts it to a GeoTIFF (gdal_translate)
test_pkgs=(libgtest-dev libgmock-dev clang libclang-rt-14-dev libcgal-demo assimp-testmodels libcgal-dev libopenmesh-dev
           python3 gdal-bin)
# libopen3d-dev: the ICP peer of bench/icp_bench.cpp (optional at configure time; ~90 s, 49 packages)
# libembree-dev: the closest-point peer of bench/metrics_bench.cpp (optional at configure time)
# libopenvdb-dev: the level-set meshing peer of bench/solid_bench.cpp (optional at configure time)
# libdraco-dev: the single-rate codec peer of bench/pm_peers_bench.cpp (optional at configure time)
bench_pkgs=(libbenchmark-dev libassimp-dev libmeshoptimizer-dev libcgal-dev libopenmesh-dev libopenmesh-apps meshlab xvfb xauth time
            libnanoflann-dev libopen3d-dev libembree-dev libopenvdb-dev libdraco-dev)

# delatin and martini (bench/terrain_peers.sh) come from the npm registry; a machine whose Node.js is not Debian's
# (NodeSource's nodejs conflicts with Debian's npm) already has npm, so Debian's is installed only where none is.
command -v npm >/dev/null || bench_pkgs+=(nodejs npm)

pkgs=("${build_pkgs[@]}")
[[ $level == test || $level == bench ]] && pkgs+=("${test_pkgs[@]}")
[[ $level == bench ]] && pkgs+=("${bench_pkgs[@]}")

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
  if [[ $(id -u) -ne 0 ]]; then
    echo "install-deps: missing packages: ${missing[*]} (run as root to install them)" >&2
    exit 1
  fi
  echo "install-deps: installing ${missing[*]}" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
