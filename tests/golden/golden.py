#!/usr/bin/env python3
"""The refactoring guard: vrcm's study outputs, recorded once, must stay bit-identical.

    golden.py record VRCM RESOURCE_DIR     writes tests/golden/expected/*.txt
    golden.py check  VRCM RESOURCE_DIR [--scenarios A,B,...]
                                           runs the same commands, compares, exits 1 on a change;
                                           with --scenarios only those scenarios' outputs (and
                                           table1's only when "table1" is listed)

It runs `vrcm run --json` (every workflow x strategy, both calibration sources, two seeds,
both heuristics where they apply), `vrcm calibrate pivot|spin|stage --json` and `--trials 5`,
`vrcm table1 --trials 5` (per-trial CSV and the printed table, every strategy), `vrcm
montecarlo --trials 50` (summary JSON and per-trial CSV, every workflow x strategy) and `vrcm
landscape` (CSV, both heuristics) on the built-in scenarios and the random robots in
tests/golden/scenarios. Fields that measure the machine rather than the method (compute time,
wall time, thread count, output paths) are dropped. The simulator is bit-deterministic, so any
other difference is a behaviour change: a refactoring must show none; a change that means to
alter behaviour re-records (`record`) and says why in its commit message.
"""
import csv, io, json, os, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
EXPECTED = os.path.join(HERE, "expected")
MACHINE_FIELDS = {"compute_time_ms", "wall_time_s", "threads", "png", "csv"}
WORKFLOWS = ["align-move", "virtual-rcm", "hybrid"]
STRATEGIES = ["fixed", "adaptive", "jacobian"]


def scenarios(resources):
    names = sorted(f[:-5] for f in os.listdir(os.path.join(resources, "scenarios")) if f.endswith(".json"))
    randoms = sorted(os.path.join(HERE, "scenarios", f) for f in os.listdir(os.path.join(HERE, "scenarios")))
    return [(n, n) for n in names] + [(os.path.basename(p)[:-5], p) for p in randoms]


def run(vrcm, args, cwd, ok_codes=(0, 1)):
    p = subprocess.run([vrcm] + args, cwd=cwd, capture_output=True, text=True,
                       env=dict(os.environ, QT_QPA_PLATFORM="offscreen"))
    if p.returncode not in ok_codes:
        sys.exit("golden: '%s' exited %d: %s" % (" ".join(args), p.returncode, p.stderr.strip()))
    return p.returncode, p.stdout


def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if k not in MACHINE_FIELDS}
    if isinstance(o, list):
        return [strip(v) for v in o]
    return o


def json_line(text):
    return json.dumps(strip(json.loads(text)), sort_keys=False)


def csv_text(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return ""
    keep = [i for i, h in enumerate(rows[0]) if h not in MACHINE_FIELDS]
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    for r in rows:
        w.writerow([r[i] for i in keep if i < len(r)])
    return out.getvalue()


def table_text(text):
    # The printed tables end with lines naming output files or wall time: machine facts.
    return "".join(l + "\n" for l in text.splitlines()
                   if not l.startswith("CSV:") and "wall" not in l and "histograms:" not in l)


def outputs(vrcm, resources, only=None):
    """Yields (section name, normalised text); `only`: the scenario names to run (None: all)."""
    tmp = tempfile.mkdtemp(prefix="vrcm-golden-")
    for name, sc in scenarios(resources):
        if only is not None and name not in only:
            continue
        lines = []
        for cal in ["simulate", "ideal"]:
            for seed in ([None, "3"] if cal == "simulate" else [None]):
                for w in WORKFLOWS:
                    for s in STRATEGIES:
                        for h in (["cross"] if w == "align-move" else ["cross", "distance"]):
                            if h == "distance" and (seed is not None or cal == "ideal"):
                                continue
                            a = ["run", "--scenario", sc, "--workflow", w, "--strategy", s,
                                 "--calibration", cal, "--heuristic", h, "--json"]
                            if seed:
                                a += ["--seed", seed]
                            rc, out = run(vrcm, a, tmp)
                            lines.append("%s rc=%d %s" % (" ".join(a[2:] if sc == name else a[3:]), rc, json_line(out)))
        yield "run-%s" % name, "\n".join(lines) + "\n"

        lines = []
        for kind in ["pivot", "spin", "stage"]:
            rc, out = run(vrcm, ["calibrate", kind, "--scenario", sc, "--json"], tmp)
            lines.append("%s rc=%d %s" % (kind, rc, json_line(out) if out.strip() else ""))
            rc, out = run(vrcm, ["calibrate", kind, "--scenario", sc, "--trials", "5"], tmp)
            lines.append("%s --trials 5 rc=%d\n%s" % (kind, rc, out.rstrip("\n")))
        yield "calibrate-%s" % name, "\n".join(lines) + "\n"

        text = ""
        for w in WORKFLOWS:
            for s in STRATEGIES:
                c = os.path.join(tmp, "mc.csv")
                rc, out = run(vrcm, ["montecarlo", "--scenario", sc, "--trials", "50", "--workflow", w,
                                     "--strategy", s, "--threads", "2", "--json", "--csv", c,
                                     "--png", os.path.join(tmp, "mc.png")], tmp)
                text += "## %s %s rc=%d %s\n%s" % (w, s, rc, json_line(out), csv_text(c))
        yield "montecarlo-%s" % name, text

        text = ""
        for h in ["cross", "distance"]:
            c = os.path.join(tmp, "land.csv")
            run(vrcm, ["landscape", "--scenario", sc, "--heuristic", h, "--step", "10", "--csv", c,
                       "--png", os.path.join(tmp, "l.png"), "--sweep-png", os.path.join(tmp, "s.png")], tmp)
            text += "## %s\n%s" % (h, csv_text(c))
        yield "landscape-%s" % name, text

    if only is not None and "table1" not in only:
        return
    for s in STRATEGIES:
        c = os.path.join(tmp, "t1.csv")
        rc, out = run(vrcm, ["table1", "--strategy", s, "--trials", "5", "--threads", "2", "--csv", c], tmp)
        yield "table1-%s" % s, "rc=%d\n%s## csv\n%s" % (rc, table_text(out), csv_text(c))


def main():
    args = sys.argv[1:]
    only = None
    if len(args) == 5 and args[0] == "check" and args[3] == "--scenarios":
        only = set(x for x in args[4].split(",") if x)
        known = set(n for n, _ in scenarios(args[2])) | {"table1"}
        if not only or not only <= known:
            sys.exit("golden: --scenarios: unknown %s (known: %s)" %
                     (", ".join(sorted(only - known)) or "(none given)", ", ".join(sorted(known))))
        args = args[:3]
    if len(args) != 3 or args[0] not in ("record", "check"):
        sys.exit(__doc__)
    mode, vrcm, resources = args[0], os.path.abspath(args[1]), args[2]
    os.makedirs(EXPECTED, exist_ok=True)
    seen, changed = set(), []
    for name, text in outputs(vrcm, resources, only):
        path = os.path.join(EXPECTED, name + ".txt")
        seen.add(name + ".txt")
        if mode == "record":
            with open(path, "w") as f:
                f.write(text)
            continue
        if not os.path.exists(path):
            changed.append("%s: no recorded output (run golden.py record)" % name)
            continue
        old = open(path).read()
        if old != text:
            a, b = old.splitlines(), text.splitlines()
            i = next((k for k in range(min(len(a), len(b))) if a[k] != b[k]), min(len(a), len(b)))
            changed.append("%s line %d:\n  recorded: %s\n  now:      %s" %
                           (name, i + 1, a[i] if i < len(a) else "<end>", b[i] if i < len(b) else "<end>"))
    if mode == "record":
        for f in os.listdir(EXPECTED):
            if f not in seen:
                os.remove(os.path.join(EXPECTED, f))
        print("golden: recorded %d outputs in %s" % (len(seen), EXPECTED))
        return
    if changed:
        print("golden: %d of %d outputs changed (a refactoring must change none):" % (len(changed), len(seen)))
        for c in changed:
            print(c)
        sys.exit(1)
    print("golden: all %d outputs identical%s" % (len(seen), "" if only is None else
                                                   " (scenarios %s)" % ",".join(sorted(only))))


if __name__ == "__main__":
    main()
