#!/usr/bin/env bash
# vrcm run --plan with an image plan: phantom -> register -> run converges as a tracker-plan run
# does and reports the image figures ("image" in the JSON, lines in the text); the true
# registration has no registration error and ends at the lesion as close as at the target; a
# registration turned by 5 degrees moves the true tip off the lesion by what its error says;
# --phantom DIR is the world's phantom; a plan file in the tracker frame runs as the scenario's
# plan; the refusals exit 2 with one line on stderr, nothing on stdout and no file.
. "$(dirname "$0")/lib.bash"

D="$tmp/p"
"$vrcm" phantom --out "$D" --spacing 2,2,3 --json > "$tmp/p.json" || fail "phantom exited $?"
"$vrcm" register --image-fiducials "$D/fiducials.mrk.json" --tracker-fiducials "$D/tracker-fiducials.mrk.json" \
  --out "$D/reg.tfm" > /dev/null || fail "register exited $?"

"$vrcm" run --scenario default --json > "$tmp/tracker.json" || fail "tracker-plan run exited $?"
"$vrcm" run --scenario default --plan "$D/plan.mrk.json" --registration "$D/reg.tfm" --json > "$tmp/img.json" \
  || fail "image-plan run exited $? ($(cat "$tmp/img.json"))"
"$vrcm" run --scenario default --plan "$D/plan.mrk.json" --registration "$D/ImageToTracker.tfm" --json \
  > "$tmp/true.json" || fail "true-registration run exited $?"

python3 - "$tmp/img.json" "$tmp/true.json" "$tmp/tracker.json" "$tmp/p.json" <<'PY' || fail "image-plan results"
import json, sys
img, true, trk, p = (json.load(open(f)) for f in sys.argv[1:5])
dist = lambda a, b: sum((x - y) ** 2 for x, y in zip(a, b)) ** 0.5
for r in (img, true):
    assert r['status'] == 'ok' and r['converged'], r
    i = r['image']
    assert dist(i['plan_ras_mm']['entry'], p['plan']['entry_ras_mm']) < 1e-9, i
    assert dist(i['plan_ras_mm']['target'], p['plan']['target_ras_mm']) < 1e-9, i
    assert len(i['registration']['matrix']) == 4 and i['registration']['file'].endswith('.tfm')
    assert i['phantom']['source'] == 'scenario', i
    assert dist(i['phantom']['lesion_centre_ras_mm'], p['lesion']['centre_ras_mm']) < 1e-9
    # The figures are the truth's: the true tip's distance from the true lesion centre.
    assert abs(dist(i['true_final_tip_ras_mm'], p['lesion']['centre_ras_mm']) - i['distance_to_lesion_mm']) < 1e-6, i
    # Lesion, planned target (through the registration) and tip: the triangle inequality.
    d, t, e = i['distance_to_lesion_mm'], r['final']['target_displacement_mm'], i['target_registration_error_mm']
    assert abs(d - t) <= e + 1e-6 and d <= t + e + 1e-6, (d, t, e)
    # The station's belief is the measured tip: within a few tracker errors of the truth.
    assert dist(i['final_tip_ras_mm'], i['true_final_tip_ras_mm']) < 5.0, i
    assert i['phantom']['inside_lesion'] == (i['distance_to_lesion_mm'] <= i['phantom']['lesion_radius_mm']), i
# As accurate as a run on the tracker plan (same world, same seed; the plan differs by the TRE).
assert img['final']['target_displacement_mm'] < max(2.0, 2 * trk['final']['target_displacement_mm']), (img, trk)
assert 0 < img['image']['target_registration_error_mm'] < 1.5, img['image']
assert img['image']['distance_to_lesion_mm'] < 3.0, img['image']
# The true registration: no registration error, and the lesion is the planned target.
ti = true['image']
assert ti['target_registration_error_mm'] < 1e-6, ti
assert abs(ti['distance_to_lesion_mm'] - true['final']['target_displacement_mm']) < 1e-6, (ti, true['final'])
# The contract's fields are all still there, in order, before "image".
assert list(img.keys())[:len(trk.keys())] == list(trk.keys()), (list(img.keys()), list(trk.keys()))
assert list(img.keys())[-1] == 'image'
PY

# ImageToTracker turned by 5 degrees about the image's R axis through the planned entry: the
# target (D mm deep) moves by 2 D sin(2.5 deg); the needle follows it, away from the lesion.
python3 - "$D/ImageToTracker.tfm" "$tmp/turned.tfm" "$tmp/p.json" <<'PY' || fail "making the turned registration"
import json, math, sys
lines = open(sys.argv[1]).read().splitlines()
p = json.load(open(sys.argv[3]))
par = [float(x) for x in next(l for l in lines if l.startswith('Parameters:')).split()[1:]]
fix = [float(x) for x in next(l for l in lines if l.startswith('FixedParameters:')).split()[1:]]
assert fix == [0.0, 0.0, 0.0], fix
M = [par[0:3] + [par[9]], par[3:6] + [par[10]], par[6:9] + [par[11]], [0, 0, 0, 1]]
mul = lambda A, B: [[sum(A[i][k] * B[k][j] for k in range(4)) for j in range(4)] for i in range(4)]
a = math.radians(5.0)
c = p['plan']['entry_ras_mm']
R = [[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]]
# inverse of x -> R (x - c) + c is x -> R^T (x - c) + c
Rt = [[R[j][i] for j in range(3)] for i in range(3)]
t = [c[i] - sum(Rt[i][k] * c[k] for k in range(3)) for i in range(3)]
inv = [Rt[i] + [t[i]] for i in range(3)] + [[0, 0, 0, 1]]
F = [[-1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
N = mul(mul(mul(F, inv), F), M)   # file = F inverse(T Rc) F = (F Rc^-1 F) file
out = [l for l in lines if l.startswith('#') or l.startswith('Transform:')]
out.insert(len(out), 'Parameters: ' + ' '.join(repr(N[i][j]) for i in range(3) for j in range(3)) + ' ' +
           ' '.join(repr(N[i][3]) for i in range(3)))
out.append('FixedParameters: 0 0 0')
open(sys.argv[2], 'w').write('\n'.join(out) + '\n')
PY
"$vrcm" run --scenario default --plan "$D/plan.mrk.json" --registration "$tmp/turned.tfm" --json > "$tmp/turned.json"
rc=$?
[ $rc -le 1 ] || fail "turned-registration run exited $rc"
python3 - "$tmp/turned.json" "$tmp/p.json" "$tmp/true.json" <<'PY' || fail "turned registration: $(cat "$tmp/turned.json")"
import json, math, sys
r, p, true = (json.load(open(f)) for f in sys.argv[1:4])
dist = lambda a, b: sum((x - y) ** 2 for x, y in zip(a, b)) ** 0.5
depth = dist(p['plan']['entry_ras_mm'], p['plan']['target_ras_mm'])
i = r['image']
want = 2 * depth * math.sin(math.radians(2.5))
assert abs(i['target_registration_error_mm'] - want) < 1e-6, (i['target_registration_error_mm'], want)
if r['status'] == 'ok':
    t = r['final']['target_displacement_mm']
    assert abs(i['distance_to_lesion_mm'] - i['target_registration_error_mm']) <= t + 1e-6, (i, t)
    assert i['distance_to_lesion_mm'] > true['image']['distance_to_lesion_mm'] + 3.0, i
    assert i['phantom']['inside_lesion'] == (i['distance_to_lesion_mm'] <= i['phantom']['lesion_radius_mm']), i
PY

# The human text prints the image figures.
out=$("$vrcm" run --scenario default --plan "$D/plan.mrk.json" --registration "$D/reg.tfm") || fail "text run exited $?"
grep -q "^image .*RAS" <<<"$out" || fail "text: no image line: $out"
grep -q "from the lesion centre" <<<"$out" || fail "text: no lesion distance: $out"

# --phantom DIR: the same phantom gives the same figures; another scenario's phantom is elsewhere.
"$vrcm" run --scenario default --plan "$D/plan.mrk.json" --registration "$D/reg.tfm" --phantom "$D" --json \
  > "$tmp/ph.json" || fail "--phantom run exited $?"
"$vrcm" phantom --out "$tmp/q" --scenario table1-set1 --spacing 3,3,3 > /dev/null || fail "phantom table1-set1"
"$vrcm" run --scenario default --plan "$D/plan.mrk.json" --registration "$D/reg.tfm" --phantom "$tmp/q" --json \
  > "$tmp/other.json" || fail "--phantom other exited $?"
python3 - "$tmp/ph.json" "$tmp/img.json" "$tmp/other.json" "$D" <<'PY' || fail "--phantom results"
import json, sys
ph, img, other = (json.load(open(f)) for f in sys.argv[1:4])
a, b = ph['image'], img['image']
assert a['phantom']['source'] == sys.argv[4], a['phantom']
for k in ('distance_to_lesion_mm', 'target_registration_error_mm'):
    assert abs(a[k] - b[k]) < 1e-9, (k, a[k], b[k])
assert other['image']['target_registration_error_mm'] > 5.0, other['image']
PY

# A plan file in the tracker frame is the run's plan: the scenario's plan as a file runs the same.
python3 - "$tmp/p.json" "$tmp/plain.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
json.dump({'entry_mm': p['plan']['entry_mm'], 'target_mm': p['plan']['target_mm']}, open(sys.argv[2], 'w'))
PY
"$vrcm" run --scenario default --plan "$tmp/plain.json" --json > "$tmp/plain_run.json" || fail "plain plan exited $?"
python3 - "$tmp/plain_run.json" "$tmp/tracker.json" <<'PY' || fail "plain plan differs"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert 'image' not in a
a.pop('compute_time_ms'); b.pop('compute_time_ms')
# The same run; the plan's numbers went through phantom.json's text (last digits).
def same(x, y, path):
    if isinstance(x, dict):
        assert x.keys() == y.keys(), path
        for k in x: same(x[k], y[k], path + '.' + k)
    elif isinstance(x, float) or isinstance(y, float):
        assert abs(x - y) < 1e-6, (path, x, y)
    else:
        assert x == y, (path, x, y)
same(a, b, '')
PY

after_bad() {  # nothing of a refused command may exist
  [ -e "$tmp/rec.json" ] && fail "'$*' wrote the session log"
  return 0
}
rec=(--record "$tmp/rec.json" --json)
expect_bad "give --registration" run --scenario default --plan "$D/plan.mrk.json" "${rec[@]}"
expect_bad "leave --registration out" run --scenario default --plan "$tmp/plain.json" --registration "$D/reg.tfm" "${rec[@]}"
expect_bad "--registration maps an image plan" run --scenario default --registration "$D/reg.tfm" "${rec[@]}"
expect_bad "--phantom" run --scenario default --phantom "$D" "${rec[@]}"
expect_bad "--phantom" run --scenario default --plan "$tmp/plain.json" --phantom "$D" "${rec[@]}"
expect_bad "nope.tfm" run --scenario default --plan "$D/plan.mrk.json" --registration "$tmp/nope.tfm" "${rec[@]}"
expect_bad "nope.mrk.json" run --scenario default --plan "$tmp/nope.mrk.json" --registration "$D/reg.tfm" "${rec[@]}"
expect_bad "phantom.json" run --scenario default --plan "$D/plan.mrk.json" --registration "$D/reg.tfm" \
  --phantom "$tmp" "${rec[@]}"
# A markups file that holds no plan, a registration that is not a rotation.
expect_bad "entry" run --scenario default --plan "$D/fiducials.mrk.json" --registration "$D/reg.tfm" "${rec[@]}"
sed 's/^Parameters: \([^ ]*\)/Parameters: 2/' "$D/reg.tfm" > "$tmp/scaled.tfm"
expect_bad "scaled.tfm" run --scenario default --plan "$D/plan.mrk.json" --registration "$tmp/scaled.tfm" "${rec[@]}"
echo "ok"
