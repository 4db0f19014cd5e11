#!/usr/bin/env bash
# Tiled triangulation of a 16,385^2 height field (268 M samples): time, peak memory, triangles and the error
# verified by `meshlod terrain --check`, for both methods. The raster is generated under /tmp (never committed):
# ridged fractal noise (bench/ridged_raster.cpp, needs libpng-dev), 16-bit PNG, heights = value * 0.05 m (0-3,277 m).
#
# Usage: bench/terrain_large.sh [MESHLOD_BINARY] [TOLERANCE=1] [TILE_SIZE=2048] [SIDE=16385]
#   WORK (default /tmp/meshlod-terrain-large) holds the raster and the meshes (~0.5 GB).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
meshlod=${1:-$here/../build/terrain/apps/meshlod/meshlod}
tolerance=${2:-1}
tile=${3:-2048}
side=${4:-16385}
work=${WORK:-/tmp/meshlod-terrain-large}
mkdir -p "$work"
raster=$work/ridged_$side.png
if [[ ! -s $raster ]]; then
  g++ -O2 -o "$work/ridged_raster" "$here/ridged_raster.cpp" -lpng
  "$work/ridged_raster" "$raster" "$side"
fi

field() {  # file key -> value of "key" in the one-line JSON ("-" when absent)
  grep -q "\"$2\":" "$1" && sed -E "s/.*\"$2\":([^,}]*).*/\1/" "$1" || echo -
}
measured() {  # /usr/bin/time -v output -> "peak_mib user_s+sys_s wall"
  awk -F': ' '/Maximum resident/ {rss = $2 / 1024} /User time/ {u = $2} /System time/ {s = $2}
              /Elapsed/ {w = $2} END {printf "%.0f MiB, %.1f s CPU, %s wall", rss, u + s, w}' "$1"
}

echo "$(date -u +%FT%TZ) load: $(cut -d' ' -f1-3 /proc/loadavg); $raster, --max-error $tolerance --tile-size $tile"
for method in delaunay quadtree; do
  mesh=$work/$method.ply
  /usr/bin/time -v "$meshlod" terrain "$raster" "$mesh" --z-scale 0.05 --max-error "$tolerance" --tile-size "$tile" \
    --method "$method" --json > "$work/$method.json" 2> "$work/$method.time"
  /usr/bin/time -v "$meshlod" terrain --check "$mesh" "$raster" --z-scale 0.05 --max-error "$tolerance" --json \
    > "$work/$method.check.json" 2> "$work/$method.check.time"
  "$meshlod" info --json "$mesh" > "$work/$method.info.json"
  echo "$method: $(field "$work/$method.json" faces) faces, $(field "$work/$method.json" tiles) tiles," \
       "border rounds $(field "$work/$method.json" border_rounds)," \
       "triangulation $(field "$work/$method.json" cpu_ms) ms CPU / $(field "$work/$method.json" time_ms) ms wall;" \
       "whole run $(measured "$work/$method.time")"
  echo "  --check: max $(field "$work/$method.check.json" max_error), RMS $(field "$work/$method.check.json" rms_error)," \
       "uncovered $(field "$work/$method.check.json" uncovered_samples); $(measured "$work/$method.check.time")"
  echo "  info: boundary loops $(field "$work/$method.info.json" boundary_loops), boundary edges" \
       "$(field "$work/$method.info.json" boundary_edges) (outline: $((4 * (side - 1))) at most)," \
       "manifold $(field "$work/$method.info.json" manifold), components $(field "$work/$method.info.json" components)"
done
echo "$(date -u +%FT%TZ) load: $(cut -d' ' -f1-3 /proc/loadavg)"
