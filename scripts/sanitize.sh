#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build (clang, ./build-sanitize)
# of the input-facing stages, their test suites, and the libFuzzer targets of
# fuzz/, each fuzzer run on its seed corpus for a fixed time. Any sanitizer
# finding, uncaught exception or crash fails the script; a fuzzer's crashing
# input is kept in build-sanitize/fuzz-artifacts/ (make it a regression test).
#
#   scripts/sanitize.sh              the suites of core, geometry, io, synth, place (SAN_SUITES); each fuzzer FUZZ_SECONDS (20 s)
#   scripts/sanitize.sh --all        every test suite under the sanitizers (about an hour on 2 cores)
#   scripts/sanitize.sh --fuzz-only  the fuzzers only (FUZZ_SECONDS=600 for a longer hunt)
#   FUZZ_RUNS=N                      instead of a time, N inputs per fuzzer from a fixed seed: the
#                                    same inputs every time (CI, so that its verdict is repeatable)
# Needs clang and libclang-rt-14-dev (scripts/setup.sh does not install them; .ci/run does).
set -euo pipefail
cd "$(dirname "$0")/.."
MODE=${1:-}
FUZZ_SECONDS=${FUZZ_SECONDS:-20}
JOBS=${JOBS:-$(nproc)}
B=build-sanitize
read -r -a SUITES <<<"${SAN_SUITES:-test_core test_geometry test_io test_synth test_place}"
FUZZERS=(trajectory calibration sequence_lists synth_files images vocabulary)

t0=$(date +%s)
CXX=clang++ CC=clang cmake -S . -B $B -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPOPSLAM_FUZZ=ON -DPOPSLAM_BUILD_BENCH=OFF >/dev/null
targets=()
for f in "${FUZZERS[@]}"; do targets+=("fuzz_$f"); done
if [ "$MODE" = --all ]; then
  cmake --build $B -j "$JOBS"
elif [ "$MODE" = --fuzz-only ]; then
  cmake --build $B -j "$JOBS" --target "${targets[@]}"
else
  cmake --build $B -j "$JOBS" --target "${SUITES[@]}" "${targets[@]}"
fi
t_build=$(date +%s)
echo "sanitize: built in $((t_build - t0)) s"

# halt_on_error: the first finding fails the test; leaks are findings too.
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
if [ "$MODE" = --all ]; then
  ctest --test-dir $B --output-on-failure -j "$JOBS" -E 'ProbeSweep|Install'
elif [ "$MODE" != --fuzz-only ]; then
  for s in "${SUITES[@]}"; do
    exe=$(find $B/tests -name "$s" -type f -perm -u+x | head -1)
    echo "sanitize: $s"
    "$exe" --gtest_brief=1
  done
fi
t_tests=$(date +%s)
[ "$MODE" = --fuzz-only ] || echo "sanitize: test suites passed under ASan + UBSan in $((t_tests - t_build)) s"

mkdir -p $B/fuzz-artifacts
for f in "${FUZZERS[@]}"; do
  work=$B/fuzz-corpus/$f
  mkdir -p "$work"
  # The first folder collects what the fuzzer finds; the committed seeds stay as they are.
  if [ -n "${FUZZ_RUNS:-}" ]; then
    rm -rf "$work" && mkdir -p "$work"  # what an earlier run found would change the inputs
    budget=(-runs="$FUZZ_RUNS" -seed=1)
  else
    budget=(-max_total_time="$FUZZ_SECONDS")
  fi
  "$B/fuzz/fuzz_$f" "$work" "fuzz/corpus/$f" "${budget[@]}" -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$B/fuzz-artifacts/$f-" -print_final_stats=1 >"$B/fuzz-$f.log" 2>&1 ||
    { tail -40 "$B/fuzz-$f.log"; echo "sanitize: fuzz_$f FAILED (input in $B/fuzz-artifacts/)"; exit 1; }
  runs=$(grep -a -m1 'stat::number_of_executed_units' "$B/fuzz-$f.log" | awk '{print $2}')
  echo "sanitize: fuzz_$f ${runs:-?} inputs$([ -n "${FUZZ_RUNS:-}" ] || echo " in $FUZZ_SECONDS s"), no finding"
done
echo "sanitize: done in $(($(date +%s) - t0)) s"
