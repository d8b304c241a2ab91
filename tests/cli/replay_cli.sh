#!/usr/bin/env bash
# vrcm replay LOG: a recorded run replayed against today's controller is identical (exit 0); a
# log whose recorded command was changed diverges at that event, printed with the phase and
# both commands (exit 1); a truncated log is replayed up to the cut; a newer major version and
# an unknown what-if key are bad input (exit 2, one message, nothing on stdout); --what-if
# re-runs the recorded simulated run with another setting beside the recorded result.
. "$(dirname "$0")/lib.bash"
command -v python3 >/dev/null || fail "python3 is needed to edit the logs"

"$vrcm" run --scenario table1-set2 --seed 3 --record "$tmp/a.jsonl" >/dev/null || fail "record"
out=$("$vrcm" replay "$tmp/a.jsonl"); rc=$?
[ $rc -eq 0 ] || fail "replay of an unchanged log exited $rc: $out"
grep -q "^identical: " <<<"$out" || fail "no 'identical' line: $out"

# Change one recorded rotation command (the third rotation) and note its event index.
ev=$(python3 - "$tmp/a.jsonl" "$tmp/b.jsonl" <<'PY'
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
rot = [l for l in lines if l["type"] == "decision" and l["request"]["kind"] == "rotate"][2]
rot["request"]["d_beta_deg"] += 0.01
with open(sys.argv[2], "w") as f:
    for l in lines: f.write(json.dumps(l) + "\n")
print(rot["seq"], rot["phase"])
PY
) || fail "editing the log"
read -r seq phase <<<"$ev"
out=$("$vrcm" replay "$tmp/b.jsonl"); rc=$?
[ $rc -eq 1 ] || fail "a changed log exited $rc: $out"
grep -q "first divergence at event $seq (decision [0-9]*, phase $phase" <<<"$out" || fail "divergence not at event $seq: $out"
grep -q "^  expected  rotate" <<<"$out" && grep -q "^  actual    rotate" <<<"$out" || fail "commands not printed: $out"
json=$("$vrcm" replay "$tmp/b.jsonl" --json); rc=$?
[ $rc -eq 1 ] || fail "--json on a changed log exited $rc"
python3 -c "import json,sys; o=json.loads(sys.argv[1]); d=o['divergence']; assert d['event']==$seq and d['field']=='d_beta_deg' and not o['identical'], o" "$json" || fail "JSON divergence: $json"

# Truncated in the middle of a line: replayed up to the cut, said so.
python3 - "$tmp/a.jsonl" "$tmp/c.jsonl" <<'PY'
import sys
# Cut inside the line that holds the middle byte (never on a line boundary, whose position
# varies with the timestamps' lengths): the complete lines before it, then half of it.
t = open(sys.argv[1]).read()
start = t.rfind("\n", 0, len(t) // 2) + 1
end = t.index("\n", start)
assert end - start > 2, "the middle line is too short to cut inside"
open(sys.argv[2], "w").write(t[: start + (end - start) // 2])
PY
out=$("$vrcm" replay "$tmp/c.jsonl"); rc=$?
[ $rc -eq 0 ] || fail "a truncated log exited $rc: $out"
grep -q "the log ends early" <<<"$out" || fail "truncation not noted: $out"
# Cut between two lines (every line whole, the result event missing): also said so.
head -n 20 "$tmp/a.jsonl" >"$tmp/c2.jsonl"
out=$("$vrcm" replay "$tmp/c2.jsonl"); rc=$?
[ $rc -eq 0 ] || fail "a log cut between lines exited $rc: $out"
grep -q "the log ends early (no result event after line 20" <<<"$out" || fail "cut between lines not noted: $out"

# Bad input: a newer major version, a what-if key that does not exist, a missing file.
sed '1s/"version":"1\.[0-9]*"/"version":"2.0"/' "$tmp/a.jsonl" >"$tmp/d.jsonl"
for args in "$tmp/d.jsonl" "$tmp/a.jsonl --what-if strategie=fixed" "$tmp/none.jsonl"; do
  out=$("$vrcm" replay $args 2>"$tmp/err"); rc=$?
  [ $rc -eq 2 ] || fail "'$args' exited $rc"
  [ -z "$out" ] || fail "'$args' wrote to stdout: $out"
  [ "$(wc -l <"$tmp/err")" -eq 1 ] || fail "'$args': not one message: $(cat "$tmp/err")"
done
grep -q "newer than this vrcm reads" <(("$vrcm" replay "$tmp/d.jsonl") 2>&1) || fail "newer version message"

# What-if: the recorded settings re-run equal the recorded result; the change is applied.
json=$("$vrcm" replay "$tmp/a.jsonl" --what-if strategy=fixed --json); rc=$?
[ $rc -eq 0 ] || [ $rc -eq 1 ] || fail "what-if exited $rc"
python3 - "$json" <<'PY' || fail "what-if JSON: $json"
import json, sys
o = json.loads(sys.argv[1])
rec, again, new = o["recorded"], o["rerun"], o["what_if"]
# (to 1e-9: the scenario is recorded as its file writes it, 12 significant digits)
assert again["steps"] == rec["steps"] and again["status"] == rec["status"], (rec, again)
assert all(abs(again["final"][k] - rec["final"][k]) <= 1e-9 * (1 + abs(rec["final"][k])) for k in rec["final"]), (rec, again)
assert rec["strategy"] == "jacobian" and new["strategy"] == "fixed", (rec["strategy"], new["strategy"])
assert new["steps"] != rec["steps"], new
PY
echo ok
