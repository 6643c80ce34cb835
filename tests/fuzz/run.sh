#!/usr/bin/env bash
# Builds the fuzz targets with clang (libFuzzer, ASan, UBSan) in BUILD_DIR/fuzz and runs each
# on its seed corpus for SECONDS (default 60). A finding (crash, leak, sanitizer report, timeout)
# makes this fail and leaves the input in BUILD_DIR/fuzz/findings/. New corpus entries go to
# BUILD_DIR/fuzz/corpus/, not into the repository.
#
# Usage: tests/fuzz/run.sh [SECONDS] [TARGET...]      (BUILD_DIR=build)
set -euo pipefail
cd "$(dirname "$0")/../.."
build_dir=${BUILD_DIR:-build}
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(dee_reader field_reader requests client_messages)
fuzz_dir="$build_dir/fuzz"

cmake -S . -B "$fuzz_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDE_FUZZ=ON \
  -DCMAKE_CXX_COMPILER=clang++ > /dev/null
cmake --build "$fuzz_dir" --target "${targets[@]/%/_fuzz}"

mkdir -p "$fuzz_dir/findings"
# fuzz_one TARGET: one bounded run; its report goes to BUILD_DIR/fuzz/TARGET.log.
fuzz_one() {
  local t=$1 corpus="$fuzz_dir/corpus/$1" log="$fuzz_dir/$1.log"
  mkdir -p "$corpus"
  # -timeout: one input taking over 10 s is a finding; -rss_limit_mb bounds memory.
  "$fuzz_dir/bin/${t}_fuzz" "$corpus" "tests/fuzz/corpus/$t" -max_total_time="$seconds" \
    -timeout=10 -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="$fuzz_dir/findings/$t-" \
    -print_final_stats=1 > "$log" 2>&1
}
# The targets run side by side, one per core: each is single-threaded.
parallel=$(nproc)
pids=() names=()
status=0
wait_one() {
  local i=$1
  if ! wait "${pids[$i]}"; then
    echo "fuzz: ${names[$i]} FAILED (see $fuzz_dir/${names[$i]}.log and $fuzz_dir/findings/)"
    tail -30 "$fuzz_dir/${names[$i]}.log"
    status=1
  fi
  local runs
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$fuzz_dir/${names[$i]}.log" | grep -o '[0-9]*$' || echo "?")
  echo "fuzz: ${names[$i]}: $runs executions in ${seconds} s"
}
for t in "${targets[@]}"; do
  if [ ${#pids[@]} -ge "$parallel" ]; then
    wait_one 0
    pids=("${pids[@]:1}") names=("${names[@]:1}")
  fi
  fuzz_one "$t" &
  pids+=($!) names+=("$t")
done
for i in "${!pids[@]}"; do wait_one "$i"; done
exit $status
