#!/usr/bin/env bash
# vrcm run: with --json stdout is exactly one JSON object with the contract's fields in the
# contract's order; metrics come from ground truth; exit 0 ok / 1 stopped; same seed, same run.
. "$(dirname "$0")/lib.bash"
command -v python3 >/dev/null || fail "python3 is needed to check the JSON"

check() {  # $1 = JSON text, $2 = expected workflow, $3 = expected strategy
  python3 - "$2" "$3" <<PY || fail "contract check failed for: $1"
import json, sys
o = json.loads('''$1''')
assert list(o.keys()) == ["scenario","workflow","strategy","status","converged","initial","steps","final","sim_time_s","compute_time_ms","safety"], list(o.keys())
sf = o["safety"]
assert list(sf.keys()) == ["bound_mm","max_excursion_mm","max_estimated_excursion_mm","max_excursion_from_rest_mm"], sf
for v in sf.values(): assert isinstance(v, (int, float)) and v >= 0, sf
if sys.argv[1] == "align-move": assert sf["max_excursion_mm"] == 0 and sf["max_estimated_excursion_mm"] == 0 and sf["max_excursion_from_rest_mm"] == 0, sf
assert list(o["initial"].keys()) == ["angle_error_deg","target_displacement_mm"]
assert list(o["steps"].keys()) == ["rotation","translation","insertion"]
assert list(o["final"].keys()) == ["angle_error_deg","entry_error_mm","target_displacement_mm"]
assert o["workflow"] == sys.argv[1] and o["strategy"] == sys.argv[2], (o["workflow"], o["strategy"])
assert isinstance(o["converged"], bool)
for k in ("rotation","translation","insertion"): assert isinstance(o["steps"][k], int) and o["steps"][k] >= 0
for v in list(o["initial"].values()) + list(o["final"].values()) + [o["sim_time_s"], o["compute_time_ms"]]:
    assert isinstance(v, (int, float)) and v >= 0, v
PY
}
field() { python3 -c "import json,sys; o=json.load(sys.stdin); print(eval('o' + sys.argv[1]))" "$1"; }

# Every workflow x strategy on table1-set1 (ideal calibration keeps it fast).
for w in align-move virtual-rcm hybrid; do
  for s in fixed adaptive jacobian; do
    out=$("$vrcm" run --scenario table1-set1 --workflow $w --strategy $s --calibration ideal --seed 2 --json); rc=$?
    [ $(wc -l <<<"$out") -eq 1 ] || fail "$w/$s: stdout is not one line: $out"
    check "$out" $w $s
    st=$(field '["status"]' <<<"$out")
    [ "$st" = ok ] || fail "$w/$s: status $st"
    [ $rc -eq 0 ] || fail "$w/$s: exit $rc for status ok"
    # The scenario's design: 15.6 deg initial deviation, 21.2 mm initial target displacement.
    python3 -c "import json,sys; o=json.load(sys.stdin); i=o['initial']; assert abs(i['angle_error_deg']-15.6)<0.05 and abs(i['target_displacement_mm']-21.2)<0.1, i" <<<"$out" || fail "$w/$s initial: $out"
    if [ $w = align-move ]; then
      [ "$(field '["steps"]["translation"]' <<<"$out")" = 1 ] || fail "align-move must make exactly one Cartesian move: $out"
    fi
    [ "$(field '["steps"]["insertion"]' <<<"$out")" -ge 1 ] || fail "$w/$s: no insertion: $out"
  done
done

# Defaults: hybrid + jacobian + simulated calibrations.
out=$("$vrcm" run --scenario default --json) || fail "default run exited $?"
check "$out" hybrid jacobian
python3 -c "import json,sys; o=json.load(sys.stdin); assert o['steps']['rotation'] <= 10 and o['final']['angle_error_deg'] < 0.5, o" <<<"$out" || fail "default run: $out"

# Same seed, same run (compute time is wall clock and may differ).
strip() { sed -E 's/,"compute_time_ms":[^,}]*//'; }
a=$("$vrcm" run --scenario table1-set2 --seed 9 --json | strip)
b=$("$vrcm" run --scenario table1-set2 --seed 9 --json | strip)
c=$("$vrcm" run --scenario table1-set2 --seed 10 --json | strip)
[ "$a" = "$b" ] || fail "same seed, different runs: $a vs $b"
[ "$a" != "$c" ] || fail "different seeds, identical runs"

# The distance heuristic runs where the tip is at the entry.
out=$("$vrcm" run --scenario table1-set1 --workflow virtual-rcm --heuristic distance --calibration ideal --json) || fail "distance heuristic exited $?"
check "$out" virtual-rcm jacobian

# A run that stops: the tool is never visible -> tracker-lost, exit 1, still one JSON object.
"$vrcm" scenario export default > "$tmp/blind.json" || fail "scenario export"
sed -i 's/"dropout_probability": [0-9.e-]*/"dropout_probability": 1/' "$tmp/blind.json"
grep -q '"dropout_probability": 1' "$tmp/blind.json" || fail "could not edit the scenario"
out=$("$vrcm" run --scenario "$tmp/blind.json" --calibration ideal --json 2>"$tmp/err"); rc=$?
[ $rc -eq 1 ] || fail "tracker-lost run exited $rc, expected 1"
check "$out" hybrid jacobian
[ "$(field '["status"]' <<<"$out")" = tracker-lost ] || fail "status: $out"

# The excursion bound: the default bound and the true excursion within it on the default
# scenario. Then a true excursion the controller cannot see, to show that max_excursion_mm is the
# ground truth and is reported as exceeding the bound, not clipped to it: a static tracker field
# that is uniform over the working volume (correlation length 10 m: it varies by about
# 5 mm * 300 / 10000 = 0.15 mm across the 300 mm volume) reads every point |b| = its RMS = 5 mm
# off. No calibration sees it (a uniform offset cancels in pivot, spin and stage) and no reading
# averages it away, so while the controller holds its estimated tip on the (world) entry, the
# true tip is |b| from it: X >= |b| - Y - (tip calibration error, reading noise and the field's
# variation: under 1 mm), far above the 2 mm bound, while the estimate Y stays within it. The
# excursion from the point the tip rested on (max_excursion_from_rest_mm: the true point read
# as the entry, |b| off it) is what the controller bounds, and it stays within the bound. With
# the true tool and no field the two true figures are the same.
out=$("$vrcm" run --scenario default --workflow virtual-rcm --calibration ideal --seed 1 --json) || fail "virtual-rcm exited $?"
python3 -c "import json,sys; s=json.load(sys.stdin)['safety']; assert s['bound_mm']==2 and 0<s['max_excursion_mm']<=2 and s['max_estimated_excursion_mm']>0 and abs(s['max_excursion_from_rest_mm']-s['max_excursion_mm'])<1e-9, s" <<<"$out" || fail "safety: $out"
offset_scenario "$tmp/offset.json"
out=$("$vrcm" run --scenario "$tmp/offset.json" --workflow virtual-rcm --seed 1 --json) || fail "offset run exited $?"
python3 -c "
import json, sys
s = json.load(sys.stdin)['safety']
assert s['bound_mm'] == 2 and s['max_estimated_excursion_mm'] <= 2 and s['max_excursion_mm'] > 2, s
assert s['max_excursion_mm'] >= 5 - s['max_estimated_excursion_mm'] - 1, s
assert 0 < s['max_excursion_from_rest_mm'] <= 2, s" <<<"$out" || fail "unseen offset: $out"
out=$("$vrcm" run --scenario "$tmp/offset.json" --workflow virtual-rcm --seed 1)
grep -q "^safety      bound 2.000 mm; max excursion [0-9.]* mm true (EXCEEDS the bound), [0-9.]* mm estimated; from the point the tip rested on [01]\.[0-9]* mm true (within)" <<<"$out" || fail "unseen offset text: $out"
out=$("$vrcm" run --scenario default --workflow align-move --calibration ideal --seed 1) || fail "align-move text exited $?"
grep -q "^safety      bound 2.000 mm; no Virtual RCM phase" <<<"$out" || fail "align-move text: $out"

# Without --json: a readable summary.
out=$("$vrcm" run --scenario table1-set3 --strategy adaptive) || fail "text run exited $?"
grep -q "^status      ok" <<<"$out" || fail "text output: $out"
echo "run_json: ok"
