#!/usr/bin/env bash
# Runs one libFuzzer harness of tests/fuzz (or all of them, one after another)
# for SECONDS each, building build-fuzz first when needed (clang, ASan + UBSan,
# only the libraries the harnesses use: cmake -DFLUE_FUZZ=ON).
#
#   ./scripts/fuzz.sh TARGET SECONDS [LIBFUZZER_FLAGS...]   e.g. ply 600 -jobs=1
#   ./scripts/fuzz.sh all SECONDS                           each harness in turn (CI: 10)
#   ./scripts/fuzz.sh list                                  the harnesses
#
# Targets: flight png_header ply obj tsplib defects mavlink mission review_script.
# Seeds: tests/fuzz/corpus/TARGET (read only); what a run finds stays in
# build-fuzz/tests/fuzz/corpus/TARGET, a crash, leak or timeout input in
# build-fuzz/tests/fuzz/artifacts/TARGET/ (rerun it: build-fuzz/tests/fuzz/TARGET_fuzzer FILE).
# Exit status: 0 when nothing was found, else libFuzzer's.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${FLUE_FUZZ_BUILD_DIR:-$repo/build-fuzz}
targets=(flight png_header ply obj tsplib defects mavlink mission review_script)

usage() { sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; }

[[ $# -ge 1 ]] || { usage >&2; exit 2; }
if [[ $1 == list ]]; then printf '%s\n' "${targets[@]}"; exit 0; fi
[[ $1 == -h || $1 == --help ]] && { usage; exit 0; }
[[ $# -ge 2 && $2 =~ ^[0-9]+$ && $2 -gt 0 ]] || { usage >&2; exit 2; }
target=$1 seconds=$2
shift 2
if [[ $target == all ]]; then
  run=("${targets[@]}")
elif [[ " ${targets[*]} " == *" $target "* ]]; then
  run=("$target")
else
  echo "fuzz.sh: unknown target '$target' (${targets[*]})" >&2
  exit 2
fi

if [[ ! -f "$build/build.ninja" ]]; then
  cmake -S "$repo" -B "$build" -G Ninja -DFLUE_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_COMPILER=clang++
fi
cmake --build "$build" --target "${run[@]/%/_fuzzer}" -- -j"$(nproc)"

status=0
for t in "${run[@]}"; do
  found="$build/tests/fuzz/corpus/$t" artifacts="$build/tests/fuzz/artifacts/$t/"
  mkdir -p "$found" "$artifacts"
  echo "fuzz.sh: $t for $seconds s"
  # rss_limit: an allocation sized by a declared count is a finding, not a swap storm.
  # Run from the build folder: with -jobs=N libFuzzer writes fuzz-N.log to the
  # current folder, which must not be the work tree.
  (cd "$build/tests/fuzz" && exec "./${t}_fuzzer" -max_total_time="$seconds" -rss_limit_mb=2048 \
    -timeout=10 -print_final_stats=1 -artifact_prefix="$artifacts" "$@" "$found" \
    "$repo/tests/fuzz/corpus/$t") || status=$?
done
exit "$status"
