#!/usr/bin/env python3
"""The excursion bound at the skin on never-seen robots, every tracker preset (ground truth).

    scripts/excursion_bound_study.py VRCM [--indices A-B] [--start-beta LO HI]
                                     [--misalignment-deg LO HI] [--presets P,P,...]
                                     [--calibrations C,C] [--workflows W,W] [--strategies S,S]
                                     [--trials N] [--param K=V ...]

Generates the robots with tests/golden/make_random_scenarios.py (default indices 5000-5001,
start beta 50-75 deg: the alpha lever changes most there) once per tracker preset (the same
robots, only the tracker differs), runs `vrcm montecarlo --json --trials N` for every robot x
preset x calibration x workflow x strategy, and pools the "safety" figures: the true tip
excursion from the entry (`X`) and from the tip's resting point at the phase's start, the runs
over the bound by either, and the runs' statuses. Defaults: every preset, calibrations
simulate and ideal, workflows virtual-rcm and hybrid, strategies jacobian, fixed and
adaptive, 3 trials. Only the phases that keep the tip at the entry (Virtual RCM's, Hybrid's fine
phase) have an excursion; the others report none.
"""
import json, os, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
GEN = os.path.join(HERE, "..", "tests", "golden", "make_random_scenarios.py")
PRESETS = ["ideal", "fob-2004", "aurora-6dof", "polaris-vega", "fob-2004-field", "aurora-6dof-field",
           "polaris-vega-field"]


def main(argv):
    if not argv or argv[0].startswith("-"):
        sys.exit(__doc__)
    vrcm, args = os.path.abspath(argv[0]), argv[1:]
    indices, beta, mis, trials, params = "5000-5001", ["50", "75"], [], 3, []
    presets, calibrations = PRESETS, ["simulate", "ideal"]
    workflows, strategies = ["virtual-rcm", "hybrid"], ["jacobian", "fixed", "adaptive"]
    while args:
        a = args.pop(0)
        if a == "--indices": indices = args.pop(0)
        elif a == "--start-beta": beta = [args.pop(0), args.pop(0)]
        elif a == "--misalignment-deg": mis = ["--misalignment-deg", args.pop(0), args.pop(0)]
        elif a == "--presets": presets = args.pop(0).split(",")
        elif a == "--calibrations": calibrations = args.pop(0).split(",")
        elif a == "--workflows": workflows = args.pop(0).split(",")
        elif a == "--strategies": strategies = args.pop(0).split(",")
        elif a == "--trials": trials = int(args.pop(0))
        elif a == "--param": params += ["--param", args.pop(0)]
        else: sys.exit("excursion_bound_study: unknown option %s\n%s" % (a, __doc__))
    tmp = tempfile.mkdtemp(prefix="vrcm-bound-")
    print("robots %s (make_random_scenarios.py --start-beta %s %s%s), %d trials each, %s" %
          (indices, beta[0], beta[1], "".join(" " + m for m in mis), trials, " ".join(params)))
    total = {"runs": 0, "x_over": 0, "rest_over": 0}
    statuses = {}
    worst = []  # (from rest, X, where)
    for preset in presets:
        folder = os.path.join(tmp, preset)
        os.makedirs(folder)
        subprocess.run([sys.executable, GEN, folder, "--indices", indices, "--start-beta"] + beta + mis +
                       ["--preset", preset], check=True, capture_output=True)
        robots = sorted(f for f in os.listdir(folder) if f.startswith("random-") and f.endswith(".json"))
        runs = x_over = rest_over = 0
        x = rest = 0.0
        bound = None
        for robot in robots:
            for cal in calibrations:
                for w in workflows:
                    for st in strategies:
                        done = subprocess.run(
                            [vrcm, "montecarlo", "--scenario", os.path.join(folder, robot), "--trials",
                             str(trials), "--workflow", w, "--strategy", st, "--calibration", cal,
                             "--threads", "2", "--png", os.path.join(tmp, "h.png"), "--json"] + params,
                            check=True, capture_output=True, text=True)
                        j = json.loads(done.stdout)
                        s = j.get("safety", {})
                        bound = s.get("bound_mm", bound)
                        runs += trials
                        x_over += s.get("trials_exceeding_bound", 0)
                        rest_over += s.get("trials_exceeding_bound_from_rest", 0)
                        x = max(x, s.get("max_excursion_mm", 0.0))
                        rest = max(rest, s.get("max_excursion_from_rest_mm", 0.0))
                        for k, v in j.get("statuses", {}).items():
                            statuses[k] = statuses.get(k, 0) + v
                        worst.append((s.get("max_excursion_from_rest_mm", 0.0), s.get("max_excursion_mm", 0.0),
                                      "%s %s %s/%s %s" % (robot[:-5], preset, w, st, cal)))
        total["runs"] += runs
        total["x_over"] += x_over
        total["rest_over"] += rest_over
        print("%-19s %4d runs: worst from rest %.2f mm (%d over the bound %s mm), worst X %.2f mm (%d over)" %
              (preset, runs, rest, rest_over, bound, x, x_over))
    print("all %d runs: %d over the bound from rest, %d with X over it; statuses %s" %
          (total["runs"], total["rest_over"], total["x_over"],
           ", ".join("%d %s" % (v, k) for k, v in sorted(statuses.items()))))
    worst.sort(reverse=True)
    print("worst from rest: " + "; ".join("%.2f mm (X %.2f) %s" % w for w in worst[:3]))


if __name__ == "__main__":
    main(sys.argv[1:])
