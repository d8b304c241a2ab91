#!/usr/bin/env bash
# vrcm developer entry point: the README's two quick-start commands call this.
#   bash scripts/dev.sh planner [planner args]   set up, build, launch the planner (simulated robot)
#   bash scripts/dev.sh test                     set up, build, run the whole test suite
#   bash scripts/dev.sh setup | build            the single steps
# Environment: BUILD_DIR (default build), BUILD_TYPE (default RelWithDebInfo),
#              VRCM_SANITIZE=ON for an ASan+UBSan build, JOBS (default nproc).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
BUILD_DIR="${BUILD_DIR:-build}"
BUILD_TYPE="${BUILD_TYPE:-RelWithDebInfo}"
JOBS="${JOBS:-$(nproc)}"

# Every Debian 12 package the build, the tests and the tools need.
PACKAGES=(
  cmake make g++ pkg-config ccache git
  qtbase5-dev libqt5charts5-dev libqt5opengl5-dev
  libvtk9-dev libvtk9-qt-dev
  libeigen3-dev nlohmann-json3-dev
  libopenigtlink-dev openigtlink-examples
  libinsighttoolkit5-dev libgdcm-dev zlib1g-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  xvfb xauth libgl1-mesa-dri fonts-dejavu-core util-linux iproute2 python3
  clang-14 libclang-rt-14-dev
)

setup() {
  local missing=()
  local p
  for p in "${PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "setup: all ${#PACKAGES[@]} packages present"
    return 0
  fi
  echo "setup: installing ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
      echo "setup: not root and no sudo; install as root: apt-get install ${missing[*]}" >&2
      exit 1
    fi
  fi
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

build() {
  local extra=()
  if [ "${VRCM_SANITIZE:-OFF}" = "ON" ]; then extra+=(-DVRCM_SANITIZE=ON); fi
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE="$BUILD_TYPE" "${extra[@]}" >/dev/null
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

xdg_runtime() {
  if [ -z "${XDG_RUNTIME_DIR:-}" ] || [ ! -d "${XDG_RUNTIME_DIR}" ]; then
    export XDG_RUNTIME_DIR="/tmp/vrcm-runtime-$(id -u)"
    mkdir -p "$XDG_RUNTIME_DIR" && chmod 0700 "$XDG_RUNTIME_DIR"
  fi
}

cmd="${1:-}"
[ $# -gt 0 ] && shift
case "$cmd" in
  setup) setup ;;
  build) setup; build ;;
  test)
    setup; build; xdg_runtime
    ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" "$@"
    ;;
  planner)
    setup; build; xdg_runtime
    exec "$BUILD_DIR/app/vrcm-planner" "$@"
    ;;
  *)
    sed -n '2,7p' "$0"
    exit 2
    ;;
esac
