#!/usr/bin/env bash
# MeshLab's "Quadric Edge Collapse Decimation" (MeshLab 2020.09, meshlabserver on an Xvfb display) on the meshes and
# ratios of bench/simplify_bench.cpp, with the same error and validity measures (meshlod compare and meshlod info).
#
#   bench/simplify_meshlab.sh MESHLOD_CLI [REPEAT] MESH...     (REPEAT default 3; env RATIOS, default "0.1 0.01")
#
# meshlabserver has no in-process timer and its log has no filter time, so its time is measured on the process:
# user + system CPU seconds of meshlabserver (GNU time) for the decimation run, minus the same for a
# run that loads the same mesh, deletes all its faces and saves the empty mesh (startup, plugins, OFF parsing).
# Best of REPEAT for both. The peak RSS is meshlabserver's whole process (input included), from GNU time.
# Filter parameters: MeshLab's defaults as in bench/compare_vs_meshlab.sh (optimal placement, topology preserved,
# quality threshold 0.3), TargetFaceNum = round(ratio * faces).
# Prints one line per mesh and ratio: mesh ratio cpu_s baseline_cpu_s Mtri/s faces mean_rel hausd_rel flipped
# nm_edges degenerate genus peak_rss_MB (mean: the average of the two directions' means, as simplify_bench prints).
set -euo pipefail
MESHLOD=$1
REPEAT=${2:-3}
shift 2
RATIOS=${RATIOS:-"0.1 0.01"}
W=$(mktemp -d /tmp/simplify_meshlab.XXXXXX)
# One X server for all runs (xvfb-run per run adds seconds of start-up to every measurement's wall time).
DISPLAY_NUMBER=$((100 + $$ % 800))
Xvfb ":$DISPLAY_NUMBER" -screen 0 640x480x24 -nolisten tcp >/dev/null 2>&1 &
XVFB_PID=$!
trap 'kill "$XVFB_PID" 2>/dev/null || true; rm -rf "$W"' EXIT
export DISPLAY=":$DISPLAY_NUMBER"
sleep 1

source "$(dirname "$0")/meshlab_quadric_filter.sh"
cat >"$W/baseline.mlx" <<'XML'
<!DOCTYPE FilterScript>
<FilterScript>
 <filter name="Select All">
  <Param type="RichBool" value="true" name="allFaces"/>
  <Param type="RichBool" value="true" name="allVerts"/>
 </filter>
 <filter name="Delete Selected Faces and Vertices"/>
</FilterScript>
XML

# Runs meshlabserver once; prints "cpu_seconds peak_rss_kB".
timed_meshlab() {
  /usr/bin/time -f '%U %S %M' -o "$W/time.txt" meshlabserver "$@" >"$W/meshlab.log" 2>&1 || {
    echo "meshlabserver $* failed:" >&2
    tail -n 5 "$W/meshlab.log" >&2
    exit 1
  }
  awk '{printf "%.3f %d\n", $1 + $2, $3}' "$W/time.txt"
}

# Best (smallest) CPU time of REPEAT runs, with that run's peak RSS.
best_of() {
  local best=""
  for _ in $(seq "$REPEAT"); do
    local r
    r=$(timed_meshlab "$@")
    if [[ -z $best ]] || awk -v a="${r% *}" -v b="${best% *}" 'BEGIN { exit !(a < b) }'; then best=$r; fi
  done
  echo "$best"
}

json() { python3 -c "import json, sys; d = json.load(sys.stdin); print($1)"; }

echo "mesh ratio cpu_s baseline_cpu_s Mtri/s faces mean_rel hausd_rel flipped nm_edges degenerate genus peak_rss_MB"
for mesh in "$@"; do
  name=$(basename "$mesh")
  "$MESHLOD" convert "$mesh" "$W/in.off" >/dev/null  # MeshLab reads the OFF; PLY inputs are converted once
  faces=$("$MESHLOD" info "$W/in.off" --json | json 'd["faces"]')
  read -r base_cpu _ <<<"$(best_of -i "$W/in.off" -o "$W/empty.off" -s "$W/baseline.mlx")"
  for ratio in $RATIOS; do
    target=$(python3 -c "print(round($ratio * $faces))")
    quadric_collapse_mlx "$target" >"$W/decimate.mlx"
    read -r cpu rss <<<"$(best_of -i "$W/in.off" -o "$W/out.off" -s "$W/decimate.mlx")"
    cmp_json=$("$MESHLOD" compare "$W/in.off" "$W/out.off" --samples 200000 --seed 1 --threads 1 --json)
    info_json=$("$MESHLOD" info "$W/out.off" --reference "$W/in.off" --json)
    mean=$(json '(d["a_to_b"]["mean_relative"] + d["b_to_a"]["mean_relative"]) / 2' <<<"$cmp_json")
    hausd=$(json 'd["hausdorff_relative"]' <<<"$cmp_json")
    read -r out_faces flipped nm degen genus <<<"$(json \
      '" ".join(str(x) for x in (d["faces"], d["flipped_faces"], d["nonmanifold_edges"], d["degenerate_faces"], -1 if d["genus"] is None else d["genus"]))' \
      <<<"$info_json")"
    printf '%s %s %.3f %.3f %.3f %s %.3e %.3e %s %s %s %s %.1f\n' "$name" "$ratio" "$cpu" "$base_cpu" \
      "$(python3 -c "print($faces / max($cpu - $base_cpu, 1e-9) / 1e6)")" "$out_faces" "$mean" "$hausd" "$flipped" \
      "$nm" "$degen" "$genus" "$(python3 -c "print($rss / 1024)")"
  done
done
