#!/usr/bin/env bash
# vrcm phantom: writes every file (NRRD, NIfTI, a DICOM series, markups, ImageToTracker, the
# manifest), one JSON object with --json, the same bytes for the same inputs and other bytes for
# another seed, an oblique grid when asked; bad input exits 2 with one message on stderr,
# nothing on stdout and no folder.
. "$(dirname "$0")/lib.bash"

json_get() {  # $1 = file, $2 = python expression on d
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print($2)" "$1"
}

# The default phantom (default scenario, default grid).
"$vrcm" phantom --out "$tmp/p" --json > "$tmp/p.json" || fail "phantom exited $?"
python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$tmp/p.json" || fail "stdout is not one JSON object"
for f in phantom.nrrd phantom.nii.gz fiducials.mrk.json plan.mrk.json tracker-fiducials.mrk.json \
         ImageToTracker.tfm phantom.json dicom/IM0001.dcm; do
  [ -s "$tmp/p/$f" ] || fail "missing $f"
done
slices=$(json_get "$tmp/p.json" "d['grid']['size'][2]")
[ "$(ls "$tmp/p/dicom" | wc -l)" -eq "$slices" ] || fail "dicom holds $(ls "$tmp/p/dicom" | wc -l) files, expected $slices"
[ "$(json_get "$tmp/p.json" "len(d['fiducials'])")" -ge 6 ] || fail "fewer than 6 fiducials"
[ "$(json_get "$tmp/p.json" "d['scenario']")" = default ] || fail "scenario"
# The plan in the tracker frame is the scenario's.
"$vrcm" scenario export default > "$tmp/default.json"
python3 - "$tmp/p.json" "$tmp/default.json" <<'PY' || fail "plan does not map onto the scenario"
import json, sys
p = json.load(open(sys.argv[1])); s = json.load(open(sys.argv[2]))
for a, b in ((p['plan']['entry_mm'], s['plan']['entry_mm']), (p['plan']['target_mm'], s['plan']['target_mm'])):
    assert max(abs(x - y) for x, y in zip(a, b)) < 1e-6, (a, b)
PY
head -1 "$tmp/p/ImageToTracker.tfm" | grep -q "^#Insight Transform File V1.0$" || fail "tfm header"
grep -q '"@schema": "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/Schema/markups-schema-v1.0.3.json#"' \
  "$tmp/p/fiducials.mrk.json" || fail "markups schema"

# Deterministic: the same inputs, the same bytes; another seed, another volume.
"$vrcm" phantom --out "$tmp/q" --spacing 2,2,3 --seed 5 > "$tmp/q.txt" || fail "phantom q exited $?"
grep -q "written to $tmp/q" "$tmp/q.txt" || fail "text summary: $(cat "$tmp/q.txt")"
"$vrcm" phantom --out "$tmp/r" --spacing 2,2,3 --seed 5 > /dev/null || fail "phantom r exited $?"
diff -r "$tmp/q" "$tmp/r" > /dev/null || fail "same inputs wrote different files"
"$vrcm" phantom --out "$tmp/s" --spacing 2,2,3 --seed 6 > /dev/null || fail "phantom s exited $?"
cmp -s "$tmp/q/phantom.nrrd" "$tmp/s/phantom.nrrd" && fail "another seed wrote the same volume"
# Rewriting a phantom folder replaces it.
"$vrcm" phantom --out "$tmp/q" --spacing 2,2,3 --seed 5 > /dev/null || fail "rewrite exited $?"
diff -r "$tmp/q" "$tmp/r" > /dev/null || fail "rewrite differs"

# Oblique on request.
"$vrcm" phantom --out "$tmp/o" --scenario table1-set3 --oblique 20 --spacing 2,2,3 --json > "$tmp/o.json" \
  || fail "oblique exited $?"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['grid']['obliquity_deg'] > 10, d['grid']" \
  "$tmp/o.json" || fail "not oblique"
expect_bad "--out is required" phantom
expect_bad "--oblique" phantom --out "$tmp/bad1" --oblique 90
expect_bad "--spacing" phantom --out "$tmp/bad2" --spacing 1,2
expect_bad "0.2-5 mm" phantom --out "$tmp/bad3" --spacing 1,1,9
expect_bad "nope" phantom --out "$tmp/bad4" --scenario nope
expect_bad "--noise" phantom --out "$tmp/bad5" --noise -1
for b in bad1 bad2 bad3 bad4 bad5; do [ -e "$tmp/$b" ] && fail "$b was created"; done
mkdir "$tmp/mine" && echo keep > "$tmp/mine/notes.txt"
expect_bad "not a vrcm phantom" phantom --out "$tmp/mine" --spacing 2,2,3
[ "$(cat "$tmp/mine/notes.txt")" = keep ] || fail "a foreign folder was touched"
ls -a "$tmp" | grep -q partial && fail "a partial folder was left behind"
echo "phantom_cli: ok"
