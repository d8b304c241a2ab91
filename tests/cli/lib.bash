# The CLI tests' shared lines; each test script sources it right after its header comment:
#     . "$(dirname "$0")/lib.bash"
# with the vrcm binary as its first argument and the resource dir as its second. It sets
# `vrcm`, a scratch directory `tmp` removed on exit, and the helpers below. (Not named *.sh, so
# tests/CMakeLists.txt's glob does not register it as a test.)
set -u
vrcm="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# expect_bad WANT ARGS...: `vrcm ARGS...` is bad input: exit 2, nothing on stdout, exactly one
# line on stderr, and that line contains WANT. It runs in $bad_cwd (default: the current
# directory), so a script can check that nothing was written there; a script that defines
# `after_bad` has it called with ARGS afterwards, for its own checks of what must not exist.
bad_cwd="."
expect_bad() {
  local want="$1"; shift
  local out err rc
  out=$(cd "$bad_cwd" && "$vrcm" "$@" 2>"$tmp/err"); rc=$?
  err=$(cat "$tmp/err")
  [ $rc -eq 2 ] || fail "'$*' exited $rc, expected 2 (stderr: $err)"
  [ -z "$out" ] || fail "'$*' wrote to stdout: $out"
  [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] || fail "'$*': expected one message, got: $err"
  grep -qF -- "$want" <<<"$err" || fail "'$*': message '$err' does not mention '$want'"
  if declare -F after_bad >/dev/null; then after_bad "$@"; fi
  return 0
}

# offset_scenario FILE: the default scenario with a tracker field uniform over the working
# volume (5 mm RMS, correlation length 10 m): every point reads about 5 mm off, which no
# calibration sees and no averaging removes, so the true tip sits that far from the entry the
# controller holds its estimate on (an excursion the controller cannot see).
offset_scenario() {
  "$vrcm" scenario export default > "$1" || fail "scenario export"
  python3 -c "
import json, sys
s = json.load(open(sys.argv[1]))
s['name'] = 'default-offset'
s['tracker']['distortion'] = {'position_rms_mm': 5, 'orientation_rms_deg': 0, 'correlation_length_mm': 10000, 'seed': 1}
json.dump(s, open(sys.argv[1], 'w'))" "$1" || fail "could not write the offset scenario"
}
