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
status=0
for t in "${targets[@]}"; do
  corpus="$fuzz_dir/corpus/$t"
  mkdir -p "$corpus"
  log="$fuzz_dir/$t.log"
  # -timeout: one input taking over 10 s is a finding; -rss_limit_mb bounds memory.
  if ! "$fuzz_dir/bin/${t}_fuzz" "$corpus" "tests/fuzz/corpus/$t" -max_total_time="$seconds" \
      -timeout=10 -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="$fuzz_dir/findings/$t-" \
      -print_final_stats=1 > "$log" 2>&1; then
    echo "fuzz: $t FAILED (see $log and $fuzz_dir/findings/)"
    tail -30 "$log"
    status=1
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  echo "fuzz: $t: $runs executions in ${seconds} s"
done
exit $status
