#!/usr/bin/env bash
# Runs the CLI over every real mesh of the data cache (scripts/fetch-data.sh):
#   - every CGAL mesh: info, simplify to 10 %, compare with its simplification; each must exit 0 and print JSON
#     with the documented keys;
#   - every assimp test file in a format meshlod reads: info must exit 0, or 3 with a one-line error naming the
#     file (malformed files) — never a crash, a hang or another status;
#   - the USGS DEM through `meshlod terrain`, as an ESRI grid and as a GeoTIFF (when gdal-bin is installed).
# Usage: tests/integration/real_data.sh MESHLOD_BINARY [CACHE_DIR]
set -euo pipefail
bin=$1
cache=${2:-${MESHLOD_DATA_CACHE:-$HOME/.cache/meshlod}}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
checked=0

json_has() {  # json_has FILE KEY...: every key present at the top level
  local file=$1
  shift
  for key in "$@"; do
    grep -q "\"$key\":" "$file" || { echo "missing key $key in $(cat "$file")"; return 1; }
  done
}

for mesh in "$cache"/cgal/*.off; do
  [[ -e $mesh ]] || break
  name=$(basename "$mesh" .off)
  if ! timeout 120 "$bin" info --json "$mesh" >"$work/info.json" 2>"$work/err"; then
    echo "FAIL info $name: $(cat "$work/err")"; fail=1; continue
  fi
  json_has "$work/info.json" vertices faces genus manifold volume bbox_min || fail=1
  faces=$(sed -E 's/.*"triangles":([0-9]+).*/\1/' "$work/info.json")
  if ((faces < 8)); then checked=$((checked + 1)); continue; fi
  if ! timeout 300 "$bin" simplify -q --ratio 0.1 "$mesh" "$work/simple.ply" 2>"$work/err"; then
    echo "FAIL simplify $name: $(cat "$work/err")"; fail=1; continue
  fi
  if ! timeout 300 "$bin" compare --json --samples 50000 "$mesh" "$work/simple.ply" >"$work/compare.json" 2>"$work/err"; then
    echo "FAIL compare $name: $(cat "$work/err")"; fail=1; continue
  fi
  json_has "$work/compare.json" a_to_b b_to_a hausdorff diagonal samples || fail=1
  checked=$((checked + 1))
done

while IFS= read -r -d '' file; do
  status=0
  timeout 60 "$bin" info -q "$file" >/dev/null 2>"$work/err" || status=$?
  if [[ $status -eq 3 ]]; then
    if [[ $(wc -l <"$work/err") -ne 1 ]] || ! grep -qF "$(basename "$file")" "$work/err"; then
      echo "FAIL $file: the error is not one line naming the file: $(cat "$work/err")"; fail=1
    fi
  elif [[ $status -ne 0 ]]; then
    echo "FAIL $file: exit status $status: $(cat "$work/err")"; fail=1
  fi
  checked=$((checked + 1))
done < <(find "$cache/assimp" -type f \( -iname '*.obj' -o -iname '*.ply' -o -iname '*.off' -o -iname '*.stl' \
            -o -iname '*.gltf' -o -iname '*.glb' \) -print0 2>/dev/null)

# The USGS DEM as a GeoTIFF (gdal-bin) must give the same terrain (faces, vertices, max error) as its ESRI grid:
# this runs the CLI's GDAL reader, which loads libgdal at run time, in a process that has not linked it.
dem=$cache/terrain/jacksboro_fault_dem.asc
if [[ -f $dem ]] && command -v gdal_translate >/dev/null; then
  gdal_translate -q -of GTiff -a_srs EPSG:4326 "$dem" "$work/dem.tif"
  : >"$work/dem.faces"
  for raster in "$dem" "$work/dem.tif"; do
    if ! timeout 120 "$bin" terrain --json --max-error 5 "$raster" "$work/dem.obj" >"$work/dem.json" 2>"$work/err"; then
      if grep -q "built with GDAL" "$work/err"; then echo "real_data: meshlod built without GDAL; no GeoTIFF check"
      else echo "FAIL terrain $raster: $(cat "$work/err")"; fail=1; fi
      continue
    fi
    grep -o '"faces":[0-9]*,"vertices":[0-9]*,"max_error":[^,]*' "$work/dem.json" >>"$work/dem.faces"
  done
  if [[ $(sort -u "$work/dem.faces" | wc -l) -gt 1 ]]; then
    echo "FAIL terrain: the ESRI grid and the GeoTIFF of the same DEM differ: $(tr '\n' ' ' <"$work/dem.faces")"; fail=1
  fi
  checked=$((checked + 1))
fi

if ((checked == 0)); then
  echo "real_data: no meshes in $cache (run scripts/fetch-data.sh)"; exit 1
fi
if ((fail)); then echo "real_data: failures above"; exit 1; fi
echo "real_data: $checked files checked, no failure"
