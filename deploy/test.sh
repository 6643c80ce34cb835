#!/usr/bin/env bash
# Runs every test: installs what is missing, checks the C++ formatting (clang-format) and lints
# (ruff, ESLint), runs the page's unit tests
# (node), builds, runs ctest (unit tests), then pytest
# (the command-line tools, the REST/WebSocket API against a started de-server, the deployment
# files against Slurm, systemd and Open OnDemand's templates, and the web client in Debian's
# chromium through Playwright). Prints the seconds of each phase and the total.
#
# Usage: deploy/test.sh            (BUILD_DIR=build by default)
# Set DE_SANITIZE=0 to skip the address/undefined-sanitizer passes, DE_FUZZ_SECONDS=0 to skip the
# bounded fuzzing runs (default 60 s per target; tests/fuzz/run.sh runs them longer).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${BUILD_DIR:-build}

# phase NAME COMMAND...: runs the command, and notes how long it took for the summary at the end.
phase_names=() phase_seconds=()
suite_start=$SECONDS
phase() {
  local name=$1 start=$SECONDS
  shift
  echo "test: == $name"
  "$@"
  phase_names+=("$name")
  phase_seconds+=($((SECONDS - start)))
  echo "test: == $name: $((SECONDS - start)) s"
}
summary() {
  local status=$?
  echo "test: phase times (s):"
  local i
  for i in "${!phase_names[@]}"; do printf 'test:   %6d  %s\n' "${phase_seconds[$i]}" "${phase_names[$i]}"; done
  printf 'test:   %6d  total%s\n' $((SECONDS - suite_start)) "$([ $status = 0 ] || echo ", FAILED")"
}
trap summary EXIT

phase "setup" deploy/setup.sh "$build_dir"
# C++: the formatting of .clang-format (clang-format -i over a file applies it).
check_format() { find core approx server protocol tests \( -name '*.cpp' -o -name '*.h' \) -print0 | xargs -0 clang-format --dry-run --Werror; }
phase "format (clang-format)" check_format
# Python: the lint rules of ruff.toml, over the tests, the clients and the deploy scripts.
phase "lint (ruff)" "$build_dir/venv/bin/ruff" check --quiet tests protocol deploy
# The page's modules and their tests: ESLint (deploy/web-lint/eslint.config.mjs), TypeScript's
# checker over the modules' JSDoc types (deploy/web-lint/tsconfig.json), then the unit tests of
# the modules that need no page (tests/web/, Node's own test runner).
phase "lint (eslint)" "$build_dir/npm-lint/node_modules/.bin/eslint" --config "$build_dir/npm-lint/eslint.config.mjs" web tests/web
phase "types (tsc --checkJs)" "$build_dir/npm-lint/node_modules/.bin/tsc" -p deploy/web-lint/tsconfig.json
phase "web unit tests (node --test)" node --test --test-reporter=spec tests/web/*.test.mjs
configure_and_build() {
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build "$build_dir"
}
phase "build (release)" configure_and_build

phase "ctest" ctest --test-dir "$build_dir" --output-on-failure -j 2

# Embree chooses its kernels by the CPU (SSE4.2, AVX2, AVX-512: BVH and packet widths, the order
# it visits boxes in); what is rendered and picked may not depend on it. The tests that trace
# through Embree, again under each ISA this CPU offers, forced through the device configuration.
embree_isas() {
  local flags
  flags=" $(grep -m1 '^flags' /proc/cpuinfo | cut -d: -f2) "
  local isas="sse4.2"
  [[ $flags == *" avx2 "* ]] && isas+=" avx2"
  local f all512=1
  for f in avx512f avx512dq avx512cd avx512bw avx512vl; do [[ $flags == *" $f "* ]] || all512=0; done
  [ "$all512" = 1 ] && isas+=" avx512"
  echo "$isas"
}
embree_tests='Pick.*:*ReferenceImage*:Renderer.*:TubeletGeometry.*:Joints.*:FarOrigin.*:ElementColors.*'
every_isa() {
  local isa
  for isa in $(embree_isas); do
    echo "test: tests through Embree with isa=$isa"
    DE_EMBREE_CONFIG="isa=$isa" "$build_dir/bin/de_unit_tests" --gtest_filter="$embree_tests" --gtest_brief=1
  done
}
phase "unit tests under each Embree ISA" every_isa

# The file readers, request parsers, geometry kernels and the server's state machines must
# survive any byte sequence and any interleaving: every unit test runs under ASan and UBSan too,
# but for those that only repeat numerics at sanitizer speed (the million-ray stability runs, the
# dense scans of a solid, the DNS spin-ups and the extraction of whole fields): 139 s for all of
# them under the sanitizers, 27 s without those (2-core EPYC).
san_dir="$build_dir/sanitize"
sanitizer_exclusions='IntersectStability.*:TubeletIntersect.JoinedTubeletsAgreeWithADenseScanOfTheSolid'
sanitizer_exclusions+=':GaussianRandomField.MaximaDensityMatchesBardeen:DnsSolver.*:DnsRun.*:DnsField.*'
sanitizer_exclusions+=':Extraction.*:ApproximationBatch.*'
if [ "${DE_SANITIZE:-1}" != 0 ]; then
  build_sanitized() {
    # -O1 and line tables only (what a sanitizer report needs): half the compile time of -O2 -g
    # (http_api.cpp: 39 s against 77 s).
    cmake -S . -B "$san_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDE_SANITIZE=ON \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" > /dev/null
    cmake --build "$san_dir" --target de_unit_tests de-server de-scene
  }
  phase "build (sanitizers)" build_sanitized
  phase "unit tests under the sanitizers" "$san_dir/bin/de_unit_tests" --gtest_filter="-$sanitizer_exclusions" --gtest_brief=1
fi

# The parsers of outside bytes under libFuzzer (clang, ASan, UBSan), each for a bounded time on
# its seed corpus: a crash, a sanitizer report or an exception of the wrong type fails the run.
if [ "${DE_FUZZ_SECONDS:-60}" != 0 ]; then
  phase "fuzzing (build and runs)" env BUILD_DIR="$build_dir" tests/fuzz/run.sh "${DE_FUZZ_SECONDS:-60}"
fi

pytest_part() {
  DE_BUILD_DIR="$(cd "$1" && pwd)" "$build_dir/venv/bin/python" -m pytest -q "${@:2}"
}
phase "pytest tools" pytest_part "$build_dir" tests/tools
phase "pytest api" pytest_part "$build_dir" tests/api
phase "pytest deploy" pytest_part "$build_dir" tests/deploy
phase "pytest e2e" pytest_part "$build_dir" tests/e2e

# The server again, built with the sanitizers: the API tests drive its sockets, sessions and
# jobs from many threads, where a race or a use after free would show.
if [ "${DE_SANITIZE:-1}" != 0 ]; then
  phase "pytest api (sanitized server)" pytest_part "$san_dir" tests/api
fi
