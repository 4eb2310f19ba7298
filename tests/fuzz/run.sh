#!/usr/bin/env bash
# Builds the libFuzzer targets (clang++, ASan + UBSan) and runs each for SECONDS (default 60) on a
# working copy of its seed corpus (tests/fuzz/corpus/<target>). Fails on any crash, sanitizer report,
# leak, timeout (-timeout=10 s per input) or out-of-memory (-rss_limit_mb); the input that did it is
# kept as build-fuzz/artifacts/<target>-*. Usage: tests/fuzz/run.sh [SECONDS] [target ...]
# Environment: FUZZ_BUILD (build folder, default build-fuzz), FUZZ_JOBS (build jobs, default 2).
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(robot_loader walk_config mat_reader link_decoder robot_protocol robot_plant view_requests
                                      view_log campaign_file)
build="${FUZZ_BUILD:-build-fuzz}"

mkdir -p "$build"
cmake -S tests/fuzz -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo > "$build/build.log" 2>&1 ||
  { tail -30 "$build/build.log"; exit 1; }
cmake --build "$build" -j"${FUZZ_JOBS:-2}" --target "${targets[@]/#/fuzz_}" >> "$build/build.log" 2>&1 ||
  { tail -50 "$build/build.log"; exit 1; }

mkdir -p "$build/artifacts"
status=0
summary=""
for t in "${targets[@]}"; do
  work="$build/corpus/$t"
  mkdir -p "$work"
  cp -n tests/fuzz/corpus/"$t"/* "$work"/ 2>/dev/null || true
  log="$build/$t.log"
  echo "fuzz: $t for ${seconds} s"
  set +e
  ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/fuzz_$t" "$work" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$build/artifacts/$t-" > "$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || true)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || true)
  line=$(printf '%-13s %8s s  %10s executions  cov %6s  ft %6s  corpus %5s' "$t" "$seconds" "${execs:-?}" \
         "${cov:-?}" "${ft:-?}" "$(ls "$work" | wc -l)")
  if [ $rc -ne 0 ]; then
    status=1
    line="$line  FAILED (exit $rc; see $log)"
    grep -m1 -E 'ERROR: |runtime error|deadly signal|Timeout|out-of-memory|uncaught exception' "$log" || true
  fi
  summary="$summary$line"$'\n'
done
printf '\nfuzz summary\n%s' "$summary"
exit $status
