#!/bin/sh
# Pair contraction (--method pair) beside qem on real meshes: best-of-3 time_ms of `meshlod simplify --json` (the
# algorithm only), error by `meshlod compare`, validity by `meshlod info --reference`.
# Usage: bench/pair_contraction.sh [MESHLOD_BINARY] [CGAL_MESH_DIR]
B=${1:-build/release/apps/meshlod/meshlod}
D=${2:-${MESHLOD_DATA_CACHE:-$HOME/.cache/meshlod}/cgal}
O=$(mktemp -d)
for m in bunny00 armadillo blobby_3cc; do
  for r in 0.1 0.01; do
    for variant in "qem" "pair" "pair --pair-distance 0.01"; do
      out=$O/$m-$r-$(echo $variant | tr -d ' -').ply
      best=""
      for i in 1 2 3; do
        t=$($B simplify $D/$m.off $out --ratio $r --method $variant --json | python3 -c 'import json,sys; j=json.load(sys.stdin); print(j["time_ms"], j["output_faces"], j["stop_reason"])')
        ms=${t%% *}
        if [ -z "$best" ] || [ "$(echo "$ms < ${best%% *}" | bc)" = 1 ]; then best=$t; fi
      done
      c=$($B compare $D/$m.off $out --json | python3 -c 'import json,sys; j=json.load(sys.stdin); d=j["diagonal"]; print("%.1e %.1e" % (max(j["a_to_b"]["mean"], j["b_to_a"]["mean"])/d, j["hausdorff"]/d))')
      v=$($B info $out --reference $D/$m.off --json | python3 -c 'import json,sys; j=json.load(sys.stdin); print(j["components"], j["manifold"], j["genus"], j["nonmanifold_edges"], j["degenerate_faces"], j["duplicate_faces"], j["flipped_faces"])')
      echo "$m $r [$variant] time_ms,faces,stop: $best | mean,hausdorff: $c | comps,manifold,genus,nm_edges,degenerate,duplicate,flipped: $v"
    done
  done
done
rm -r "$O"
