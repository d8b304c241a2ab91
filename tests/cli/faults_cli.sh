#!/usr/bin/env bash
# vrcm faults: --json prints one object whose rows cover every fault in every workflow, each
# safe (halted or recovered with a clear status, nothing sent after the end, no limit crossed),
# exit 0; the table names every fault; bad input exits 2 with one line on stderr, nothing on stdout.
set -u
vrcm="$1"
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v python3 >/dev/null || fail "python3 is needed to check the JSON"

out=$("$vrcm" faults --json) || fail "faults --json exited $?"
python3 -c '
import json,sys
o=json.load(sys.stdin)
assert list(o.keys())==["scenario","strategy","seed","bound_mm","rows","all_safe"], list(o.keys())
assert o["all_safe"] is True
faults={r["fault"] for r in o["rows"]}
want={"dropout-burst","latency-spike","frozen-stream","pose-jump","nan-pose","clock-offset","outliers","stuck-joint","lost-steps","partial-motion","slow-reply","missing-reply","disconnect","estop"}
assert faults==want, faults
assert len(o["rows"])==3*len(want)
for r in o["rows"]:
    assert r["safe"] and not r["limit_crossed"] and r["motions_after_end"]==0, r
    assert r["status"] not in ("running","bad-input"), r
    if r["fault"]=="frozen-stream": assert r["status"]=="tracker-frozen", r
    if r["fault"]=="estop": assert r["status"]=="estop", r
' <<<"$out" || fail "faults JSON: $out"

table=$("$vrcm" faults --strategy fixed 2>/dev/null) || fail "faults table exited $?"
for f in dropout-burst latency-spike frozen-stream pose-jump nan-pose clock-offset outliers stuck-joint lost-steps partial-motion slow-reply missing-reply disconnect estop; do
  grep -q "^$f " <<<"$table" || fail "table lacks $f: $table"
done

# A scenario's own faults list drives `vrcm run`: the frozen stream halts it (exit 1) with the
# supervisor's status, and stderr says when the injected fault began.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$vrcm" scenario export default --output "$tmp/d.json" || fail "scenario export exited $?"
python3 - "$tmp/d.json" "$tmp/frozen.json" <<'PY' || fail "could not write the fault scenario"
import json, sys
s = json.load(open(sys.argv[1]))
s["faults"] = [{"kind": "frozen-stream", "at_motion": 3}]
json.dump(s, open(sys.argv[2], "w"))
PY
out=$("$vrcm" run --scenario "$tmp/frozen.json" --json 2>"$tmp/err"); rc=$?
[ $rc -eq 1 ] || fail "run with a frozen-stream fault exited $rc: $out $(cat "$tmp/err")"
python3 -c 'import json,sys; o=json.load(sys.stdin); assert o["status"]=="tracker-frozen", o["status"]' <<<"$out" ||
  fail "status: $out"
grep -q "injected fault frozen-stream began after motion 3" "$tmp/err" || fail "stderr: $(cat "$tmp/err")"
out=$("$vrcm" run --scenario "$tmp/d.json" --json 2>/dev/null) || fail "the same scenario without faults failed: $out"
"$vrcm" scenario show "$tmp/frozen.json" | grep -q "^Injected fault: frozen-stream after motion 3" || fail "show lacks the fault"

err=$("$vrcm" faults --workflow hybrid 2>&1 >/dev/null); rc=$?
[ $rc -eq 2 ] || fail "--workflow exited $rc"
[ "$(wc -l <<<"$err")" -eq 1 ] || fail "refusal not one line: $err"
out=$("$vrcm" faults --scenario no-such-scenario 2>/dev/null); rc=$?
[ $rc -eq 2 ] && [ -z "$out" ] || fail "bad scenario: rc $rc, stdout '$out'"
echo ok
