#!/usr/bin/env bash
# Runs a command under its own Xvfb server. The server picks a free display itself
# (-displayfd), so parallel GUI tests never race for the same display number, which
# `xvfb-run -a` can do when several start at once.
set -u
dir=$(mktemp -d "${TMPDIR:-/tmp}/vrcm-xvfb.XXXXXX")
trap 'rm -rf "$dir"' EXIT
Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp 3>"$dir/display" 2>"$dir/log" &
xpid=$!
for _ in $(seq 1 200); do
  [ -s "$dir/display" ] && break
  if ! kill -0 "$xpid" 2>/dev/null; then
    echo "with-xvfb: Xvfb did not start:" >&2; cat "$dir/log" >&2; exit 1
  fi
  sleep 0.05
done
if [ ! -s "$dir/display" ]; then
  echo "with-xvfb: Xvfb gave no display within 10 s" >&2; kill "$xpid" 2>/dev/null; exit 1
fi
export DISPLAY=":$(head -n1 "$dir/display")"
"$@"
rc=$?
kill "$xpid" 2>/dev/null
wait "$xpid" 2>/dev/null
exit $rc
