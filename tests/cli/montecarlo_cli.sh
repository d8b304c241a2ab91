#!/usr/bin/env bash
# vrcm montecarlo: statistics over seeded runs, a histogram PNG, a per-trial CSV, a progress
# bar on stderr; trial i is the run with seed SEED + i.
. "$(dirname "$0")/lib.bash"

out=$(env -u DISPLAY "$vrcm" montecarlo --scenario table1-set2 --trials 12 --seed 4 --threads 2 --json \
      --png "$tmp/h.png" --csv "$tmp/t.csv" 2>"$tmp/err") || fail "montecarlo exited $?"
python3 - <<PY || fail "summary: $out"
import json
o = json.loads('''$out''')
assert o["trials"] == 12 and o["ok"] == 12, o
for k in ("angle_error_deg", "entry_error_mm", "target_displacement_mm", "rotation_steps", "sim_time_s"):
    s = o[k]
    assert s["min"] <= s["median"] <= s["max"] and s["median"] <= s["p95"] + 1e-12 and s["sd"] >= 0, (k, s)
PY
grep -q "montecarlo \[" "$tmp/err" || fail "no progress bar"
[ -s "$tmp/h.png" ] || fail "no histogram"
[ "$(wc -l < "$tmp/t.csv")" -eq 13 ] || fail "CSV rows"
# Trial 3 (seed 7) is the same run as `vrcm run --seed 7`.
row=$(sed -n 5p "$tmp/t.csv")
single=$("$vrcm" run --scenario table1-set2 --seed 7 --json)
python3 - "$row" <<PY || fail "trial 3 differs from the single run: $row / $single"
import json, sys
f = sys.argv[1].split(",")
o = json.loads('''$single''')
assert f[1] == "7" and f[2] == o["status"]
assert int(f[6]) == o["steps"]["rotation"]
assert abs(float(f[14]) - o["final"]["target_displacement_mm"]) < 1e-9 * (1 + o["final"]["target_displacement_mm"])
# The summary's safety: the worst over the trials, so no less than this trial's.
m = json.loads('''$out''')["safety"]
assert list(m.keys()) == ["bound_mm", "max_excursion_mm", "max_estimated_excursion_mm", "trials_exceeding_bound",
                          "max_excursion_from_rest_mm", "trials_exceeding_bound_from_rest"], m
assert m["bound_mm"] == 2 and m["max_excursion_mm"] >= o["safety"]["max_excursion_mm"] > 0, (m, o["safety"])
assert m["max_estimated_excursion_mm"] >= o["safety"]["max_estimated_excursion_mm"]
assert m["trials_exceeding_bound"] == 0 if m["max_excursion_mm"] <= 2 else m["trials_exceeding_bound"] > 0, m
assert m["max_excursion_from_rest_mm"] >= o["safety"]["max_excursion_from_rest_mm"] > 0, (m, o["safety"])
assert m["trials_exceeding_bound_from_rest"] == 0 if m["max_excursion_from_rest_mm"] <= 2 else m["trials_exceeding_bound_from_rest"] > 0, m
PY
# A true excursion the controller cannot see (run_json.sh: a tracker field uniform over the
# working volume reads every point 5 mm off, which no calibration and no averaging removes, so
# the true tip sits about 5 mm from the entry the controller holds its estimate on), and the
# summary says so: the worst true excursion over the 2 mm bound, the estimate within it, and the
# excursion from the point the tip rested on (what the controller bounds) within it too.
offset_scenario "$tmp/offset.json"
out=$("$vrcm" montecarlo --scenario "$tmp/offset.json" --trials 2 --seed 1 --workflow virtual-rcm \
      --png "$tmp/v.png" 2>/dev/null) || fail "unseen offset exited $?"
grep -q "^safety (all trials): bound 2.000 mm; worst excursion [2-9]\.[0-9]* mm true, [01]\.[0-9]* mm estimated; 2 of 2 trials exceeded the bound; from the point the tip rested on: worst [01]\.[0-9]* mm true, 0 of 2 trials exceeded the bound$" <<<"$out" || fail "unseen offset text: $out"
out=$("$vrcm" montecarlo --scenario default --trials 4 --workflow align-move --strategy fixed --calibration ideal --png "$tmp/a.png" 2>/dev/null) || fail "text mode exited $?"
grep -q "angle error (deg)" <<<"$out" || fail "text table: $out"
grep -q "^safety (all trials): bound 2.000 mm; no Virtual RCM phase" <<<"$out" || fail "align-move safety: $out"
echo "montecarlo_cli: ok"
