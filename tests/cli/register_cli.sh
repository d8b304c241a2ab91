#!/usr/bin/env bash
# vrcm register: on the phantom's fiducials and their simulated touches it recovers the true
# ImageToTracker (FRE and TRE small), writes a .tfm in Slicer's form, prints one JSON object with
# --json; a swapped pair is warned about; --max-fre exits 1 without a file; bad input exits 2
# with one message on stderr, nothing on stdout and no file.
. "$(dirname "$0")/lib.bash"

"$vrcm" phantom --out "$tmp/p" --spacing 2,2,3 --json > "$tmp/p.json" || fail "phantom exited $?"
target=$(python3 -c "import json,sys; print(','.join(repr(x) for x in json.load(open(sys.argv[1]))['plan']['target_ras_mm']))" "$tmp/p.json")
F="$tmp/p/fiducials.mrk.json"; G="$tmp/p/tracker-fiducials.mrk.json"

"$vrcm" register --image-fiducials "$F" --tracker-fiducials "$G" --out "$tmp/T.tfm" --target "$target" --json \
  > "$tmp/r.json" || fail "register exited $?"
python3 - "$tmp/r.json" "$tmp/p.json" <<'PY' || fail "register result: $(cat "$tmp/r.json")"
import json, sys
r = json.load(open(sys.argv[1])); p = json.load(open(sys.argv[2]))
assert r['status'] == 'ok' and r['pairing'] == 'label', r
assert r['points'] == len(p['fiducials'])
assert 0 < r['fre_mm'] < 1.0, r['fre_mm']
assert len(r['fiducials']) == r['points'] and all(f['residual_mm'] >= 0 for f in r['fiducials'])
assert 0 < r['tre']['expected_mm'] < 1.0, r['tre']
# The registered target lands within a millimetre or so of the scenario's target.
d = sum((a - b) ** 2 for a, b in zip(r['tre']['target_tracker_mm'], p['plan']['target_mm'])) ** 0.5
assert d < 1.5, d
assert r['warnings'] == [], r['warnings']
assert r['output'].endswith('T.tfm')
PY
head -1 "$tmp/T.tfm" | grep -q "^#Insight Transform File V1.0$" || fail "tfm header"
grep -q "^Transform: AffineTransform_double_3_3$" "$tmp/T.tfm" || fail "tfm class"

out=$("$vrcm" register --image-fiducials "$F" --tracker-fiducials "$G") || fail "text mode exited $?"
grep -q "FRE .* mm RMS" <<<"$out" || fail "text mode: $out"

# A swapped pair is named.
python3 - "$G" "$tmp/swapped.mrk.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); cps = d['markups'][0]['controlPoints']
cps[1]['position'], cps[4]['position'] = cps[4]['position'], cps[1]['position']
json.dump(d, open(sys.argv[2], 'w'), indent=4)
PY
"$vrcm" register --image-fiducials "$F" --tracker-fiducials "$tmp/swapped.mrk.json" --json > "$tmp/s.json" \
  || fail "swapped exited $?"
python3 -c "
import json,sys; r=json.load(open(sys.argv[1]))
w=[x for x in r['warnings'] if x['code']=='swapped-pair']
assert w and \"'F-2' and 'F-5'\" in w[0]['message'], r['warnings']" "$tmp/s.json" || fail "no swapped-pair warning: $(cat "$tmp/s.json")"

# Above --max-fre: reported, exit 1, nothing written.
"$vrcm" register --image-fiducials "$F" --tracker-fiducials "$G" --out "$tmp/U.tfm" --max-fre 0.001 --json \
  > "$tmp/m.json"; rc=$?
[ $rc -eq 1 ] || fail "--max-fre exited $rc, expected 1"
python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['status']=='fre-too-high' and r['output'] is None" \
  "$tmp/m.json" || fail "max-fre json: $(cat "$tmp/m.json")"
[ -e "$tmp/U.tfm" ] && fail "a file was written above --max-fre"
expect_bad "--image-fiducials is required" register --tracker-fiducials "$G"
expect_bad "nope.mrk.json" register --image-fiducials "$tmp/nope.mrk.json" --tracker-fiducials "$G" --out "$tmp/V.tfm"
expect_bad "--target" register --image-fiducials "$F" --tracker-fiducials "$G" --target 1,2
echo '{"markups": []}' > "$tmp/noschema.json"
expect_bad "@schema" register --image-fiducials "$tmp/noschema.json" --tracker-fiducials "$G" --out "$tmp/V.tfm"
python3 - "$F" "$tmp/two.mrk.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); d['markups'][0]['controlPoints'] = d['markups'][0]['controlPoints'][:2]
json.dump(d, open(sys.argv[2], 'w'))
PY
expect_bad "needs 3" register --image-fiducials "$tmp/two.mrk.json" --tracker-fiducials "$tmp/two.mrk.json" --out "$tmp/V.tfm"
[ -e "$tmp/V.tfm" ] && fail "a file was written on bad input"
echo "register_cli: ok"
