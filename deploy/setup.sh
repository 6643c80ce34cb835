#!/usr/bin/env bash
# Installs every dependency of the project: Debian packages by apt-get, Python packages into a
# virtual environment under the build folder. Idempotent: a second run installs nothing new.
#
# Usage: deploy/setup.sh [BUILD_DIR]   (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-${BUILD_DIR:-build}}

# One package list; each later capability adds its own line here.
debian_packages=(
  build-essential cmake ninja-build pkg-config git   # the build
  ccache                                             # compiler cache: rebuilds of unchanged files are free
  zlib1g-dev                                         # CRC-32 of the .dee file
  nlohmann-json3-dev                                 # JSON (protocol, benchmark reports)
  libembree-dev libtbb-dev                           # ray tracing kernels, parallel tiles
  libhwy-dev                                         # Highway: SIMD across a chain of tubelets
  libturbojpeg0-dev libopenimageio-dev               # JPEG frames; PNG, EXR, TIFF images
  libcli11-dev                                       # command-line parsing
  libhdf5-openmpi-dev libfftw3-dev                   # scalar fields and trajectory files (parallel HDF5); synthetic turbulence
  openmpi-bin libopenmpi-dev                         # distributed extraction (mpirun; tests run it oversubscribed)
  libcpp-httplib-dev                                 # the server's REST API, static files, MJPEG
  libboost-dev                                       # Boost.Beast: the server's WebSocket endpoint
  libarchive-dev                                     # batch-job frame archives (tar)
  prometheus-cpp-dev                                 # the server's metrics: registry, counters, histogram, text format
  libgtest-dev googletest                            # unit tests (ctest)
  clang libclang-rt-14-dev                           # fuzz targets (libFuzzer, tests/fuzz)
  clang-format                                       # C++ formatting (.clang-format, checked by deploy/test.sh)
  chromium                                           # browser tests (Playwright drives it)
  python3 python3-venv                               # API / tool tests (pytest)
  systemd                                            # systemd-analyze verify of deploy/systemd/ (tests)
  nginx-light openssl                                # the page behind a TLS proxy under a path prefix (tests)
  slurm-wlm munge                                    # a single-node Slurm for deploy/slurm/ (tests)
  ruby                                               # erb: the Open OnDemand app's templates (tests)
)

# npm installs the page's plotting library (below); the machine's own Node.js will do.
command -v npm > /dev/null || debian_packages+=(npm)

missing=()
for p in "${debian_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo_cmd apt-get update -q
  $sudo_cmd apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# Python packages: pinned in deploy/requirements.txt, installed into BUILD_DIR/venv.
venv="$build_dir/venv"
if [ ! -x "$venv/bin/python" ]; then
  echo "setup: creating Python venv in $venv"
  mkdir -p "$build_dir"
  python3 -m venv "$venv"
fi
stamp="$venv/.requirements-installed"
if [ ! -f "$stamp" ] || ! cmp -s deploy/requirements.txt "$stamp"; then
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r deploy/requirements.txt
  cp deploy/requirements.txt "$stamp"
fi
# npm_install PACKAGE_JSON DIR: the packages PACKAGE_JSON pins, into DIR/node_modules;
# npm_installed PACKAGE_JSON DIR: whether that very file was installed there last.
npm_installed() { [ -f "$2/.package-installed" ] && cmp -s "$1" "$2/.package-installed"; }
npm_install() {
  echo "setup: installing the packages of $1"
  mkdir -p "$2"
  cp "$1" "$2/package.json"
  npm install --prefix "$2" --no-package-lock --no-audit --no-fund --loglevel=error > /dev/null
  cp "$1" "$2/.package-installed"
}
# The page's third-party ES modules: pinned in deploy/web-vendor/package.json, installed into
# BUILD_DIR/npm; the files the page loads are copied to BUILD_DIR/web-vendor, which de-server
# serves at /vendor/ (--vendor).
npm_dir="$build_dir/npm"
vendor="$build_dir/web-vendor"
if ! npm_installed deploy/web-vendor/package.json "$npm_dir" || [ ! -f "$vendor/uplot/uPlot.esm.js" ]; then
  npm_install deploy/web-vendor/package.json "$npm_dir"
  rm -rf "$vendor.new"
  mkdir -p "$vendor.new/uplot"
  uplot="$npm_dir/node_modules/uplot"
  cp "$uplot/dist/uPlot.esm.js" "$uplot/dist/uPlot.min.css" "$uplot/LICENSE" "$vendor.new/uplot/"
  rm -rf "$vendor"
  mv "$vendor.new" "$vendor"
fi
# ESLint and TypeScript's checker for web/ and tests/web/: pinned in deploy/web-lint/package.json,
# installed into BUILD_DIR/npm-lint with ESLint's config beside it (so that its imports resolve).
lint_dir="$build_dir/npm-lint"
if ! npm_installed deploy/web-lint/package.json "$lint_dir" || [ ! -x "$lint_dir/node_modules/.bin/eslint" ] ||
   [ ! -x "$lint_dir/node_modules/.bin/tsc" ]; then
  npm_install deploy/web-lint/package.json "$lint_dir"
fi
cp deploy/web-lint/eslint.config.mjs "$lint_dir/eslint.config.mjs"
echo "setup: dependencies present (venv: $venv, page modules: $vendor, ESLint and tsc: $lint_dir)"
