#!/usr/bin/env bash
# `meshlod maps` at one tolerance over every .off mesh of a directory (default: libcgal-demo's), with the defaults
# (no features, the CLI's retries). One line per file and a summary: how many meet the bound (verified by
# estimate, bound_met), how many keep every original vertex within EPS·B (max_vertex_error, measured by compare()),
# how many are within EPS·B both ways by Metro (max_error: compare()'s full measurement, or for a certified remesh
# the light check's), how many had that bound proved (bound_certified), which were refused (exit code and message)
# and which ran into the time limit.
#
#   bench/maps_real_data.sh [MESHLOD] [DATA_DIR] [WORK_DIR]
#   env: EPS (0.01), TIMEOUT (120 s per file)
#
# Runs niced, one file at a time.
set -u
meshlod=${1:-build/release/apps/meshlod/meshlod}
data=${2:-$HOME/.cache/meshlod/cgal}
work=${3:-/tmp/maps_real_data}
eps=${EPS:-0.01}
limit=${TIMEOUT:-120}
mkdir -p "$work"
results="$work/results.tsv"
printf 'file\texit\tinput_faces\tbase_faces\toutput_faces\tcone\tin_stars\tbound_met\tmax_vertex_error\tmax_error\tapproximate\tfolded\ttime_ms\twall_s\tcertified\n' >"$results"
start=$(date +%s)
for file in "$data"/*.off; do
  name=$(basename "$file")
  t0=$(date +%s.%N)
  report=$(nice -n 10 timeout "$limit" "$meshlod" maps "$file" "$work/out.obj" --tolerance "$eps" --json 2>"$work/err")
  code=$?
  wall=$(echo "$(date +%s.%N) - $t0" | bc)
  if [ "$code" != 0 ]; then
    printf '%s\t%s\t\t\t\t\t\t\t\t\t\t\t\t%.1f\t%s\n' "$name" "$code" "$wall" "$(head -c 200 "$work/err" | tr '\n\t' '  ')" >>"$results"
    continue
  fi
  jq -r --arg name "$name" --arg wall "$wall" \
    '[$name, 0, .input_faces, .base_faces, .output_faces, .max_normal_cone, .triangles_in_stars, .bound_met,
      .max_vertex_error, .max_error, .approximate_points, .folded_triangles, .time_ms, ($wall | tonumber), .bound_certified] | @tsv' \
    <<<"$report" >>"$results"
done
column -t -s $'\t' "$results"
awk -F'\t' -v eps="$eps" -v total_s="$(( $(date +%s) - start ))" 'NR > 1 {
    n++
    if ($2 == 124) slow++; else if ($2 != 0) refused++
    else { met += ($8 == "true"); vertices += ($9 <= eps); metro += ($10 <= eps); certified += ($15 == "true") }
  } END {
    printf "\n%d files: %d meet the bound (bound_met), %d every vertex within eps*B, %d Metro within eps*B, %d proved (bound_certified), %d refused, %d over the time limit; %d s\n",
      n, met, vertices, metro, certified, refused, slow, total_s
  }' "$results"
