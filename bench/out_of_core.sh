#!/bin/sh
# The out-of-core path on a generated bumpy torus (bench/make_big_ply.cpp, streamed to disk): wall time, peak RSS
# (/usr/bin/time -v), throughput and time per stage from `meshlod simplify --out-of-core --json`; with --compare,
# also the in-core `meshlod simplify` (qem) to the same target in the same run, and `meshlod compare` of both outputs
# against the input (in core: only for inputs that fit in memory).
# usage: bench/out_of_core.sh MESHLOD_BINARY TRIANGLES TARGET_FACES [--compare]
# The input (about 19 bytes per triangle) is written to $TMPDIR (default /tmp) and deleted at the end.
set -eu
bin=$1 triangles=$2 target=$3 measure=${4:-}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/meshlod_ooc.XXXXXX")
trap 'rm -rf "$work"' EXIT
c++ -O2 -std=c++20 "$here/make_big_ply.cpp" -o "$work/make_big_ply"
gen_start=$(date +%s.%N)
"$work/make_big_ply" "$work/in.ply" "$triangles" >/dev/null
gen_end=$(date +%s.%N)
echo "generated $(stat -c %s "$work/in.ply") bytes in $(echo "$gen_end - $gen_start" | bc) s"
/usr/bin/time -v "$bin" simplify "$work/in.ply" "$work/out.ply" --faces "$target" --out-of-core --json --quiet \
  >"$work/json" 2>"$work/time"
cat "$work/json"
grep -E "Maximum resident set size|Elapsed \(wall clock\)" "$work/time"
j=$(cat "$work/json")
echo "| input triangles | clustered | output | wall s | peak RSS MB | M tri/s | vertices ms | grid ms | faces ms | representatives ms | in-core (pair) ms |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
echo "| $(echo "$j" | jq .input_faces) | $(echo "$j" | jq .clustered_faces) | $(echo "$j" | jq .output_faces) |" \
     "$(echo "$j" | jq '.time_ms / 1000 * 10 | round / 10') |" \
     "$(grep "Maximum resident" "$work/time" | awk '{printf "%.0f", $NF / 1024}') |" \
     "$(echo "$j" | jq '.throughput / 1e4 | round / 100') |" \
     "$(echo "$j" | jq -r '.stages_ms | [.vertices, .grid, .faces, .representatives, .in_core] | map(round) | join(" | ")') |"
if [ "$measure" = "--compare" ]; then
  /usr/bin/time -v "$bin" simplify "$work/in.ply" "$work/incore.ply" --faces "$target" --json --quiet \
    >"$work/incore_json" 2>"$work/incore_time"
  echo "in-core qem: $(cat "$work/incore_json")"
  grep -E "Maximum resident set size|Elapsed \(wall clock\)" "$work/incore_time"
  for out in out incore; do
    echo "compare $out: $("$bin" compare "$work/in.ply" "$work/$out.ply" --json --quiet)"
  done
fi
