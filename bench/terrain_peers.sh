#!/usr/bin/env bash
# meshlod terrain against delatin and martini (node, from the npm registry) on the same tile at 1 / 5 / 20 m.
# Every mesh, the peers' included, is verified by `meshlod terrain --check` (rasterised back onto the grid).
#
# Usage: bench/terrain_peers.sh [MESHLOD_BINARY] [TILE.png | GRID.asc]   (a grid is back-filled to (2^k+1)^2 too)
#   PEERS_DIR (default /tmp/terrain-peers) holds node_modules with @mapbox/martini and delatin:
#     mkdir -p /tmp/terrain-peers && cd /tmp/terrain-peers && npm init -y && npm install @mapbox/martini delatin
#   REPS (default 7): timing repetitions (best of) for the peers and for meshlod.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
meshlod=${1:-$here/../build-terrain/apps/meshlod/meshlod}
tile=${2:-$here/../../shared/data/terrain/bayhills-14-2625-6369.png}
peers=${PEERS_DIR:-/tmp/terrain-peers}
reps=${REPS:-7}
out=$(mktemp -d /tmp/terrain-peers-run.XXXXXX)
command -v node >/dev/null || { echo "terrain_peers: node not found" >&2; exit 1; }
[[ -d $peers/node_modules/delatin && -d $peers/node_modules/@mapbox/martini ]] ||
  { echo "terrain_peers: install the peers first (see the header of $0)" >&2; exit 1; }

REPS=$reps node "$here/terrain_peers.mjs" "$tile" "$out" "$peers/node_modules" > "$out/peers.jsonl"
grid=$out/grid.asc

check() {  # mesh -> "max rms"
  "$meshlod" terrain --check "$1" "$grid" --json |
    node -e 'let s="";process.stdin.on("data",d=>s+=d).on("end",()=>{const j=JSON.parse(s);
             console.log(j.max_error.toFixed(4), j.rms_error.toFixed(4), j.uncovered_samples)})'
}

best_time() {  # method tolerance -> "faces time_ms max rms" (best time of $reps runs)
  local best="" line
  for ((i = 0; i < reps; i++)); do
    line=$("$meshlod" terrain "$grid" "$out/meshlod_$1_$2.obj" --method "$1" --max-error "$2" --json |
      node -e 'let s="";process.stdin.on("data",d=>s+=d).on("end",()=>{const j=JSON.parse(s);
               console.log(j.faces, j.triangulation_cpu_ms.toFixed(2), j.max_error.toFixed(4), j.rms_error.toFixed(4))})')
    if [[ -z $best ]] || awk -v a="$(echo "$line" | cut -d' ' -f2)" -v b="$(echo "$best" | cut -d' ' -f2)" \
         'BEGIN { exit !(a + 0 < b + 0) }'; then best=$line; fi
  done
  echo "$best"
}

printf '%-34s %6s %8s %10s %10s %10s\n' "method (tolerance m)" faces time_ms verif_max verif_rms uncovered
for e in 1 5 20; do
  read -r faces ms max rms <<<"$(best_time delaunay $e)"
  printf '%-34s %6s %8s %10s %10s %10s\n' "meshlod delaunay ($e)" "$faces" "$ms" "$max" "$rms" 0
  while IFS= read -r line; do
    mesh=$(node -e "console.log(JSON.parse(process.argv[1]).mesh)" "$line")
    read -r faces ms < <(node -e "const j=JSON.parse(process.argv[1]);console.log(j.faces, j.time_ms.toFixed(2))" "$line")
    read -r max rms unc <<<"$(check "$mesh")"
    printf '%-34s %6s %8s %10s %10s %10s\n' "delatin ($e)" "$faces" "$ms" "$max" "$rms" "$unc"
  done < <(grep '"peer":"delatin"' "$out/peers.jsonl" | grep "\"tolerance\":$e,")
  read -r faces ms max rms <<<"$(best_time quadtree $e)"
  printf '%-34s %6s %8s %10s %10s %10s\n' "meshlod quadtree ($e, build+extract)" "$faces" "$ms" "$max" "$rms" 0
  # martini: at its own threshold e, then at the largest threshold whose verified error is <= e.
  found=0
  while IFS= read -r line; do
    read -r mesh faces ms thr ct < <(node -e "const j=JSON.parse(process.argv[1]);console.log(j.mesh, j.faces, j.time_ms.toFixed(2), j.threshold.toFixed(3), j.create_tile_ms.toFixed(2))" "$line")
    read -r max rms unc <<<"$(check "$mesh")"
    if [[ $thr == "$(printf '%.3f' "$e")" ]]; then
      printf '%-34s %6s %8s %10s %10s %10s\n' "martini (threshold $thr)" "$faces" "$ms+$ct" "$max" "$rms" "$unc"
    fi
    if [[ $found == 0 ]] && node -e "process.exit(Number(process.argv[1]) <= Number(process.argv[2]) ? 0 : 1)" "$max" "$e"; then
      printf '%-34s %6s %8s %10s %10s %10s\n' "martini (threshold $thr: true $e)" "$faces" "$ms+$ct" "$max" "$rms" "$unc"
      found=1
    fi
  done < <(grep '"peer":"martini"' "$out/peers.jsonl" | grep "\"tolerance\":$e,")
done
echo "(times: CPU ms, best of $reps; meshlod: triangulation_cpu_ms (no output writing); martini time = getMesh + createTile; meshes and grid in $out)"
