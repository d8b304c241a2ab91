#!/usr/bin/env bash
# vrcm run --record FILE: the session log (docs/session-log.md) is written without changing the
# run (every JSON field but compute_time_ms, which is wall-clock controller time, equals the
# unrecorded run's); FILE.recording while it runs, FILE after; a gzip log holds the same lines;
# a run that never starts (bad input, unwritable log) leaves no file and exits 2.
. "$(dirname "$0")/lib.bash"
command -v python3 >/dev/null || fail "python3 is needed to check the JSON"

same_run() {  # $1, $2 = JSON results: equal but for compute_time_ms
  python3 - "$1" "$2" <<'PY' || fail "recording changed the run: $1 vs $2"
import json, sys
a, b = json.loads(sys.argv[1]), json.loads(sys.argv[2])
del a["compute_time_ms"], b["compute_time_ms"]
assert a == b, (a, b)
PY
}

for w in align-move virtual-rcm hybrid; do
  plain=$("$vrcm" run --scenario table1-set2 --workflow $w --seed 4 --json) || fail "$w: unrecorded run failed"
  rec=$("$vrcm" run --scenario table1-set2 --workflow $w --seed 4 --json --record "$tmp/$w.jsonl"); rc=$?
  [ $rc -eq 0 ] || fail "$w: recorded run exited $rc"
  same_run "$plain" "$rec"
  [ -f "$tmp/$w.jsonl" ] || fail "$w: no log written"
  [ -e "$tmp/$w.jsonl.recording" ] && fail "$w: FILE.recording left behind"
  python3 - "$tmp/$w.jsonl" "$rec" <<'PY' || fail "$w: log content"
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
head = lines[0]
assert head["type"] == "session" and head["schema"] == "vrcm-session-log" and head["version"] == "1.1", head
assert head["program"] == "vrcm run", head
assert [l["seq"] for l in lines] == list(range(len(lines)))
types = [l["type"] for l in lines]
for t in ("scenario", "devices", "plan", "parameters", "calibration", "start", "decision", "sample", "reading", "motion", "step", "result"):
    assert t in types, t
assert types[-1] == "result"
# The parameters as the run used them, after the calibration they are resolved from.
assert types.index("parameters") > types.index("calibration"), types[:8]
par = lines[types.index("parameters")]
assert par["values"]["sensing.jitterCorrelationS"] >= 0, par
assert par["requested"]["sensing.jitterCorrelationS"] == -1, par
res, run = lines[-1], json.loads(sys.argv[2])
for k in ("status", "converged", "steps", "final", "initial"):
    assert all(res[k][x] == run[k][x] for x in run[k]) if isinstance(run[k], dict) else res[k] == run[k], k
PY
done

# Compressed: the same events as the plain log of the same run.
"$vrcm" run --scenario table1-set1 --seed 3 --record "$tmp/p.jsonl" >/dev/null || fail "plain record"
"$vrcm" run --scenario table1-set1 --seed 3 --record "$tmp/z.jsonl.gz" >/dev/null || fail "gzip record"
gzip -t "$tmp/z.jsonl.gz" || fail "the .gz log is not a valid gzip stream"
python3 - "$tmp/p.jsonl" "$tmp/z.jsonl.gz" <<'PY' || fail "gzip log differs from the plain one"
import gzip, json, sys
a = [json.loads(l) for l in open(sys.argv[1])]
b = [json.loads(l) for l in gzip.open(sys.argv[2], "rt")]
strip = lambda l: {k: v for k, v in l.items() if k not in ("created_utc", "compute_ms", "compute_time_ms")}
assert len(a) == len(b), (len(a), len(b))
assert [l["type"] for l in a] == [l["type"] for l in b]
assert all(strip(x) == strip(y) or x["type"] in ("result", "step", "calibration") for x, y in zip(a, b))
PY
[ "$(stat -c %s "$tmp/z.jsonl.gz")" -lt "$(( $(stat -c %s "$tmp/p.jsonl") / 2 ))" ] || fail "gzip log is not smaller than half"

# A run that never starts leaves no log.
out=$("$vrcm" run --scenario table1-set1 --workflow nope --record "$tmp/bad.jsonl" 2>"$tmp/err"); rc=$?
[ $rc -eq 2 ] || fail "bad workflow exited $rc"
[ -e "$tmp/bad.jsonl" ] || [ -e "$tmp/bad.jsonl.recording" ] && fail "bad input left a log"
out=$("$vrcm" run --scenario table1-set1 --record "$tmp/no/such/dir/x.jsonl" 2>"$tmp/err"); rc=$?
[ $rc -eq 2 ] || fail "unwritable log exited $rc"
[ -z "$out" ] || fail "unwritable log wrote to stdout: $out"
grep -qF "x.jsonl" "$tmp/err" || fail "the message does not name the log: $(cat "$tmp/err")"
out=$("$vrcm" run --scenario table1-set1 --record 2>"$tmp/err"); rc=$?
[ $rc -eq 2 ] || fail "--record without a file exited $rc"
echo ok
