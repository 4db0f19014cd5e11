#!/usr/bin/env bash
# Gathers the real-world test meshes that Debian ships into a local cache, and prints the cache path.
#   - libcgal-demo: data/meshes/*.off from /usr/share/doc/libcgal-dev/data.tar.gz  -> CACHE/cgal/
#   - assimp-testmodels: everything under /usr/share/assimp/models                   -> CACHE/assimp/
#   - python-matplotlib-data's USGS DEM sample_data/jacksboro_fault_dem.npz (the .deb is downloaded with
#     apt-get download, not installed) converted to an ESRI ASCII grid                 -> CACHE/terrain/
# The cache is ${MESHLOD_DATA_CACHE:-$HOME/.cache/meshlod}. Idempotent: a stamp file makes a second run instant.
# Usage: scripts/fetch-data.sh [--force]
set -euo pipefail
cache=${MESHLOD_DATA_CACHE:-$HOME/.cache/meshlod}
stamp=$cache/.fetch-data-v2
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

# The Jacksboro fault DEM: 403 x 344 int16 heights (metres), 3 arc-second cells in WGS84 longitude/latitude.
# The .npz is a zip of .npy arrays; xmin/xmax and ymin/ymax are the outer pixel edges (ymin is the north edge:
# row 0 is north). Converted with python3's standard library only.
if [[ ! -f $cache/terrain/jacksboro_fault_dem.asc ]]; then
  mkdir -p "$cache/terrain" && work=$(mktemp -d)
  if ! command -v python3 >/dev/null; then
    echo "fetch-data: python3 not found; skipping the DEM" >&2
  elif (cd "$work" && apt-get download python-matplotlib-data >/dev/null 2>&1); then
    dpkg-deb --fsys-tarfile "$work"/python-matplotlib-data_*.deb |
      tar -x -O --wildcards '*/sample_data/jacksboro_fault_dem.npz' > "$work/dem.npz"
    python3 - "$work/dem.npz" "$cache/terrain/jacksboro_fault_dem.asc" <<'PY'
import ast, struct, sys, zipfile
def npy(blob):
    assert blob[:6] == b"\x93NUMPY", "not a .npy array"
    major = blob[6]
    (n,), start = (struct.unpack("<H", blob[8:10]), 10) if major == 1 else (struct.unpack("<I", blob[8:12]), 12)
    head = ast.literal_eval(blob[start:start + n].decode("latin1"))
    assert not head["fortran_order"]
    fmt = {"<i2": "h", "<f8": "d"}[head["descr"]]
    data = blob[start + n:]
    count = len(data) // struct.calcsize(fmt)
    return head["shape"], struct.unpack("<%d%s" % (count, fmt), data)
z = zipfile.ZipFile(sys.argv[1])
get = lambda name: npy(z.read(name + ".npy"))
(rows, cols), heights = get("elevation")
dx, xmin, ymax_edge_south = get("dx")[1][0], get("xmin")[1][0], get("ymax")[1][0]
with open(sys.argv[2], "w") as out:
    out.write("ncols %d\nnrows %d\nxllcorner %.17g\nyllcorner %.17g\ncellsize %.17g\n" % (cols, rows, xmin, ymax_edge_south, dx))
    for r in range(rows):
        out.write(" ".join(str(v) for v in heights[r * cols:(r + 1) * cols]) + "\n")
PY
    echo "fetch-data: USGS Jacksboro fault DEM -> $cache/terrain/jacksboro_fault_dem.asc" >&2
  else
    echo "fetch-data: apt-get download python-matplotlib-data failed (run apt-get update); skipping the DEM" >&2
  fi
  rm -rf "$work"
fi

touch "$stamp"
echo "$cache"
