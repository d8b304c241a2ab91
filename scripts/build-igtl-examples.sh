#!/usr/bin/env bash
# Builds the upstream OpenIGTLink example programs that Debian's openigtlink-examples package
# ships as sources (/usr/share/doc/openigtlink-examples/examples) into OUTPUT_DIR, a folder of
# the build tree: the source tree and /usr/share are never written. Only the programs the
# peer tests run are built (all of them with --all). Idempotent: a second run only checks.
#
#   bash scripts/build-igtl-examples.sh OUTPUT_DIR [--all | TARGET...]
set -euo pipefail

out=${1:?usage: build-igtl-examples.sh OUTPUT_DIR [--all | TARGET...]}
shift
src=${VRCM_IGTL_EXAMPLES_SRC:-/usr/share/doc/openigtlink-examples/examples}
if [[ ! -f "$src/CMakeLists.txt" ]]; then
  echo "build-igtl-examples: $src/CMakeLists.txt not found (install the Debian package openigtlink-examples)" >&2
  exit 1
fi
targets=(TrackerServer TrackingDataServer ReceiveClient)
if [[ $# -gt 0 ]]; then
  if [[ $1 == --all ]]; then targets=(all); else targets=("$@"); fi
fi

mkdir -p "$out"
log="$out/build.log"
if ! cmake -S "$src" -B "$out" -DCMAKE_BUILD_TYPE=Release -Wno-dev >"$log" 2>&1; then
  cat "$log" >&2
  echo "build-igtl-examples: configuring $src failed" >&2
  exit 1
fi
if ! cmake --build "$out" -j2 --target "${targets[@]}" >>"$log" 2>&1; then
  tail -40 "$log" >&2
  echo "build-igtl-examples: building ${targets[*]} failed (log: $log)" >&2
  exit 1
fi
for t in "${targets[@]}"; do
  [[ $t == all ]] && continue
  found=$(find "$out" -type f -name "$t" -perm -u+x | head -1)
  if [[ -z $found ]]; then
    echo "build-igtl-examples: $t was not produced" >&2
    exit 1
  fi
  echo "built $found"
done
