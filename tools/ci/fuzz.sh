#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Fuzz every parser of outside input (tests/fuzz) for a bounded time each.
#   tools/ci/fuzz.sh [seconds-per-target] [build-dir]     (default 60 s, build-fuzz)
# Builds the libFuzzer targets with clang-14 (-fsanitize=fuzzer,address,undefined),
# then runs them two at a time (FUZZ_JOBS) from the seed corpora in
# tests/fuzz/corpus/<target>/; new inputs go to <build>/corpus/<target>, never into the
# repo. Fails on a crash, a sanitizer report, a leak, a timeout (> 10 s for one input) or
# an out-of-memory (> 2 GiB); the input that did it is left in <build>/artifacts/.
# Prints, per target, executions, coverage (libFuzzer cov:/ft:) and exec/s.
set -euo pipefail
cd "$(dirname "$0")/../.."
secs=${1:-60}
build=${2:-build-fuzz}
jobs=${FUZZ_JOBS:-2}
start=$(date +%s)

bash tools/deps.sh build
bash tools/ci/ensure-packages.sh clang-14 libclang-rt-14-dev

CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
  -DATT_FUZZ=ON -DATT_BUILD_TESTS=OFF -DATT_BUILD_BENCH=OFF -DATT_WERROR=ON >/dev/null
cmake --build "$build" -j2 --target fuzz_all
built=$(date +%s)

targets=(command config tempcal csv dbc socket_server)
mkdir -p "$build/artifacts" "$build/logs"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

run_one() {
  local t=$1
  mkdir -p "$build/corpus/$t"
  # Lines of the socket protocol are at most 4 KiB; let the server fuzzer go past it.
  local max_len=4096
  if [ "$t" = socket_server ]; then max_len=12000; fi
  "$build/tests/fuzz/fuzz_$t" -max_total_time="$secs" -rss_limit_mb=2048 -timeout=10 \
    -max_len=$max_len -print_final_stats=1 -artifact_prefix="$build/artifacts/$t-" \
    "$build/corpus/$t" "tests/fuzz/corpus/$t" "$build/tests/fuzz/seed/$t" >"$build/logs/$t.log" 2>&1
}

pids=(); names=(); failed=()
for t in "${targets[@]}"; do
  run_one "$t" &
  pids+=($!); names+=("$t")
  if [ ${#pids[@]} -ge "$jobs" ]; then
    wait "${pids[0]}" || failed+=("${names[0]}")
    pids=("${pids[@]:1}"); names=("${names[@]:1}")
  fi
done
for i in "${!pids[@]}"; do wait "${pids[$i]}" || failed+=("${names[$i]}"); done

printf '%-14s %12s %8s %8s %8s %7s\n' target executions cov ft exec/s corpus
for t in "${targets[@]}"; do
  log="$build/logs/$t.log"
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  execs=$(grep -oE 'stat::number_of_executed_units: [0-9]+' "$log" | awk '{print $2}' || true)
  eps=$(sed -nE 's/.* exec\/s: ([0-9]+).*/\1/p' <<<"$last" || true)
  cov=$(sed -nE 's/.* cov: ([0-9]+).*/\1/p' <<<"$last" || true)
  ft=$(sed -nE 's/.* ft: ([0-9]+).*/\1/p' <<<"$last" || true)
  corp=$(sed -nE 's/.* corp: ([0-9]+).*/\1/p' <<<"$last" || true)
  printf '%-14s %12s %8s %8s %8s %7s\n' "$t" "${execs:--}" "${cov:--}" "${ft:--}" "${eps:--}" "${corp:--}"
done

dur=$(( $(date +%s) - start ))
if [ ${#failed[@]} -gt 0 ]; then
  for t in "${failed[@]}"; do
    echo "--- fuzz_$t failed; log $build/logs/$t.log:" >&2
    grep -E 'ERROR|SUMMARY|runtime error|Test unit written|deadly signal' "$build/logs/$t.log" | head -20 >&2
  done
  echo "tools/ci/fuzz.sh: FAILED (${failed[*]}) after ${dur} s" >&2
  exit 1
fi
echo "tools/ci/fuzz.sh: all ${#targets[@]} targets clean, ${secs} s each, build $(( built - start )) s, total ${dur} s"
