#!/usr/bin/env bash
# vrcm calibrate pivot|spin|stage: --json prints exactly the contract's object; an ideal
# tracker recovers the truth; --trials reports error statistics; bad input exits 2.
. "$(dirname "$0")/lib.bash"
command -v python3 >/dev/null || fail "python3 is needed to check the JSON"

keys() { python3 -c 'import json,sys; o=json.load(sys.stdin); print(",".join(o.keys()))'; }

out=$("$vrcm" calibrate pivot --scenario table1-set1 --seed 3 --json) || fail "pivot exited $?"
[ "$(keys <<<"$out")" = "tip_in_sensor_mm,pivot_point_mm,mean_error_mm,rms_error_mm,poses_used,outliers" ] || fail "pivot keys: $out"
out2=$("$vrcm" calibrate pivot --scenario table1-set1 --seed 3 --json)
[ "$out" = "$out2" ] || fail "same seed, different output"
out3=$("$vrcm" calibrate pivot --scenario table1-set1 --seed 4 --json)
[ "$out" != "$out3" ] || fail "different seeds, same output"

out=$("$vrcm" calibrate spin --scenario table1-set2 --json) || fail "spin exited $?"
[ "$(keys <<<"$out")" = "axis_in_sensor,error_deg" ] || fail "spin keys: $out"
python3 -c 'import json,sys,math; a=json.load(sys.stdin)["axis_in_sensor"]; assert abs(math.sqrt(sum(x*x for x in a))-1)<1e-9' <<<"$out" || fail "axis not unit: $out"

out=$("$vrcm" calibrate stage --scenario skewed --json) || fail "stage exited $?"
[ "$(keys <<<"$out")" = "matrix,axes_in_tracker,scale,inter_axis_angles_deg,residual_rms_mm,condition_number,moves,across_residual_rms_mm,along_relative_rms,execution_error,execution_error_upper,move_error_fraction,move_error_bound" ] || fail "stage keys: $out"

# An ideal tracker and exact steppers: the stage matrix of 'skewed' is recovered exactly
# (its columns' scales are the file's 1.12, 0.9, 1.06).
"$vrcm" scenario export skewed | sed -e 's/"preset": "aurora-6dof"/"preset": "ideal"/' \
  -e 's/"position_rms_mm": [0-9.]*/"position_rms_mm": 0/' -e 's/"orientation_rms_deg": [0-9.]*/"orientation_rms_deg": 0/' \
  -e 's/"execution_error": [0-9.]*/"execution_error": 0/' > "$tmp/ideal.json"
out=$("$vrcm" calibrate stage --scenario "$tmp/ideal.json" --json) || fail "ideal stage exited $?"
python3 -c '
import json,sys
o=json.load(sys.stdin)
for got,want in zip(o["scale"],[1.12,0.9,1.06]): assert abs(got-want)<1e-9,(got,want)
assert o["residual_rms_mm"]<1e-9' <<<"$out" || fail "ideal stage not exact: $out"

out=$("$vrcm" calibrate pivot --scenario "$tmp/ideal.json" --trials 5 --json) || fail "trials exited $?"
python3 -c '
import json,sys
o=json.load(sys.stdin)
assert o["trials"]==5 and o["refused"]==0
for k in ("mean","sd","min","max"): assert o["tip_error_mm"][k] < 1e-6, o' <<<"$out" || fail "ideal trials: $out"
# The stage's execution error over trials: the estimate against the robot's own (skewed: 1 %),
# and its one-sided 95 % bound covering it in most trials.
out=$("$vrcm" calibrate stage --scenario skewed --trials 20 --json) || fail "stage trials exited $?"
python3 -c '
import json,sys
o=json.load(sys.stdin)
assert o["execution_error_true"]==0.01 and o["execution_error_bounded"]==20, o
assert o["execution_error_covered"]>=15, o
assert abs(o["execution_error_error"]["mean"])<0.005, o
assert o["move_error_bound"]["min"]>0, o' <<<"$out" || fail "stage trials: $out"
out=$("$vrcm" calibrate spin --scenario table1-set1 --trials 4) || fail "text trials exited $?"
grep -q "axis_error_deg" <<<"$out" || fail "text trials: $out"
expect_bad "unknown calibration 'pivto'" calibrate pivto --scenario default
expect_bad "--scenario is required" calibrate pivot
expect_bad "--seed needs a non-negative integer" calibrate pivot --scenario default --seed -1
expect_bad "--trials needs an integer" calibrate pivot --scenario default --trials 0
expect_bad "unknown option '--jsn'" calibrate stage --scenario default --jsn
echo '{"name": "x", "robot": {"stage": {"scale": [1, -1, 1]}}, "plan": {"entry_mm": [0, 0, 0], "target_mm": [0, 0, 1]}}' > "$tmp/bad.json"
expect_bad "robot.stage.scale[1]: must be > 0" calibrate stage --scenario "$tmp/bad.json"

# A calibration the data refuses exits 1 with the reason: a tracker too noisy for the
# pivot acceptance threshold cannot happen with auto thresholds, but a blind tracker can.
"$vrcm" scenario export default | sed 's/"dropout_probability": 0/"dropout_probability": 1/' > "$tmp/blind.json"
stdout=$("$vrcm" calibrate pivot --scenario "$tmp/blind.json" --json 2>"$tmp/err"); rc=$?
[ "$rc" -eq 1 ] || fail "blind tracker exited $rc, expected 1"
grep -q "tool not seen" "$tmp/err" || fail "blind message: $(cat "$tmp/err")"
[ "$(wc -l <"$tmp/err")" -eq 1 ] || fail "refusal not one line: $(cat "$tmp/err")"
# With --json a refused calibration (exit 1) still prints its one JSON object, saying so
# (it used to print nothing), for the stage calibration as for the pivot's.
check_refused() {
  python3 -c '
import json,sys
o=json.loads(sys.stdin.read())
assert list(o.keys())==["calibration","scenario","seed","status","reason"],o
assert o["calibration"]==sys.argv[1] and o["status"]=="refused" and o["reason"],o' "$1"
}
[ "$(printf '%s\n' "$stdout" | wc -l)" -eq 1 ] || fail "pivot refusal: not one line on stdout: $stdout"
check_refused pivot <<<"$stdout" || fail "pivot refusal JSON: $stdout"
stdout=$("$vrcm" calibrate stage --scenario "$tmp/blind.json" --json 2>"$tmp/err"); rc=$?
[ "$rc" -eq 1 ] || fail "blind stage exited $rc, expected 1"
check_refused stage <<<"$stdout" || fail "stage refusal JSON: $stdout"
stdout=$("$vrcm" calibrate stage --scenario "$tmp/blind.json" 2>"$tmp/err"); rc=$?
[ "$rc" -eq 1 ] || fail "blind stage (text) exited $rc, expected 1"
[ -z "$stdout" ] || fail "refused text calibration wrote to stdout: $stdout"
echo "calibrate_cli: ok"
