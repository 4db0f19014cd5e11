#!/usr/bin/env bash
# Builds the libFuzzer targets with clang and runs each for a while.
# Usage: tests/fuzz/run_fuzzers.sh [SECONDS=20] [BUILD_DIR=build-fuzz]
#   FUZZ_BIN_DIR=dir   use already built fuzz_* binaries from dir instead of configuring and building
#   JOBS=n             build and fuzzing parallelism (default: build 2, fuzzing nproc)
# New inputs that reach new coverage go to BUILD_DIR/fuzz-corpus/<format> (the committed seeds stay untouched);
# crashes go to BUILD_DIR/fuzz-artifacts. The fuzzers run JOBS at a time (default: one per core); exits non-zero
# when any of them finds a bug.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
seconds=${1:-20}
build=${2:-$root/build-fuzz}
formats=(obj ply off stl gltf quantized_mesh)

if [[ -z ${FUZZ_BIN_DIR:-} ]]; then
  CXX=${CXX:-clang++} cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMESHLOD_BUILD_FUZZERS=ON \
    -DMESHLOD_BUILD_TESTS=OFF -DMESHLOD_BUILD_CLI=OFF >/dev/null
  cmake --build "$build" -j"${JOBS:-2}" --target "${formats[@]/#/fuzz_}"
  bin_dir=$build/tests/fuzz
else
  bin_dir=$FUZZ_BIN_DIR
fi

mkdir -p "$build/fuzz-artifacts"
# One fuzzer per core at a time: they are independent and each runs for a fixed wall time.
run_one() {
  local format=$1 work=$build/fuzz-corpus/$1 status=0
  mkdir -p "$work"
  "$bin_dir/fuzz_$format" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$build/fuzz-artifacts/$format-" \
    "$work" "$root/tests/fuzz/corpus/$format" >"$build/fuzz-$format.log" 2>&1 || status=$?
  echo "$status" >"$build/fuzz-$format.status"
}
parallel=${JOBS:-$(nproc)}
running=0
for format in "${formats[@]}"; do
  echo "== fuzz_$format for ${seconds}s"
  run_one "$format" &
  if ((++running >= parallel)); then
    wait -n || true
    ((running--))
  fi
done
wait

failed=0
for format in "${formats[@]}"; do
  echo "== fuzz_$format"
  grep -E '^(==|#[0-9]+ +DONE|stat::number_of_executed_units|INFO: seed)|ERROR|SUMMARY|Test unit written' \
    "$build/fuzz-$format.log" || true
  status=$(cat "$build/fuzz-$format.status")
  if ((status != 0)); then
    echo "fuzz_$format exited with status $status" >&2
    failed=1
  elif compgen -G "$build/fuzz-artifacts/$format-*" >/dev/null; then
    echo "fuzz_$format found a problem: $(ls "$build/fuzz-artifacts/$format-"*)" >&2
    failed=1
  fi
done
((failed == 0)) || exit 1
echo "all fuzzers ran ${seconds}s without findings"
