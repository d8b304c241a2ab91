#!/usr/bin/env bash
# End to end across processes: `vrcm run` drives a vrcm-sim-server (lockstep pace, 127.0.0.1,
# free ports) over OpenIGTLink and must end with exactly the metrics of the in-process run
# for the same scenario and seed (every JSON field but compute_time_ms, which is wall-clock
# controller time). Then the refusals a user meets. Every process started here is bounded by
# `timeout` and ended by its own PID.
#   bash sim_server_e2e.sh VRCM VRCM_SIM_SERVER
set -u
vrcm=${1:?usage: sim_server_e2e.sh VRCM VRCM_SIM_SERVER}
server_bin=${2:?usage: sim_server_e2e.sh VRCM VRCM_SIM_SERVER}
work=$(mktemp -d)
server_pid=""
failures=0
cleanup() {
  if [[ -n $server_pid ]]; then kill "$server_pid" 2>/dev/null; wait "$server_pid" 2>/dev/null; fi
  rm -rf "$work"
}
trap cleanup EXIT

fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# start_server SCENARIO [extra args]: sets server_pid, tracker_port, robot_port.
start_server() {
  rm -f "$work/ports"
  timeout 120 "$server_bin" --scenario "$1" --tracker-port 0 --robot-port 0 \
    --port-file "$work/ports" "${@:2}" >"$work/server.out" 2>"$work/server.err" &
  server_pid=$!
  for _ in $(seq 1 100); do
    [[ -f $work/ports ]] && break
    sleep 0.05
  done
  if [[ ! -f $work/ports ]]; then
    cat "$work/server.err"
    echo "FAIL: vrcm-sim-server did not start"
    exit 1
  fi
  tracker_port=$(sed -n 's/^tracker=//p' "$work/ports")
  robot_port=$(sed -n 's/^robot=//p' "$work/ports")
}

stop_server() {
  kill "$server_pid"
  wait "$server_pid"
  local rc=$?
  [[ $rc -eq 0 ]] || fail "vrcm-sim-server exited $rc on SIGTERM"
  server_pid=""
}

strip_compute() { sed -E 's/,"compute_time_ms":[^,}]*//'; }

# compare SCENARIO SEED ARGS...: network run vs in-process run.
compare() {
  local scenario=$1 seed=$2
  shift 2
  local net local_ rc_net rc_local
  net=$(timeout 60 "$vrcm" run --scenario "$scenario" --seed "$seed" --json "$@" \
        --tracker "igtl://127.0.0.1:$tracker_port/NeedleToTracker?mode=poll" \
        --robot "igtl://127.0.0.1:$robot_port" 2>"$work/net.err")
  rc_net=$?
  local_=$(timeout 60 "$vrcm" run --scenario "$scenario" --seed "$seed" --json "$@" 2>/dev/null)
  rc_local=$?
  if [[ -z $net ]]; then
    fail "$scenario seed $seed $*: no output through the server: $(cat "$work/net.err")"
    return
  fi
  if [[ $(strip_compute <<<"$net") != $(strip_compute <<<"$local_") || $rc_net != "$rc_local" ]]; then
    fail "$scenario seed $seed $*: through the server differs from in process"
    echo "  network ($rc_net):    $net"
    echo "  in process ($rc_local): $local_"
  else
    echo "ok   $scenario seed $seed $* (exit $rc_net): $(strip_compute <<<"$net")"
  fi
}

# --- equality, several seeds against one server (each run resets the served world) ---------
start_server table1-set1 --pace lockstep
for seed in 1 2 3; do compare table1-set1 "$seed" --workflow hybrid; done
compare table1-set1 4 --workflow align-move --strategy fixed
compare table1-set1 5 --workflow virtual-rcm --strategy jacobian --calibration ideal

# --- refusals: one message naming the problem, exit 2, nothing on stdout ---------------------
expect_refusal() {
  local what=$1 pattern=$2
  shift 2
  local out rc
  out=$(timeout 30 "$vrcm" run --json "$@" 2>"$work/err")
  rc=$?
  if [[ $rc -ne 2 || -n $out ]] || ! grep -q -- "$pattern" "$work/err"; then
    fail "$what: exit $rc, stdout '$out', stderr '$(cat "$work/err")' (wanted /$pattern/)"
  else
    echo "ok   refused: $what: $(cat "$work/err")"
  fi
}

# --- devices without ground truth (issue 12, defects 1 and 5): a server serving its world as
# hardware does (--as-hardware: no scenario in HELLO, no SIM_ commands, no shared clock; real
# time) takes a calibration file and runs; the figures are what the tracker measured, and
# stderr says so. Its devices on clocks of their own: the tracker 5 s behind the robot, then 5 s
# ahead. Freshness is decided on this machine's clock, so both runs end ok and skip the samples
# taken before each motion ended (the offset once made the filter drop all, or none).
stop_server
for c in spin pivot stage; do
  timeout 60 "$vrcm" calibrate "$c" --scenario table1-set1 --json >"$work/$c.json" || fail "calibrate $c"
done
python3 - "$work" <<'PY' || fail "writing the calibration file"
import json, sys
d = sys.argv[1]
pivot, spin, stage = (json.load(open(d + "/" + n + ".json")) for n in ("pivot", "spin", "stage"))
json.dump({"tool": {"tip_in_sensor_mm": pivot["tip_in_sensor_mm"], "axis_in_sensor": spin["axis_in_sensor"]},
           "stage": {"matrix": stage["matrix"]}}, open(d + "/cal.json", "w"))
PY
for offset in --robot-clock-offset --tracker-clock-offset; do
  start_server table1-set1 --as-hardware "$offset" 5
  hw=$(timeout 120 "$vrcm" run --scenario table1-set1 --json --calibration "$work/cal.json" \
       --param sensing.timeoutS=5 --record "$work/${offset#--}.jsonl" \
       --tracker "igtl://127.0.0.1:$tracker_port" --robot "igtl://127.0.0.1:$robot_port" 2>"$work/hw.err")
  rc=$?
  stale=$(grep -c '"use":"stale"' "$work/${offset#--}.jsonl" 2>/dev/null)
  if [[ $rc -ne 0 ]] || [[ ${stale:-0} -lt 1 ]] || ! python3 -c '
import json, sys
o = json.loads(sys.argv[1])
assert o["status"] == "ok" and o["converged"], o
assert o["initial"]["angle_error_deg"] > 5, o["initial"]  # measured, not zero
assert o["final"]["angle_error_deg"] < 1.5 and o["final"]["target_displacement_mm"] < 3.0, o["final"]
' "$hw" || ! grep -q "offer no ground truth" "$work/hw.err"; then
    fail "devices without ground truth ($offset 5): exit $rc, ${stale:-0} stale samples: $hw $(cat "$work/hw.err")"
  else
    echo "ok   devices without ground truth ($offset 5): ${stale} stale samples skipped: $(strip_compute <<<"$hw")"
  fi
  [[ $offset == --robot-clock-offset ]] &&
    expect_refusal "simulate calibration without a simulator" "give a calibration file" --scenario table1-set1 \
      --tracker "igtl://127.0.0.1:$tracker_port" --robot "igtl://127.0.0.1:$robot_port"
  stop_server
done
timeout 10 "$server_bin" --scenario table1-set1 --as-hardware --pace lockstep >/dev/null 2>"$work/err"
rc=$?
if [[ $rc -ne 2 ]] || ! grep -q "needs --pace realtime" "$work/err"; then
  fail "--as-hardware with lockstep: exit $rc: $(cat "$work/err")"
else
  echo "ok   server refused: $(cat "$work/err")"
fi
start_server table1-set1 --pace lockstep

expect_refusal "another scenario" "not the scenario given" --scenario skewed \
  --tracker "igtl://127.0.0.1:$tracker_port/NeedleToTracker?mode=poll" \
  --robot "igtl://127.0.0.1:$robot_port"
expect_refusal "stream tracker on a lockstep server" "add ?mode=poll" --scenario table1-set1 \
  --tracker "igtl://127.0.0.1:$tracker_port" --robot "igtl://127.0.0.1:$robot_port"
expect_refusal "mixed sim and igtl" "use 'sim' for both" --scenario table1-set1 \
  --robot "igtl://127.0.0.1:$robot_port"
expect_refusal "unknown URL option" "unknown option 'colour'" --scenario table1-set1 \
  --tracker "igtl://127.0.0.1:$tracker_port/X?colour=red" --robot "igtl://127.0.0.1:$robot_port"
expect_refusal "bad port" "port '99999' is not in 1..65535" --scenario table1-set1 \
  --tracker "igtl://127.0.0.1:99999" --robot "igtl://127.0.0.1:$robot_port"
stop_server
# Nothing listens on the (now closed) robot port any more.
expect_refusal "unreachable robot" "cannot connect to 127.0.0.1:$robot_port" --scenario table1-set1 \
  --tracker "igtl://127.0.0.1:$tracker_port/NeedleToTracker?mode=poll" \
  --robot "igtl://127.0.0.1:$robot_port"

# --- realtime pace: the tracker streams (PLUS style), motions take their time (4x here) -----
# Not sample-for-sample (the stream runs on its own), but the transport must carry the run
# to its end: any status but a lost tracker or a device fault. The sensing timeout is raised
# (device time: 20 s is 5 s of wall time at 4x) so that a loaded machine's scheduling delays,
# or the sanitizer build's slower client, are not mistaken for a lost tool: at 8x and 5 s the
# ASan build once lost the tracker in the reading after the insertion.
start_server table1-set1 --speed 4
out=$(timeout 90 "$vrcm" run --scenario table1-set1 --json --param sensing.timeoutS=20 \
      --tracker "igtl://127.0.0.1:$tracker_port" --robot "igtl://127.0.0.1:$robot_port" 2>"$work/err")
rc=$?
if [[ $rc -gt 1 ]] || grep -q '"status":"\(tracker-lost\|fault\)"' <<<"$out"; then
  fail "realtime run: exit $rc: $out $(cat "$work/err")"
else
  echo "ok   realtime run (exit $rc): $(strip_compute <<<"$out")"
fi
stop_server

# --- the server dies in the middle of a run: the run stops (exit 1), it does not hang ------
start_server table1-set1 --speed 1
timeout 60 "$vrcm" run --scenario table1-set1 --json \
  --tracker "igtl://127.0.0.1:$tracker_port" --robot "igtl://127.0.0.1:$robot_port" \
  >"$work/out" 2>"$work/err" &
run_pid=$!
for _ in $(seq 1 200); do  # wait until the run's tracker is connected, then a little more
  grep -q "tracker: client .* connected" "$work/server.err" && break
  sleep 0.05
done
sleep 0.5
kill "$server_pid"
wait "$server_pid"
server_pid=""
wait "$run_pid"
rc=$?
out=$(cat "$work/out")
if [[ $rc -ne 1 ]] || ! grep -q '"status":"\(tracker-lost\|fault\)"' <<<"$out"; then
  fail "server killed mid-run: exit $rc: $out $(cat "$work/err")"
else
  echo "ok   server killed mid-run: exit $rc, $(grep -o '"status":"[a-z-]*"' <<<"$out")"
fi

# --- the server's own bad input -----------------------------------------------------------
timeout 10 "$server_bin" --scenario no-such-scenario-xyz >/dev/null 2>"$work/err"
rc=$?
if [[ $rc -ne 2 ]]; then fail "bad --scenario: exit $rc"; else echo "ok   server refused: $(cat "$work/err")"; fi
timeout 10 "$server_bin" --scenario table1-set1 --pace fast >/dev/null 2>"$work/err"
rc=$?
if [[ $rc -ne 2 ]] || ! grep -q "not realtime or lockstep" "$work/err"; then
  fail "bad --pace: exit $rc: $(cat "$work/err")"
else
  echo "ok   server refused: $(cat "$work/err")"
fi

if [[ $failures -gt 0 ]]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "all end-to-end checks passed"
