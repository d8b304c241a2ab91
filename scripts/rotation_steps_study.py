#!/usr/bin/env python3
"""Rotation commands of a workflow/strategy on random robots with large initial misalignments.

    scripts/rotation_steps_study.py VRCM [--indices A-B] [--misalignment-deg LO HI]
                                    [--preset NAME] [--trials N] [--workflow W ...] [--strategy S]
                                    [--param K=V ...]

Generates never-seen robots with tests/golden/make_random_scenarios.py (default indices
5000-5023, initial misalignment uniform in 0-80 deg) into a temporary folder, runs `vrcm
montecarlo --trials N --threads 2 --csv` on each and pools the per-trial rows: rotation commands
(every one counts, probes included) median / p95 / max, and the median angle error and target
displacement of the runs that ended ok, per workflow, and the per-robot worst case; for Virtual
RCM phases also the worst true tip excursion from the entry (`X`) and from rest, against the
bound (`vrcm montecarlo --json`'s "safety"). --preset gives every robot that tracker preset (the
generator's default cycles fob-2004 / aurora-6dof / polaris-vega).
"""
import json
import csv, os, statistics, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
GEN = os.path.join(HERE, "..", "tests", "golden", "make_random_scenarios.py")


def pct(v, q):
    v = sorted(v)
    if not v:
        return float("nan")
    k = (len(v) - 1) * q
    i = int(k)
    return v[i] + (v[min(i + 1, len(v) - 1)] - v[i]) * (k - i)


def main(argv):
    if not argv or argv[0].startswith("-"):
        sys.exit(__doc__)
    vrcm, args = os.path.abspath(argv[0]), argv[1:]
    indices, mis, trials, workflows, strategy, params = "5000-5023", ["0", "80"], 20, [], "jacobian", []
    preset = []
    while args:
        a = args.pop(0)
        if a == "--indices": indices = args.pop(0)
        elif a == "--misalignment-deg": mis = [args.pop(0), args.pop(0)]
        elif a == "--trials": trials = int(args.pop(0))
        elif a == "--workflow": workflows.append(args.pop(0))
        elif a == "--strategy": strategy = args.pop(0)
        elif a == "--param": params += ["--param", args.pop(0)]
        elif a == "--preset": preset = ["--preset", args.pop(0)]
        else: sys.exit("rotation_steps_study: unknown option %s\n%s" % (a, __doc__))
    workflows = workflows or ["hybrid", "align-move"]
    tmp = tempfile.mkdtemp(prefix="vrcm-rotsteps-")
    subprocess.run([sys.executable, GEN, tmp, "--indices", indices, "--misalignment-deg"] + mis + preset,
                   check=True)
    with open(os.path.join(tmp, "misalignment.csv")) as f:
        robots = [(r["scenario"], float(r["initial_misalignment_deg"])) for r in csv.DictReader(f)]
    print("%d robots (make_random_scenarios.py --indices %s --misalignment-deg %s %s%s), %d trials each, "
          "strategy %s %s" % (len(robots), indices, mis[0], mis[1], "".join(" " + p for p in preset), trials,
                              strategy, " ".join(params)))
    for w in workflows:
        rot, ang, td, bad, worst = [], [], [], 0, []
        x, rest, over, bound = 0.0, 0.0, 0, None
        for name, m in robots:
            out = os.path.join(tmp, "%s-%s.csv" % (name, w))
            done = subprocess.run([vrcm, "montecarlo", "--scenario", os.path.join(tmp, name), "--trials",
                                   str(trials), "--workflow", w, "--strategy", strategy, "--threads", "2",
                                   "--csv", out, "--png", os.path.join(tmp, "h.png"), "--json"] + params,
                                  check=True, capture_output=True, text=True)
            safety = json.loads(done.stdout).get("safety", {})
            bound = safety.get("bound_mm", bound)
            x = max(x, safety.get("max_excursion_mm", 0.0))
            rest = max(rest, safety.get("max_excursion_from_rest_mm", 0.0))
            over += safety.get("trials_exceeding_bound_from_rest", 0)
            with open(out) as f:
                rows = list(csv.DictReader(f))
            mine = [int(r["rotation"]) for r in rows]
            rot += mine
            worst.append((max(mine), statistics.median(mine), name, m))
            for r in rows:
                if r["status"] == "ok":
                    ang.append(float(r["angle_error_deg"]))
                    td.append(float(r["target_displacement_mm"]))
                else:
                    bad += 1
        print("%-10s rotation commands median %g p95 %g max %d (%d runs, %d not ok); "
              "median angle error %.4f deg, target displacement %.3f mm"
              % (w, statistics.median(rot), pct(rot, 0.95), max(rot), len(rot), bad,
                 statistics.median(ang), statistics.median(td)))
        if x > 0.0 or rest > 0.0:
            print("           worst true excursion X %.2f mm, from rest %.2f mm (bound %s mm; %d runs over it "
                  "from rest)" % (x, rest, bound, over))
        worst.sort(reverse=True)
        print("           worst robots: " + ", ".join("%s (%.1f deg) max %d median %g" % (n, m, x, md)
                                                 for x, md, n, m in worst[:3]))


if __name__ == "__main__":
    main(sys.argv[1:])
