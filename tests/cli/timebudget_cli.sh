#!/usr/bin/env bash
# vrcm timebudget: the time-accuracy curve of sensing.floorFraction (the tip's
# sensing.floorFractionMm in proportion) per tracker preset: a CSV
# row per preset and fraction, one PNG, the summary table (or one JSON object) with the
# article's operating point; bad input exits 2 with one message.
. "$(dirname "$0")/lib.bash"

out=$("$vrcm" timebudget --trials 2 --fractions 0.3,1 --tracker-presets polaris-vega-field,ideal --threads 2 \
      --csv "$tmp/t.csv" --png "$tmp/t.png" 2>"$tmp/err") || fail "timebudget exited $?: $(cat "$tmp/err")"
for want in "Time budget: scenario default, workflow hybrid, strategy jacobian" "polaris-vega-field" "ideal" \
            "The article (Hybrid, Table I): 0.8-1.2 s; 1.4-1.9 deg, 0.78-3.99 mm" \
            "Where the time goes" "median run  coarse"; do
  grep -qF -- "$want" <<<"$out" || fail "summary has no '$want': $out"
done
[ "$(wc -l < "$tmp/t.csv")" -eq 5 ] || fail "CSV should have a header and 2 x 2 rows: $(cat "$tmp/t.csv")"
head -1 "$tmp/t.csv" | grep -q "^tracker_preset,floor_fraction,workflow,strategy,runs,ok,sim_time_s_median" \
  || fail "CSV header: $(head -1 "$tmp/t.csv")"
grep -q "^polaris-vega-field,0.3,hybrid,jacobian,2,2," "$tmp/t.csv" || fail "CSV row: $(cat "$tmp/t.csv")"
grep -q "^ideal,1,hybrid,jacobian,2,2," "$tmp/t.csv" || fail "CSV row: $(cat "$tmp/t.csv")"
[ "$(head -c 4 "$tmp/t.png" | od -An -c | tr -d ' ')" = "211PNG" ] || fail "t.png is not a PNG"
# Where the time goes: the CSV's mean parts sum to about the mean time (the median is close).
head -1 "$tmp/t.csv" | grep -q "time_coarse_s_mean,time_fine_s_mean,time_final_s_mean,time_post_insertion_s_mean,time_rotation_s_mean,time_translation_s_mean,time_insertion_s_mean,time_other_s_mean$" \
  || fail "CSV header has no time breakdown: $(head -1 "$tmp/t.csv")"
# A larger fraction of the floor is never slower (the same seeds; polaris-vega-field's floor is its field).
python3 - "$tmp/t.csv" <<'PY' || fail "time does not fall with the fraction: $(cat "$tmp/t.csv")"
import csv, sys
rows = {(r["tracker_preset"], float(r["floor_fraction"])): float(r["sim_time_s_median"]) for r in csv.DictReader(open(sys.argv[1]))}
assert rows[("polaris-vega-field", 1.0)] <= rows[("polaris-vega-field", 0.3)], rows
PY
json=$("$vrcm" timebudget --trials 1 --fractions 2 --tracker-presets ideal --workflow align-move --json \
       --csv "$tmp/j.csv" --png "$tmp/j.png" 2>/dev/null) || fail "--json exited $?"
python3 -c 'import json,sys; j=json.loads(sys.argv[1]); assert j["workflow"]=="align-move" and len(j["points"])==1 and j["points"][0]["tracker_preset"]=="ideal" and j["article"]["time_s"]==[0.8,1.2]; p=j["points"][0]; t=p["time_median_run"]; assert abs(sum(v["s"] for v in t["readings"].values())+sum(t["motions"].values())+t["other_s"]-t["sim_time_s"])<1e-6 and t["readings"]["post_insertion"]["readings"]==1, p' "$json" \
  || fail "--json: $json"
# The tip's fraction follows the swept one in proportion (2 / 1.75 by default); -1 (the axis's) stays.
json=$("$vrcm" timebudget --trials 1 --fractions 0.875,3.5 --tracker-presets ideal --json \
       --csv "$tmp/j.csv" --png "$tmp/j.png" 2>/dev/null) || fail "--json exited $?"
python3 -c 'import json,sys; p=json.loads(sys.argv[1])["points"]; assert [round(x["floor_fraction_mm"], 12) for x in p]==[1.0, 4.0], p' "$json" \
  || fail "the tip's fraction does not follow the sweep: $json"
json=$("$vrcm" timebudget --trials 1 --fractions 1 --tracker-presets ideal --param sensing.floorFractionMm=-1 --json \
       --csv "$tmp/j.csv" --png "$tmp/j.png" 2>/dev/null) || fail "--json exited $?"
python3 -c 'import json,sys; p=json.loads(sys.argv[1])["points"]; assert p[0]["floor_fraction_mm"]==-1, p' "$json" \
  || fail "sensing.floorFractionMm=-1 was not kept: $json"
"$vrcm" timebudget --help | grep -qF -- "--fractions" || fail "--help lists no --fractions"

expect_bad "--fractions" timebudget --fractions 0.5,-1
expect_bad "--fractions" timebudget --fractions 11
expect_bad "unknown tracker preset" timebudget --tracker-presets fob-2004,nope
expect_bad "sensing.floorFraction is swept" timebudget --param sensing.floorFraction=1
expect_bad "sensing.floorMm" timebudget --param sensing.floorMm=-3
expect_bad "--trials" timebudget --trials 0
echo "timebudget_cli: ok"
