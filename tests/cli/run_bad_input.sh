#!/usr/bin/env bash
# vrcm run (and the other study commands) with bad input: exit 2, exactly one message on
# stderr naming the problem, nothing on stdout, no output file.
. "$(dirname "$0")/lib.bash"
bad_cwd="$tmp"  # a refused command writes nothing in its working directory

expect_bad "--scenario is required" run --json
expect_bad "--workflow" run --scenario default --workflow align_move --json
expect_bad "--strategy" run --scenario default --strategy newton --json
expect_bad "--heuristic" run --scenario default --heuristic dot --json
expect_bad "--calibration" run --scenario default --calibration perfect --json
expect_bad "--seed" run --scenario default --seed -3 --json
expect_bad "--seed" run --scenario default --seed 12abc --json
expect_bad "--seed needs a value" run --scenario default --seed
expect_bad "unknown option '--jsn'" run --scenario default --jsn
expect_bad "unexpected argument" run default
expect_bad "fixed.incrementDeg" run --scenario default --param fixed.incrementDeg=100 --json
expect_bad "no.such" run --scenario default --param no.such=1 --json
expect_bad "KEY=VALUE" run --scenario default --param 3 --json
expect_bad "heuristic" run --scenario default --workflow align-move --heuristic distance --json
expect_bad "nope.json" run --scenario "$tmp/nope.json" --json
printf '{"name": "x", "plan": {"entry_mm": [0,0,0], "target_mm": [0,0,' > "$tmp/broken.json"
expect_bad "broken.json" run --scenario "$tmp/broken.json" --json
"$vrcm" scenario export default | sed 's/"step_time_s"/"step_time_sec"/' > "$tmp/typo.json"
expect_bad "step_time_sec" run --scenario "$tmp/typo.json" --json

expect_bad "--trials" table1 --trials 0
expect_bad "--workflow" table1 --workflow hybrid
expect_bad "--heuristic" landscape --scenario default --heuristic both
expect_bad "--step" landscape --scenario default --step 0
expect_bad "--raw" landscape --scenario default --heuristic distance --raw
expect_bad "--trials is required" montecarlo --scenario default
expect_bad "--trials" montecarlo --scenario default --trials -5
expect_bad "--scenario is required" propagate
[ -z "$(ls -A "$tmp" | grep -v -e '^err$' -e '\.json$')" ] || fail "bad input left files: $(ls "$tmp")"
echo "run_bad_input: ok"
