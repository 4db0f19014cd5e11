#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: installs what it needs, then
#   1. a Release build with warnings as errors, every unit and CLI test (ctest);
#   1b. the CLI over every real mesh of Debian's libcgal-demo and assimp-testmodels (tests/integration/real_data.sh);
#   2. cmake --install into a temporary prefix and a consumer project built against the installed package;
#   3. an AddressSanitizer + UndefinedBehaviorSanitizer build running the unit tests;
#   4. the libFuzzer targets, each for MESHLOD_FUZZ_SECONDS (default 20) from its seed corpus.
# Set MESHLOD_SKIP_SANITIZERS=1 or MESHLOD_SKIP_FUZZ=1 to skip stages 3 or 4 locally.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

scripts/install-deps.sh test
data_cache=$(scripts/fetch-data.sh)
export MESHLOD_DATA_CACHE=$data_cache

echo "== 1. release build and tests"
cmake --preset ci >/dev/null
cmake --build --preset ci -j"$jobs"
ctest --preset ci -j"$jobs"

echo "== 1b. real meshes through the CLI"
tests/integration/real_data.sh build/ci/apps/meshlod/meshlod "$data_cache"

echo "== 2. install and consumer project"
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install build/ci --prefix "$prefix/install" >/dev/null
cmake -S tests/consumer -B "$prefix/consumer" -DCMAKE_PREFIX_PATH="$prefix/install" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$prefix/consumer" -j"$jobs" >/dev/null
"$prefix/consumer/consumer"
"$prefix/install/bin/meshlod" --version

if [[ ${MESHLOD_SKIP_SANITIZERS:-0} != 1 ]]; then
  echo "== 3. sanitizer build and unit tests"
  cmake --preset asan >/dev/null
  cmake --build --preset asan -j"$jobs"
  ctest --preset asan -j"$jobs"
fi

if [[ ${MESHLOD_SKIP_FUZZ:-0} != 1 ]]; then
  echo "== 4. fuzzers"
  tests/fuzz/run_fuzzers.sh "${MESHLOD_FUZZ_SECONDS:-20}"
fi
echo "== all tests passed"
