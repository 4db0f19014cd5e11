#!/usr/bin/env bash
# `meshlod maps --param-uv` over every .off mesh of a directory (default: libcgal-demo's): the UV atlas of the
# default hierarchy (75° cone, no features; a uniform level-1 remesh, so no retries pick another hierarchy). One
# line per file and a summary: files whose atlas is clean (no flipped, overreaching or unplaced triangle), and the
# flipped UV triangles against the folds Π has (folded_triangles).
#
#   bench/maps_uv_real_data.sh [MESHLOD] [DATA_DIR] [WORK_DIR]
#   env: TIMEOUT (120 s per file)
#
# Runs niced, one file at a time.
set -u
meshlod=${1:-build/release/apps/meshlod/meshlod}
data=${2:-$HOME/.cache/meshlod/cgal}
work=${3:-/tmp/maps_uv_real_data}
limit=${TIMEOUT:-120}
mkdir -p "$work"
results="$work/results.tsv"
printf 'file\texit\tinput_faces\tbase_faces\tfolded\tgutter\tstraddling\toverreaching\tunplaced\tflipped\n' >"$results"
for file in "$data"/*.off; do
  name=$(basename "$file")
  report=$(nice -n 10 timeout "$limit" "$meshlod" maps "$file" "$work/out.obj" --uniform-levels 1 \
    --param-uv "$work/uv.obj" --json 2>"$work/err")
  code=$?
  if [ "$code" != 0 ]; then
    printf '%s\t%s\t\t\t\t\t\t\t\t%s\n' "$name" "$code" "$(head -c 200 "$work/err" | tr '\n\t' '  ')" >>"$results"
    continue
  fi
  jq -r --arg name "$name" \
    '[$name, 0, .input_faces, .base_faces, .folded_triangles, .uv_gutter, .uv_straddling_faces,
      .uv_overreaching_faces, .uv_unplaced_faces, .uv_flipped_faces] | @tsv' <<<"$report" >>"$results"
done
column -t -s $'\t' "$results"
awk -F'\t' 'NR > 1 {
    n++
    if ($2 != 0) { refused++; next }
    faces += $3; folded += $5; over += $8; unplaced += $9; flipped += $10
    if ($8 == 0 && $9 == 0 && $10 == 0) clean++
    if ($10 > 0 && $5 == 0) unfolded_flips = unfolded_flips " " $1
  } END {
    printf "%d files, %d refused; %d clean atlases; over %d faces: %d overreaching, %d unplaced, %d flipped (%d folded by Π)\n",
      n, refused, clean, faces, over, unplaced, flipped, folded
    printf "flipped where Π has no fold:%s\n", unfolded_flips
  }' "$results"
