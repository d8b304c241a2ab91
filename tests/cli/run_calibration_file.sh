#!/usr/bin/env bash
# vrcm run --calibration FILE: a calibration file (docs/calibration-format.md) made from the
# calibrations `vrcm calibrate` prints is used as it reads: the run converges, differs from a
# run with the ideal calibration only by the calibration errors, and bad files are bad input.
. "$(dirname "$0")/lib.bash"
command -v python3 >/dev/null || fail "python3 is needed to write the file"

"$vrcm" calibrate spin --scenario table1-set1 --seed 4 --json >"$tmp/spin.json" || fail "calibrate spin"
"$vrcm" calibrate pivot --scenario table1-set1 --seed 4 --json >"$tmp/pivot.json" || fail "calibrate pivot"
"$vrcm" calibrate stage --scenario table1-set1 --seed 4 --json >"$tmp/stage.json" || fail "calibrate stage"
python3 - "$tmp" <<'PY' || fail "writing the calibration file"
import json, sys
d = sys.argv[1]
pivot = json.load(open(d + "/pivot.json")); spin = json.load(open(d + "/spin.json")); stage = json.load(open(d + "/stage.json"))
cal = {"tool": {"tip_in_sensor_mm": pivot["tip_in_sensor_mm"], "axis_in_sensor": spin["axis_in_sensor"]},
       "stage": {"matrix": stage["matrix"]},
       "provenance": {"method": "vrcm calibrate pivot, spin, stage (seed 4)", "pivot_rms_error_mm": pivot["rms_error_mm"]}}
json.dump(cal, open(d + "/cal.json", "w"), indent=2)
json.dump({"tool": cal["tool"]}, open(d + "/tool-only.json", "w"))
PY

out=$("$vrcm" run --scenario table1-set1 --seed 4 --calibration "$tmp/cal.json" --json) || fail "run with the file exited $?: $out"
ideal=$("$vrcm" run --scenario table1-set1 --seed 4 --calibration ideal --json) || fail "ideal run"
python3 - "$out" "$ideal" <<'PY' || fail "run with the file: $out (ideal: $ideal)"
import json, sys
o, i = json.loads(sys.argv[1]), json.loads(sys.argv[2])
assert o["status"] == "ok" and o["converged"], o
assert o["initial"] == i["initial"], (o["initial"], i["initial"])  # the same world, untouched
assert o["final"]["angle_error_deg"] < 1.0 and o["final"]["target_displacement_mm"] < 2.0, o["final"]
assert o != i  # a measured calibration is not the truth
PY
# The same file twice: the same run.
again=$("$vrcm" run --scenario table1-set1 --seed 4 --calibration "$tmp/cal.json" --json)
[ "$(sed -E 's/,"compute_time_ms":[^,}]*//' <<<"$out")" = "$(sed -E 's/,"compute_time_ms":[^,}]*//' <<<"$again")" ] \
  || fail "the same file gave another run: $out / $again"
# The text output names the source.
"$vrcm" run --scenario table1-set1 --seed 4 --calibration "$tmp/cal.json" | grep -qF "calibration $tmp/cal.json" \
  || fail "the text output does not name the calibration file"
expect_bad "stage.matrix" run --scenario table1-set1 --calibration "$tmp/tool-only.json" --json
expect_bad "cannot open file" run --scenario table1-set1 --calibration "$tmp/none.json" --json
echo '{"tool": {"tip_in_sensor_mm": [0, 0]}}' >"$tmp/bad.json"
expect_bad "tool.tip_in_sensor_mm: expected three finite numbers" run --scenario table1-set1 --calibration "$tmp/bad.json" --json
echo "run_calibration_file: ok"
