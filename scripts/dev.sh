#!/usr/bin/env bash
# vrcm developer entry point: the README's two quick-start commands call this.
#   bash scripts/dev.sh planner [planner args]   set up, build, launch the planner (simulated robot)
#   bash scripts/dev.sh test                     set up, build, run the whole test suite: the
#                                                suite, then the sanitizer suite, then bounded
#                                                fuzzing (what CI runs; README, "Continuous
#                                                integration", says how long each part takes)
#   bash scripts/dev.sh suite [ctest args]       the normal build's suite only (quicker)
#   bash scripts/dev.sh sanitize [ctest args]    the headless suite (all but the GUI tests) again,
#                                                built with ASan, UBSan and float-cast-overflow in
#                                                build-asan
#   bash scripts/dev.sh fuzz [SECONDS]           the libFuzzer targets (clang) in build-fuzz, each
#                                                for SECONDS (default 60); a crash is kept as a
#                                                regression in tests/fuzz/regressions/
#   bash scripts/dev.sh setup | build            the single steps
# CI (.ci/run) runs test. FUZZ_SECONDS sets test's fuzzing time per target (default 30; the
# fuzz command's own default is 60).
# Environment: BUILD_DIR (default build), BUILD_TYPE (default RelWithDebInfo),
#              VRCM_SANITIZE=ON for an ASan+UBSan+float-cast-overflow build, JOBS (default nproc).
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
  cmake --build "$BUILD_DIR" -j "$JOBS" "$@"
}

xdg_runtime() {
  if [ -z "${XDG_RUNTIME_DIR:-}" ] || [ ! -d "${XDG_RUNTIME_DIR}" ]; then
    export XDG_RUNTIME_DIR="/tmp/vrcm-runtime-$(id -u)"
    mkdir -p "$XDG_RUNTIME_DIR" && chmod 0700 "$XDG_RUNTIME_DIR"
  fi
}

# The sanitizers' run-time settings: every finding fatal, leaks checked, and leaks inside
# system libraries (fontconfig, D-Bus, Mesa) suppressed by the checked-in file; nothing of
# vrcm's own code is ever suppressed.
sanitizer_env() {
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0:strict_string_checks=1:check_initialization_order=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  export LSAN_OPTIONS="suppressions=$here/tests/sanitizers/lsan.supp:print_suppressions=0"
}

# The headless suite under the sanitizers: only what it runs is built (target vrcm_headless);
# the GUI tests (label gui) run in the normal build only.
sanitize() {
  local dir="${SANITIZE_BUILD_DIR:-build-asan}"
  BUILD_DIR="$dir" VRCM_SANITIZE=ON build --target vrcm_headless
  xdg_runtime
  sanitizer_env
  ctest --test-dir "$dir" --output-on-failure -j "$JOBS" -LE gui "$@"
}

# Each libFuzzer target for a bounded time on a scratch copy of its seed corpus. A crashing
# input is copied into tests/fuzz/regressions/TARGET/ (commit it: the normal suite's
# fuzz.replay_TARGET then replays it for ever after) and the stage fails.
fuzz() {
  local seconds="${1:-${FUZZ_SECONDS:-60}}"
  local dir="${FUZZ_BUILD_DIR:-build-fuzz}"
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVRCM_FUZZ=ON >/dev/null
  cmake --build "$dir" -j "$JOBS" --target fuzz_all
  sanitizer_env
  local failed=0 t
  for t in $(sed -n 's/^set(VRCM_FUZZ_TARGETS \(.*\))$/\1/p' tests/fuzz/CMakeLists.txt); do
    local work="$dir/fuzz-work/$t"
    rm -rf "$work" && mkdir -p "$work/corpus" "$work/crashes"
    cp tests/fuzz/corpus/"$t"/* "$work/corpus/"
    echo "fuzz: $t for ${seconds} s"
    if ! "$dir/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
         -print_final_stats=1 -artifact_prefix="$work/crashes/" "$work/corpus" >"$work/log" 2>&1; then
      failed=1
      echo "fuzz: $t FAILED; last lines of $work/log:" >&2
      tail -n 40 "$work/log" >&2
    fi
    local a
    for a in "$work"/crashes/*; do
      [ -e "$a" ] || continue
      cp "$a" "tests/fuzz/regressions/$t/"
      echo "fuzz: kept $(basename "$a") in tests/fuzz/regressions/$t/ (commit it)" >&2
      failed=1
    done
    grep -E "^stat::number_of_executed_units|^stat::new_units_added" "$work/log" | sed "s/^/fuzz: $t /" || true
  done
  return $failed
}

# Runs one stage of `test`, timing it; the summary at the end lists every stage's minutes.
stage_times=()
timed() {
  local name="$1"
  shift
  local t0=$SECONDS rc=0
  echo "==== $name"
  "$@" || rc=$?
  local dt=$((SECONDS - t0))
  stage_times+=("$(printf '%-34s %3d min %02d s  %s' "$name" $((dt / 60)) $((dt % 60)) "$([ $rc -eq 0 ] && echo ok || echo "FAILED ($rc)")")")
  return $rc
}
summary() {
  echo "==== stages"
  local l
  for l in "${stage_times[@]}"; do echo "  $l"; done
}
suite() {
  xdg_runtime
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" "$@"
}

cmd="${1:-}"
[ $# -gt 0 ] && shift
case "$cmd" in
  setup) setup ;;
  build) setup; build ;;
  test)
    # Every stage runs even after a failed one (a CI log then shows them all); the exit code
    # is the first failure's.
    trap summary EXIT
    rc=0
    stage() { local r=0; timed "$@" || r=$?; [ $rc -ne 0 ] || rc=$r; }
    stage "setup (packages)" setup
    [ $rc -eq 0 ] || exit $rc
    stage "build" build
    [ $rc -eq 0 ] && stage "suite" suite "$@"
    stage "sanitizer build + headless suite" sanitize
    stage "fuzzing (${FUZZ_SECONDS:-30} s per target)" fuzz "${FUZZ_SECONDS:-30}"
    exit $rc
    ;;
  suite)
    setup; build; suite "$@"
    ;;
  sanitize)
    setup; sanitize "$@"
    ;;
  fuzz)
    setup; fuzz "$@"
    ;;
  planner)
    setup; build; xdg_runtime
    exec "$BUILD_DIR/app/vrcm-planner" "$@"
    ;;
  *)
    sed -n '2,18p' "$0"
    exit 2
    ;;
esac
