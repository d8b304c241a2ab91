#!/usr/bin/env bash
# vrcm export-sequence LOG: the tracker stream as a PLUS sequence metafile (MetaIO header with no
# pixels, one frame per recorded tracker sample: Seq_FrameNNNN_NeedleToTrackerTransform, its
# TransformStatus and Timestamp), the step trace and the result as CSV; bad input writes nothing.
. "$(dirname "$0")/lib.bash"
command -v python3 >/dev/null || fail "python3 is needed to check the files"

"$vrcm" run --scenario table1-set1 --seed 5 --record "$tmp/a.jsonl" >/dev/null || fail "record"
out=$("$vrcm" export-sequence "$tmp/a.jsonl" -o "$tmp/a.igs.mha" --steps-csv "$tmp/steps.csv" \
      --result-csv "$tmp/result.csv" --json); rc=$?
[ $rc -eq 0 ] || fail "export exited $rc: $out"
python3 - "$tmp" "$out" <<'PY' || fail "sequence file content"
import json, re, sys
d, o = sys.argv[1], json.loads(sys.argv[2])
samples = [json.loads(l) for l in open(d + "/a.jsonl") if '"type":"sample"' in l]
steps = [l for l in open(d + "/a.jsonl") if '"type":"step"' in l]
lines = open(d + "/a.igs.mha").read().splitlines()
fields = dict(l.split(" = ", 1) for l in lines)
assert lines[0] == "ObjectType = Image" and lines[-1] == "ElementDataFile = LOCAL", (lines[0], lines[-1])
assert fields["NDims"] == "3" and fields["Kinds"] == "domain domain list"
assert fields["DimSize"] == "0 0 %d" % len(samples), (fields["DimSize"], len(samples))
assert o["sequence"]["frames"] == len(samples)
for i, s in enumerate(samples):
    p = "Seq_Frame%04d_" % i
    m = [float(v) for v in fields[p + "NeedleToTrackerTransform"].split()]
    assert len(m) == 16 and m[12:] == [0, 0, 0, 1], m
    assert fields[p + "NeedleToTrackerTransformStatus"] == s["status"]
    assert abs(float(fields[p + "Timestamp"]) - s["t"]) < 1e-9
    if s["status"] == "OK":
        assert all(abs(m[4 * r + 3] - s["pose"][r]) < 1e-5 for r in range(3)), (m, s["pose"])
    assert p + "NeedleTipToTrackerTransform" in fields
assert "Seq_Frame%04d_Timestamp" % len(samples) not in fields
csv = open(d + "/steps.csv").read().splitlines()
assert len(csv) == 1 + len(steps), (len(csv), len(steps))
res = open(d + "/result.csv").read().splitlines()
assert len(res) == 2 and "status" in res[0], res
PY

# Bad input: an output that is not .mha, an output folder that does not exist; nothing written.
for args in "-o $tmp/b.txt" "-o $tmp/no/such/dir/b.mha --steps-csv $tmp/b.csv"; do
  out=$("$vrcm" export-sequence "$tmp/a.jsonl" $args 2>"$tmp/err"); rc=$?
  [ $rc -eq 2 ] || fail "'$args' exited $rc"
  [ -z "$out" ] || fail "'$args' wrote to stdout"
done
[ -e "$tmp/b.txt" ] || [ -e "$tmp/b.csv" ] && fail "bad input left a file"
out=$("$vrcm" export-sequence "$tmp/a.jsonl" 2>"$tmp/err"); rc=$?
[ $rc -eq 2 ] || fail "no output exited $rc"
echo ok
