#!/usr/bin/env bash
# Both solid reconstructions over every closed mesh of a directory (default: libcgal-demo's), checked independently
# of `meshlod solid`'s own report: `meshlod compare` for the bound (the measured maximum distance both ways at most
# the level's error_bound) and `meshlod info` for the topology (closed, manifold, oriented). Prints one line per
# failure with its reason, a table of counts per method and level, and why each refused file was refused.
#
#   bench/solid_real_data.sh [MESHLOD] [DATA_DIR] [WORK_DIR]
#   env: DEPTH (6), LEVELS (4,5,6), METHODS ("mc planar"), TIMEOUT (600 s per run), THREADS (1),
#        SAMPLES (200000 area samples per surface for compare; `solid` measures with 10000, its report is not used)
#
# Runs niced; on a shared machine keep THREADS=1.
set -u
meshlod=${1:-build/release/apps/meshlod/meshlod}
data=${2:-$HOME/.cache/meshlod/cgal}
work=${3:-/tmp/solid_real_data}
depth=${DEPTH:-6}
levels=${LEVELS:-4,5,6}
methods=${METHODS:-mc planar}
limit=${TIMEOUT:-600}
threads=${THREADS:-1}
samples=${SAMPLES:-200000}
mkdir -p "$work"
results="$work/results.tsv"  # columns: see the awk below
: >"$results"
refused="$work/refused.tsv"  # file exit message closed manifold oriented (of the input, by meshlod info)
: >"$refused"

run() { nice -n 10 timeout "$limit" "$meshlod" "$@"; }

for file in "$data"/*.off; do
  name=$(basename "$file" .off)
  input_info=$(run info "$file" --json 2>/dev/null) || input_info='{}'
  input_genus=$(jq -r '.genus // "-"' <<<"$input_info")
  for method in $methods; do
    out="$work/${name}_$method.off"
    report=$(run solid "$file" "$out" --depth "$depth" --levels "$levels" --method "$method" --json \
               --threads "$threads" --samples 10000 2>"$work/err")
    code=$?
    if [ "$code" != 0 ]; then
      if [ "$method" = "${methods%% *}" ]; then
        printf '%s\t%s\t%s\t%s\n' "$name" "$code" "$(head -c 200 "$work/err" | tr '\n\t' '  ')" \
          "$(jq -r '[.closed, .manifold, .oriented] | map(tostring) | join("\t")' <<<"$input_info")" >>"$refused"
      fi
      if [ "$code" != 4 ]; then echo "FAIL $name $method: exit $code: $(head -c 200 "$work/err")"; fi
      continue
    fi
    for level in $(jq -r '.levels[].level' <<<"$report"); do
      path=$(jq -r ".levels[] | select(.level == $level) | .output" <<<"$report")
      bound=$(jq -r ".levels[] | select(.level == $level) | .error_bound" <<<"$report")
      faces=$(jq -r ".levels[] | select(.level == $level) | .faces" <<<"$report")
      crossing=$(jq -r ".levels[] | select(.level == $level) | .self_intersections" <<<"$report")
      distance=$(run compare "$file" "$path" --json --threads "$threads" --samples "$samples" 2>/dev/null) || distance='{}'
      topology=$(run info "$path" --json --keep-polygons 2>/dev/null) || topology='{}'
      a_to_b=$(jq -r '.a_to_b.max // "nan"' <<<"$distance")
      b_to_a=$(jq -r '.b_to_a.max // "nan"' <<<"$distance")
      printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$method" "$level" "$faces" "$bound" "$a_to_b" \
        "$b_to_a" "$(jq -r '[.closed, .manifold, .oriented, (.genus // "-"), .nonmanifold_edges,
                   .nonmanifold_vertices, .boundary_edges] | map(tostring) | join("\t")' <<<"$topology")" \
        "$input_genus" "$crossing" >>"$results"
      rm -f "$path"
    done
  done
done

# Failures with their reasons. Columns: 1 file 2 method 3 level 4 faces 5 bound 6 P->P_k 7 P_k->P 8 closed
# 9 manifold 10 oriented 11 genus 12 non-manifold edges 13 non-manifold vertices 14 boundary edges 15 input genus
# 16 self-intersecting face pairs
awk -F'\t' '{
  reasons = ""
  if (!($6 <= $5)) reasons = reasons sprintf(" P->P_k %.4g = %.3f x bound;", $6, $6 / $5)
  if (!($7 <= $5)) reasons = reasons sprintf(" P_k->P %.4g = %.3f x bound;", $7, $7 / $5)
  if ($8 != "true") reasons = reasons sprintf(" not closed (%s boundary edges);", $14)
  if ($9 != "true") reasons = reasons sprintf(" not manifold (%s edges, %s vertices);", $12, $13)
  if ($10 != "true") reasons = reasons " not oriented;"
  if ($16 != "0") reasons = reasons sprintf(" %s self-intersecting face pairs;", $16)
  if (reasons != "") printf "FAIL %s %s level %s:%s\n", $1, $2, $3, reasons
}' "$results"

echo
echo "method level runs within_bound closed_manifold genus_above_input self_intersecting"
awk -F'\t' '{
  key = $2 " " $3; runs[key]++
  if ($6 <= $5 && $7 <= $5) bound[key]++
  if ($8 == "true" && $9 == "true" && $10 == "true") manifold[key]++
  if ($11 != "-" && $15 != "-" && $11 + 0 > $15 + 0) handles[key]++
  if ($16 != "0") crossing[key]++
} END {
  for (k in runs) printf "%s %d %d %d %d %d\n", k, runs[k], bound[k], manifold[k], handles[k], crossing[k]
}' "$results" | sort
echo
echo "refused: $(wc -l <"$refused") files (input closed/manifold/oriented by meshlod info):"
awk -F'\t' '{ printf "  %s exit %s closed=%s manifold=%s oriented=%s: %s\n", $1, $2, $4, $5, $6, $3 }' "$refused"
