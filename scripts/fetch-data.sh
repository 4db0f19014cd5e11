#!/usr/bin/env bash
# Gathers the real-world test meshes that Debian ships into a local cache, and prints the cache path.
#   - libcgal-demo: data/meshes/*.off from /usr/share/doc/libcgal-dev/data.tar.gz  -> CACHE/cgal/
#   - assimp-testmodels: everything under /usr/share/assimp/models                   -> CACHE/assimp/
# The cache is ${MESHLOD_DATA_CACHE:-$HOME/.cache/meshlod}. Idempotent: a stamp file makes a second run instant.
# Usage: scripts/fetch-data.sh [--force]
set -euo pipefail
cache=${MESHLOD_DATA_CACHE:-$HOME/.cache/meshlod}
stamp=$cache/.fetch-data-v1
if [[ ${1:-} == --force ]]; then rm -f "$stamp"; fi
if [[ -f $stamp ]]; then
  echo "$cache"
  exit 0
fi
mkdir -p "$cache"

cgal_tar=/usr/share/doc/libcgal-dev/data.tar.gz
if [[ -f $cgal_tar ]]; then
  rm -rf "$cache/cgal.partial" && mkdir -p "$cache/cgal.partial"
  tar -xzf "$cgal_tar" -C "$cache/cgal.partial" --strip-components=2 --wildcards 'data/meshes/*.off'
  rm -rf "$cache/cgal" && mv "$cache/cgal.partial" "$cache/cgal"
  echo "fetch-data: $(find "$cache/cgal" -type f | wc -l) CGAL meshes" >&2
else
  echo "fetch-data: $cgal_tar not found (apt-get install libcgal-demo); skipping CGAL meshes" >&2
fi

assimp_models=
if command -v dpkg >/dev/null && dpkg -L assimp-testmodels >/dev/null 2>&1; then
  assimp_models=$(dpkg -L assimp-testmodels | grep -m1 -E '/models$' || true)
fi
assimp_models=${assimp_models:-/usr/share/assimp/models}
if [[ -d $assimp_models ]]; then
  rm -rf "$cache/assimp.partial" && mkdir -p "$cache/assimp.partial"
  cp -R "$assimp_models/." "$cache/assimp.partial/"
  rm -rf "$cache/assimp" && mv "$cache/assimp.partial" "$cache/assimp"
  echo "fetch-data: $(find "$cache/assimp" -type f | wc -l) assimp test files" >&2
else
  echo "fetch-data: assimp-testmodels not installed; skipping its models" >&2
fi

touch "$stamp"
echo "$cache"
