#!/usr/bin/env bash
# vrcm distortion: a CSV row per field scale and workflow, two PNG plots, the summary table
# (or one JSON object); bad input exits 2 with one message. Also vrcm table1 --tracker-preset:
# the run's tracker model and the magnitude check beside the article's ranges.
. "$(dirname "$0")/lib.bash"

out=$("$vrcm" distortion --trials 1 --scales 0,1 --pairs 20 --calibration ideal --threads 2 \
      --csv "$tmp/d.csv" --png "$tmp/a.png" --displacement-png "$tmp/d.png" 2>"$tmp/err") || fail "distortion exited $?: $(cat "$tmp/err")"
for want in "tracker fob-2004-field" "Align/Move" "Virtual RCM" "Hybrid" "Degrades least" "relative measurement" \
            "2.54 / 0.50"; do
  grep -qF -- "$want" <<<"$out" || fail "summary has no '$want': $out"
done
[ "$(wc -l < "$tmp/d.csv")" -eq 7 ] || fail "CSV should have a header and 2 x 3 rows: $(cat "$tmp/d.csv")"
head -1 "$tmp/d.csv" | grep -q "^scale,field_position_rms_mm,field_orientation_rms_deg,workflow,strategy,plan_frame" || fail "CSV header"
grep -q "^0,0,0,hybrid,fixed,tracker,3,3," "$tmp/d.csv" || fail "CSV row at scale 0: $(cat "$tmp/d.csv")"
grep -q "^1,2.54,0.5,virtual-rcm,fixed,tracker,3," "$tmp/d.csv" || fail "CSV row at scale 1: $(cat "$tmp/d.csv")"
for f in a.png d.png; do
  [ "$(head -c 4 "$tmp/$f" | od -An -c | tr -d ' ')" = "211PNG" ] || fail "$f is not a PNG"
done
json=$("$vrcm" distortion --trials 1 --scales 1 --pairs 10 --calibration ideal --json --csv "$tmp/j.csv" \
       --png "$tmp/j1.png" --displacement-png "$tmp/j2.png" 2>/dev/null) || fail "--json exited $?"
python3 -c 'import json,sys; j=json.loads(sys.argv[1]); assert j["tracker"]=="fob-2004-field" and len(j["points"])==1 and j["degrades_least"] in ("align-move","virtual-rcm","hybrid")' "$json" \
  || fail "--json: $json"
expect_bad "has no field" distortion --tracker-preset fob-2004
expect_bad "unknown tracker preset" distortion --tracker-preset nope
expect_bad "--scales" distortion --scales 1,-2
expect_bad "--plan-frame" distortion --plan-frame image
expect_bad "--tracker-preset" table1 --tracker-preset nope

# table1 with a -field preset: the tracker model, the article's ranges and the magnitude check.
out=$(cd "$tmp" && "$vrcm" table1 --tracker-preset fob-2004-field --trials 1 --calibration ideal 2>/dev/null) \
  || fail "table1 --tracker-preset exited $?"
for want in "tracker fob-2004-field" "static field 2.54 mm / 0.5 deg RMS" "plan digitised through the same tracker" \
            "Magnitude check" "(article 2.1-2.8)" "(article 1.4-1.9)" "most accurate"; do
  grep -qF -- "$want" <<<"$out" || fail "table1 --tracker-preset has no '$want': $out"
done
[ -f "$tmp/table1-fixed-fob-2004-field.csv" ] || fail "default CSV name with a preset"
echo "distortion_cli: ok"
