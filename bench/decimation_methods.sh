#!/bin/sh
# The 1-ring decimation methods (vertex-removal, triangle-collapse) beside qem, through the CLI only: the
# algorithm's own time (time_ms, one thread), `meshlod compare` errors (mean and Hausdorff, relative to the
# input's diagonal, larger of the two directions for the mean) and `meshlod info --reference` validity.
# usage: bench/decimation_methods.sh MESHLOD_BINARY DATA_DIR [MESH ...]   (DATA_DIR: scripts/fetch-data.sh's cgal/)
set -eu
bin=$1 data=$2
shift 2
[ $# -gt 0 ] || set -- bunny00 armadillo fandisk
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "| mesh, ratio | method | faces out | time_ms | M input tri/s | mean | Hausdorff | manifold, genus | degenerate | flipped |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for mesh in "$@"; do
  for ratio in 0.1 0.01; do
    for method in qem vertex-removal triangle-collapse; do
      out=$work/$mesh-$method-$ratio.off
      s=$("$bin" simplify "$data/$mesh.off" "$out" --ratio "$ratio" --method "$method" --json --quiet)
      c=$("$bin" compare "$data/$mesh.off" "$out" --samples 200000 --json --quiet)
      i=$("$bin" info "$out" --reference "$data/$mesh.off" --json --quiet)
      faces_in=$(echo "$s" | jq .input_faces)
      ms=$(echo "$s" | jq .time_ms)
      echo "| $mesh $(echo "$ratio * 100" | bc | sed 's/\.0*$//') % | $method | $(echo "$s" | jq .output_faces) |" \
           "$(printf '%.0f' "$ms") | $(echo "scale=2; $faces_in / $ms / 1000" | bc) |" \
           "$(echo "$c" | jq '[.a_to_b.mean_relative, .b_to_a.mean_relative] | max' | xargs printf '%.1e') |" \
           "$(echo "$c" | jq .hausdorff_relative | xargs printf '%.1e') |" \
           "$(echo "$i" | jq -r '"\(.manifold), \(.genus)"') | $(echo "$i" | jq .degenerate_faces) |" \
           "$(echo "$i" | jq .flipped_faces) |"
    done
  done
done
