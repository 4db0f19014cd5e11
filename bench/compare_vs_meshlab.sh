#!/usr/bin/env bash
# Agreement of meshlod's compare() with MeshLab's "Hausdorff Distance" filter (MeshLab 2020.09, meshlabserver).
#
#   bench/compare_vs_meshlab.sh [SAMPLES]        (default 10000000 area samples per direction)
#
# For each real mesh of libcgal-demo (bunny00, fandisk, elephant, armadillo) and two simplifications of it made by
# MeshLab's own Quadric Edge Collapse filter (10% and 2% of the faces), runs MeshLab's Hausdorff filter both ways
# and meshlod's compare (bench/compare_tool.cpp) with the same sampling: SampleNum area samples + every vertex
# (MeshLab: SampleFace + SampleVert, SampleEdge off; meshlod: samples = SampleNum, include_vertices), then prints a
# markdown table (also written to $CACHE/metro_table.md). Needs meshlabserver, xvfb-run and the bench dependencies
# (scripts/install-deps.sh bench); builds the target meshlod_compare_tool in $MESHLOD_BUILD_DIR (default
# build-metrics, configured Release with MESHLOD_BUILD_BENCH=ON).
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
CACHE=${MESHLOD_DATA_CACHE:-$HOME/.cache/meshlod}
SAMPLES=${1:-10000000}  # at 1M the sampled max of either tool still varies by up to 9% between seeds
BUILD=${MESHLOD_BUILD_DIR:-$ROOT/build-metrics}
MESHES=(bunny00 fandisk elephant armadillo)
LEVELS=(10 2)  # percent of the faces kept
mkdir -p "$CACHE/metro"
W=$CACHE/metro

# 1. Data: the .off meshes of libcgal-demo's data.tar.gz, uniformly scaled by a power of ten so that the
# diagonal is at least 1000: MeshLab prints distances with 6 decimals (%f), which would leave a mean of 4e-5 with
# two significant digits. Distances scale with the mesh, so this changes nothing but the printed precision.
DATA_TGZ=$(dpkg -L libcgal-demo 2>/dev/null | grep 'data.tar.gz$' | head -1 || true)
for m in "${MESHES[@]}"; do
  if [[ ! -f $CACHE/$m.off ]]; then
    [[ -n $DATA_TGZ ]] || { echo "libcgal-demo's data.tar.gz not found" >&2; exit 1; }
    tar -xzf "$DATA_TGZ" -C "$W" "data/meshes/$m.off"
    mv "$W/data/meshes/$m.off" "$CACHE/$m.off"
  fi
  if [[ ! -f $W/$m.off ]]; then
    python3 - "$CACHE/$m.off" "$W/$m.off" <<'PY'
import math, sys
tok = [l.split("#")[0].split() for l in open(sys.argv[1])]
tok = [t for t in tok if t]
nv, nf = int(tok[1][0]), int(tok[1][1])
vs = [[float(x) for x in t[:3]] for t in tok[2:2 + nv]]
lo = [min(v[k] for v in vs) for k in range(3)]
hi = [max(v[k] for v in vs) for k in range(3)]
diag = math.dist(lo, hi)
scale = 10 ** max(0, math.ceil(math.log10(1000 / diag)))
with open(sys.argv[2], "w") as out:
    out.write(f"OFF\n{nv} {nf} 0\n")
    out.writelines(f"{v[0] * scale:.9g} {v[1] * scale:.9g} {v[2] * scale:.9g}\n" for v in vs)
    out.writelines(" ".join(t) + "\n" for t in tok[2 + nv:2 + nv + nf])
print(f"{sys.argv[1]}: diagonal {diag:.6g}, scaled by {scale}", file=sys.stderr)
PY
  fi
done

# 2. meshlod: the small comparison tool on the library (bench/compare_tool.cpp), built while MeshLab runs.
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DMESHLOD_BUILD_BENCH=ON >/dev/null
cmake --build "$BUILD" --target meshlod_compare_tool -j2 >"$W/build.log" 2>&1 &
BUILD_PID=$!
trap 'kill "$BUILD_PID" 2>/dev/null || true' EXIT  # a failed MeshLab step must not leave the build running
TOOL=$BUILD/bench/meshlod_compare_tool

meshlab() {
  xvfb-run -a meshlabserver "$@" >"$W/meshlab_stdout.txt" 2>&1 && return 0
  echo "meshlabserver $* failed; its last output lines:" >&2
  tail -n 3 "$W/meshlab_stdout.txt" >&2
  return 1
}

source "$(dirname "$0")/meshlab_quadric_filter.sh"

# Hausdorff both ways: layer 0 = original A, layer 1 = simplified B. MaxDist is set far beyond any distance
# (its default, 5% of the diagonal, would drop the samples farther than that from the statistics).
hausdorff_filter() {  # $1 sampled layer, $2 target layer
  cat <<XML
 <filter name="Hausdorff Distance">
  <Param type="RichMesh" value="$1" name="SampledMesh"/>
  <Param type="RichMesh" value="$2" name="TargetMesh"/>
  <Param type="RichBool" value="false" name="SaveSample"/>
  <Param type="RichBool" value="true" name="SampleVert"/>
  <Param type="RichBool" value="false" name="SampleEdge"/>
  <Param type="RichBool" value="false" name="SampleFauxEdge"/>
  <Param type="RichBool" value="true" name="SampleFace"/>
  <Param type="RichInt" value="$SAMPLES" name="SampleNum"/>
  <Param type="RichAbsPerc" value="1000000" min="0" max="1000000" name="MaxDist"/>
 </filter>
XML
}
{ echo '<!DOCTYPE FilterScript>'; echo '<FilterScript>'; hausdorff_filter 0 1; hausdorff_filter 1 0
  echo '</FilterScript>'; } >"$W/hausdorff.mlx"
# The same with B->A first. MeshLab draws both directions' samples from one random stream with a fixed seed, so
# this gives A->B another sample set: the fallback when MeshLab 2020.09 aborts on an assertion of its uniform grid
# (vcg grid_static_ptr.h:181, seen on elephant 2% A->B at 10M samples: a sample rounding onto the grid's border).
{ echo '<!DOCTYPE FilterScript>'; echo '<FilterScript>'; hausdorff_filter 1 0; hausdorff_filter 0 1
  echo '</FilterScript>'; } >"$W/hausdorff_swapped.mlx"

# 3. MeshLab: simplifications (kept in the cache) and Hausdorff both ways.
PAIRS=()
NOTES=()
for m in "${MESHES[@]}"; do
  faces=$(awk 'NR>1 && !/^#/ && NF>0 {print $2; exit}' "$W/$m.off")
  for pct in "${LEVELS[@]}"; do
    target=$((faces * pct / 100))
    simp=$W/${m}_${pct}.off
    if [[ ! -f $simp ]]; then
      quadric_collapse_mlx "$target" >"$W/simplify.mlx"
      meshlab -i "$W/$m.off" -o "$simp" -s "$W/simplify.mlx"
    fi
    # MeshLab's sampling is deterministic (fixed seed), so a complete log of this sample count is kept and reused.
    log=$W/${m}_${pct}.$SAMPLES.meshlab.log
    if [[ $(grep -c 'Sampled' "$log" 2>/dev/null) -lt 2 ]]; then
      rm -f "$log" "$log.swapped"
      if ! meshlab -i "$W/$m.off" -i "$simp" -s "$W/hausdorff.mlx" -l "$log"; then
        echo "retrying $m $pct% with the directions swapped" >&2
        rm -f "$log"
        meshlab -i "$W/$m.off" -i "$simp" -s "$W/hausdorff_swapped.mlx" -l "$log"
        touch "$log.swapped"  # so that a rerun on the kept log reports it too
      fi
    fi
    [[ -f $log.swapped ]] && NOTES+=("$m $pct%: MeshLab aborted, so its directions were run in the swapped order")
    PAIRS+=("$m $pct")
  done
done

# 4. meshlod on the same pairs.
wait "$BUILD_PID" || { echo "building meshlod_compare_tool failed, see $W/build.log" >&2; exit 1; }
RESULTS=$W/results.txt
: >"$RESULTS"
for pair in "${PAIRS[@]}"; do
  read -r m pct <<<"$pair"
  ours=$("$TOOL" "$W/$m.off" "$W/${m}_${pct}.off" --samples "$SAMPLES" --threads 0)
  echo "mesh=$m pct=$pct log=$W/${m}_${pct}.$SAMPLES.meshlab.log $ours" >>"$RESULTS"
done

python3 - "$RESULTS" "$SAMPLES" <<'PY' | tee "$CACHE/metro_table.md"
import shlex, sys
import re
rows = [dict(kv.split("=", 1) for kv in shlex.split(line)) for line in open(sys.argv[1])]
# MeshLab's log: "Sampled N pts (rng: 0) on X searched closest on Y" then "min : .. max .. mean : .. RMS : .."
# (absolute), then the same relative to the diagonal. Blocks repeat in the log; key them by the sampled file.
pattern = re.compile(r"Sampled (\d+) pts \(rng: \d+\) on (\S+) searched closest on \S+\s*\n\s*"
                     r"min : \S+\s+max (\S+)\s+mean : (\S+)\s+RMS : (\S+)")
for r in rows:
    found = {m.group(2): m.groups() for m in pattern.finditer(open(r["log"]).read())}
    a_name = r["mesh"] + ".off"
    b_name = [k for k in found if k != a_name][0]
    for d, name in (("ab", a_name), ("ba", b_name)):
        r[d + "_ml_samples"] = found[name][0]
        r[d + "_ml"] = [float(x) for x in found[name][2:5]]
print(f"Area samples per direction: {int(sys.argv[2]):,} (+ all vertices). Absolute distances, in units of the "
      "scaled mesh; d% = (meshlod - MeshLab) / MeshLab.\n")
print("| mesh | faces A → B | dir | samples ML / ml | MeshLab max | meshlod max | d% | MeshLab mean | meshlod mean | d% "
      "| MeshLab RMS | meshlod RMS | d% | meshlod refined max |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
worst = 0.0
for r in rows:
    for d in ("ab", "ba"):
        cells = []
        for j, f in enumerate(("max", "mean", "rms")):
            a, b = r[d + "_ml"][j], float(r[f"{d}_{f}"])
            pct = 100 * (b - a) / a
            worst = max(worst, abs(pct))
            cells += [f"{a:.6g}", f"{b:.6g}", f"{pct:+.2f}"]
        arrow = "A→B" if d == "ab" else "B→A"
        print(f"| {r['mesh']} {r['pct']}% | {r['faces_a']} → {r['faces_b']} | {arrow} | {r[d + '_ml_samples']} / {r[d + '_samples']} | "
              + " | ".join(cells) + f" | {float(r[d + '_max_refined']):.6g} |")
print(f"\nLargest |difference|: {worst:.2f}%")
PY
for note in "${NOTES[@]}"; do echo "Note: $note" | tee -a "$CACHE/metro_table.md"; done
