# Shared set-up for scripts/demo and scripts/test: Debian packages, configure, build.
# Idempotent: each step is skipped when already done.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
PRESET="${DEM_PRESET:-release}"
BUILD_DIR="$ROOT/build"
[ "$PRESET" = release ] || BUILD_DIR="$ROOT/build-$PRESET"

# Build and runtime dependencies, all from Debian's archive.
DEM_PACKAGES=(build-essential cmake ninja-build pkg-config
  libeigen3-dev libnlopt-cxx-dev libsqlite3-dev sqlite3 nlohmann-json3-dev
  catch2 libcli11-dev libcairo2-dev libfmt-dev
  libopenmpi-dev openmpi-bin)

ensure_packages() {
  local missing=()
  for p in "${DEM_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" -ne 0 ]; then
    echo "missing Debian packages: ${missing[*]}" >&2
    echo "install them with: sudo apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
  echo "installing Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}" >/dev/null
}

configure_and_build() {
  cd "$ROOT"
  if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
    cmake --preset "$PRESET" >/dev/null
  fi
  cmake --build "$BUILD_DIR" --parallel "$(nproc)"
}

setup() {
  ensure_packages
  configure_and_build
}
