#!/usr/bin/env bash
# vrcm register --digitise: the simulated person touches each image fiducial's bead through the
# scenario's simulated tracker; the touched list is written (--tracker-fiducials-out), the
# registration made from it drives a run to the lesion (phantom -> digitise -> register -> run);
# a noise-free tracker with the true tip recovers the placement; the same seed gives the same
# bytes; bad input exits 2 with one message, nothing on stdout and no file.
. "$(dirname "$0")/lib.bash"

D="$tmp/p"
"$vrcm" phantom --out "$D" --spacing 3,3,3 --json > "$tmp/p.json" || fail "phantom exited $?"
target=$(python3 -c "import json,sys; print(','.join(repr(x) for x in json.load(open(sys.argv[1]))['plan']['target_ras_mm']))" "$tmp/p.json")

"$vrcm" register --digitise --image-fiducials "$D/fiducials.mrk.json" --tracker-fiducials-out "$tmp/G.mrk.json" \
  --out "$tmp/reg.tfm" --target "$target" --json > "$tmp/r.json" || fail "register --digitise exited $?"
python3 - "$tmp/r.json" "$tmp/p.json" "$tmp/G.mrk.json" <<'PY' || fail "digitised: $(cat "$tmp/r.json")"
import json, sys
r, p, g = (json.load(open(f)) for f in sys.argv[1:4])
dist = lambda a, b: sum((x - y) ** 2 for x, y in zip(a, b)) ** 0.5
d = r['digitised']
assert r['status'] == 'ok' and r['pairing'] == 'label', r
assert d['scenario'] == 'default' and d['phantom'] == 'scenario' and d['calibration'] == 'simulate', d
assert len(d['points']) == len(p['fiducials']) == r['points'], d
for pt, f in zip(d['points'], p['fiducials']):
    assert pt['label'] == f['label'] and dist(pt['true_mm'], f['tracker_mm']) < 1e-9, (pt, f)
    # fob-2004 (2.54 mm RMS) over 60 samples, a 0.5 mm touch error and the pivot's tip error.
    assert 0 < pt['error_mm'] < 4.0 and pt['samples_used'] > 50 and pt['attempts'] >= 1, pt
cps = g['markups'][0]['controlPoints']
assert g['markups'][0]['coordinateSystem'] == 'RAS'
assert [c['label'] for c in cps] == [f['label'] for f in p['fiducials']]
for c, pt in zip(cps, d['points']):
    assert dist(c['position'], pt['tracker_mm']) < 1e-6, (c, pt)
assert r['fre_mm'] < 3.0 and d['output'].endswith('G.mrk.json'), r
PY
[ -s "$tmp/reg.tfm" ] || fail "no registration written"
"$vrcm" run --scenario default --plan "$D/plan.mrk.json" --registration "$tmp/reg.tfm" --json > "$tmp/run.json" \
  || fail "run on the digitised registration exited $?"
python3 -c "
import json,sys; r=json.load(open(sys.argv[1])); i=r['image']
assert r['converged'] and i['distance_to_lesion_mm'] < 5.0 and i['target_registration_error_mm'] < 4.0, i" "$tmp/run.json" \
  || fail "run: $(cat "$tmp/run.json")"

# The same seed writes the same list; another seed another one.
"$vrcm" register --digitise --image-fiducials "$D/fiducials.mrk.json" --tracker-fiducials-out "$tmp/G2.mrk.json" \
  > /dev/null || fail "again exited $?"
cmp -s "$tmp/G.mrk.json" "$tmp/G2.mrk.json" || fail "the same seed gave another list"
"$vrcm" register --digitise --seed 9 --image-fiducials "$D/fiducials.mrk.json" --tracker-fiducials-out "$tmp/G3.mrk.json" \
  > /dev/null || fail "seed 9 exited $?"
cmp -s "$tmp/G.mrk.json" "$tmp/G3.mrk.json" && fail "another seed gave the same list"

# A noise-free tracker, the true tip and no touch error: the true placement (up to the tremor).
"$vrcm" scenario export default | python3 -c "
import json,sys; s=json.load(sys.stdin); s['tracker']={'preset': 'ideal'}; json.dump(s, sys.stdout)" > "$tmp/ideal.json"
"$vrcm" register --digitise --scenario "$tmp/ideal.json" --calibration ideal --touch-error 0 \
  --image-fiducials "$D/fiducials.mrk.json" --out "$tmp/ideal.tfm" --json > "$tmp/i.json" || fail "ideal exited $?"
python3 -c "
import json,sys; r=json.load(open(sys.argv[1]))
assert r['fre_mm'] < 0.05 and all(p['error_mm'] < 0.05 for p in r['digitised']['points']), r" "$tmp/i.json" \
  || fail "ideal digitising: $(cat "$tmp/i.json")"
"$vrcm" run --scenario default --plan "$D/plan.mrk.json" --registration "$tmp/ideal.tfm" --json > "$tmp/irun.json" \
  || fail "ideal run exited $?"
python3 -c "
import json,sys; i=json.load(open(sys.argv[1]))['image']
assert i['target_registration_error_mm'] < 0.05, i" "$tmp/irun.json" || fail "ideal run: $(cat "$tmp/irun.json")"

# Text mode names each touch.
out=$("$vrcm" register --digitise --image-fiducials "$D/fiducials.mrk.json") || fail "text exited $?"
grep -q "^Digitised 7 fiducials" <<<"$out" || fail "text: $out"
grep -q "F-1 .* mm from the bead" <<<"$out" || fail "text: $out"

after_bad() {  # nothing of a refused command may exist
  [ -e "$tmp/bad.tfm" ] && fail "'$*' wrote the registration"
  [ -e "$tmp/bad.mrk.json" ] && fail "'$*' wrote the tracker list"
  return 0
}
F="$D/fiducials.mrk.json"
outs=(--out "$tmp/bad.tfm" --tracker-fiducials-out "$tmp/bad.mrk.json")
expect_bad "leave --tracker-fiducials out" register --digitise --image-fiducials "$F" \
  --tracker-fiducials "$tmp/G.mrk.json" "${outs[@]}"
expect_bad "--tracker-fiducials is required" register --image-fiducials "$F" --out "$tmp/bad.tfm"
expect_bad "--scenario goes with --digitise" register --image-fiducials "$F" --tracker-fiducials "$tmp/G.mrk.json" \
  --scenario default --out "$tmp/bad.tfm"
expect_bad "--calibration" register --digitise --image-fiducials "$F" --calibration perfect "${outs[@]}"
expect_bad "nope" register --digitise --image-fiducials "$F" --scenario nope "${outs[@]}"
expect_bad "phantom.json" register --digitise --image-fiducials "$F" --phantom "$tmp" "${outs[@]}"
python3 - "$F" "$tmp/moved.mrk.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); d['markups'][0]['controlPoints'][2]['position'][0] += 20
json.dump(d, open(sys.argv[2], 'w'))
PY
expect_bad "F-3" register --digitise --image-fiducials "$tmp/moved.mrk.json" "${outs[@]}"
echo "register_digitise: ok"
