#!/usr/bin/env bash
# vrcm table1: the article's layout with its numbers beside ours, and a CSV with one row per
# set and workflow.
. "$(dirname "$0")/lib.bash"

out=$("$vrcm" table1 --trials 2 --csv "$tmp/t.csv" --calibration ideal 2>"$tmp/err") || fail "table1 exited $?"
for want in "Set I" "Set II" "Set III" "Align/Move" "Virtual RCM" "Hybrid" "17 / 1" "35 / 35" "66+3 / 3" \
            "15.6" "28.7" "51.4" "strategy fixed"; do
  grep -qF -- "$want" <<<"$out" || fail "table has no '$want': $out"
done
[ -f "$tmp/t.csv" ] || fail "no CSV"
[ "$(wc -l < "$tmp/t.csv")" -eq 10 ] || fail "CSV should have a header and 9 rows: $(cat "$tmp/t.csv")"
head -1 "$tmp/t.csv" | grep -q "^set,workflow,strategy,heuristic,calibration,trials,ok,article_initial_angle_deg" || fail "CSV header"
grep -q "^3,hybrid,fixed,cross,ideal,2,2,51.4,118.2,66,3,3,1.9,3.99," "$tmp/t.csv" || fail "CSV row for set 3 hybrid: $(cat "$tmp/t.csv")"
grep -q "table1 \[" "$tmp/err" || fail "no progress bar on stderr"

# Any strategy; the default CSV name follows it.
(cd "$tmp" && "$vrcm" table1 --strategy jacobian --trials 1 --calibration ideal >/dev/null 2>&1) || fail "jacobian table1"
[ -f "$tmp/table1-jacobian.csv" ] || fail "default CSV name"
echo "table1_cli: ok"
