#!/usr/bin/env python3
"""Writes the random robots the golden comparison runs on (tests/golden/scenarios/random-N.json).

Seeded, so the files are reproducible; they are checked in and only regenerated on purpose.
Each robot has a rotated base, a non-orthogonal scaled stage with execution error, a rotated
passive arm, an off-axis needle, a rotated sensor and one of the tracker presets; the plan is
the needle pointed at a random reachable alignment (start and plan chosen so the run has work).
"""
import json, math, random, sys

def rot(axis, ang):
    return {"axis": axis, "angle_deg": ang}

def unit(v):
    n = math.sqrt(sum(x * x for x in v))
    return [x / n for x in v]

def make(i):
    r = random.Random(1000 + i)
    u = lambda a, b: round(r.uniform(a, b), 3)
    axes = [[1, u(-0.2, 0.2), u(-0.2, 0.2)], [u(-0.3, 0.3), 1, u(-0.2, 0.2)],
            [u(-0.2, 0.2), u(-0.3, 0.3), 1]]
    tracker = ["fob-2004", "aurora-6dof", "polaris-vega"][i % 3]
    return {
        "name": "random-%d" % i,
        "seed": 100 + i,
        "robot": {
            "base": {"translation_mm": [u(-100, 100), u(-100, 100), u(-50, 50)],
                     "rotation": rot([u(-1, 1), u(-1, 1), 1], u(-40, 40))},
            "stage": {"axes": axes, "scale": [u(0.9, 1.1), u(0.9, 1.1), u(0.9, 1.1)],
                      "limits_mm": [[-200, 200], [-200, 200], [-200, 200]],
                      "execution_error": [0.0, 0.005, 0.01][i % 3],
                      "start_mm": [u(-20, 20), u(-20, 20), u(-20, 20)]},
            "passive_arm": {"translation_mm": [u(-40, 40), u(-40, 40), u(-150, -50)],
                            "rotation": rot([1, u(-0.5, 0.5), u(-0.5, 0.5)], u(-30, 30))},
            "rotation_stage": {"limits_deg": {"alpha": [-90, 90], "beta": [-90, 90]},
                               "scale": [u(0.95, 1.05), u(0.95, 1.05)],
                               "execution_error": [0.0, 0.005, 0.01][i % 3],
                               "start_deg": {"alpha": u(-30, 30), "beta": u(-30, 30)}},
            "needle": {"tip_mm": [u(-8, 8), u(-8, 8), u(-60, -30)],
                       "base_mm": [u(-8, 8), u(-8, 8), u(40, 70)]},
            "sensor": {"translation_mm": [u(-30, 30), u(-30, 30), u(0, 40)],
                       "rotation": rot([u(-1, 1), 1, u(-1, 1)], u(-90, 90))},
            "insertion": {"limits_mm": [0, 150], "scale": u(0.97, 1.03)},
            "step_time_s": 0.04,
        },
        "tracker": {"preset": tracker},
        # Plan filled in by the golden script's helper from the robot's own geometry: the
        # entry below the tip, the target deeper along a direction tilted from the start axis.
        "plan": None,
    }


def mat(axis, ang):
    x, y, z = unit(axis); c, s = math.cos(math.radians(ang)), math.sin(math.radians(ang)); C = 1 - c
    return [[c + x*x*C, x*y*C - z*s, x*z*C + y*s], [y*x*C + z*s, c + y*y*C, y*z*C - x*s],
            [z*x*C - y*s, z*y*C + x*s, c + z*z*C]]

def mv(m, v): return [sum(m[i][k] * v[k] for k in range(3)) for i in range(3)]
def mm(a, b): return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
def add(a, b): return [x + y for x, y in zip(a, b)]
def sub(a, b): return [x - y for x, y in zip(a, b)]
def cross(a, b): return [a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0]]

def start_needle(s):
    """True tip and unit axis (base to tip) at the start, in the tracker frame (contract FK)."""
    rb = s["robot"]
    Rb = mat(rb["base"]["rotation"]["axis"], rb["base"]["rotation"]["angle_deg"])
    tb = rb["base"]["translation_mm"]
    st = rb["stage"]
    Sq = [0.0, 0.0, 0.0]
    for a, sc, q in zip(st["axes"], st["scale"], st["start_mm"]):
        Sq = add(Sq, [sc * q * x for x in unit(a)])
    Ra = mat(rb["passive_arm"]["rotation"]["axis"], rb["passive_arm"]["rotation"]["angle_deg"])
    ta = rb["passive_arm"]["translation_mm"]
    al, be = rb["rotation_stage"]["start_deg"]["alpha"], rb["rotation_stage"]["start_deg"]["beta"]
    R = mm(mm(Rb, Ra), mm(mat([1, 0, 0], al), mat([0, 1, 0], be)))
    origin = add(tb, mv(Rb, add(Sq, ta)))
    tip = add(origin, mv(R, rb["needle"]["tip_mm"]))
    base = add(origin, mv(R, rb["needle"]["base_mm"]))
    return tip, unit(sub(tip, base))

def with_plan(s, i):
    r = random.Random(2000 + i)
    tip, ax = start_needle(s)
    # A direction tilted 15-35 deg from the start axis about a random perpendicular axis.
    perp = unit(cross(ax, [r.uniform(-1, 1), r.uniform(-1, 1), r.uniform(-1, 1)]))
    d = mv(mat(perp, r.uniform(15, 35)), ax)
    entry = add(add(tip, [r.uniform(-20, 20), r.uniform(-20, 20), r.uniform(-20, 20)]),
                [30 * x for x in ax])
    target = add(entry, [80 * x for x in d])
    s["plan"] = {"entry_mm": [round(x, 3) for x in entry], "target_mm": [round(x, 3) for x in target]}
    return s

def needle_axis(s, alpha, beta):
    """The true needle axis (base to tip, tracker frame) at true rotation-stage angles."""
    rb = s["robot"]
    st = rb["rotation_stage"]["start_deg"]
    saved = (st["alpha"], st["beta"])
    st["alpha"], st["beta"] = alpha, beta
    _, ax = start_needle(s)
    st["alpha"], st["beta"] = saved
    return ax

def angle_deg(a, b):
    return math.degrees(math.atan2(math.sqrt(sum(x * x for x in cross(a, b))),
                                   sum(x * y for x, y in zip(a, b))))

def with_misalignment(s, i, lo, hi):
    """The plan's path along the needle axis at a reachable pair of rotation-stage angles
    (within the limits less 5 deg) whose axis is lo..hi deg from the start axis: the initial
    misalignment is drawn uniformly from [lo, hi]."""
    r = random.Random(3000 + i)
    tip, ax = start_needle(s)
    rs = s["robot"]["rotation_stage"]
    a0, b0 = rs["start_deg"]["alpha"], rs["start_deg"]["beta"]
    lim = rs["limits_deg"]
    lo_a, hi_a = lim["alpha"][0] + 5, lim["alpha"][1] - 5
    lo_b, hi_b = lim["beta"][0] + 5, lim["beta"][1] - 5
    want = r.uniform(lo, hi)
    for _ in range(1000):
        phi = r.uniform(0, 2 * math.pi)
        da, db = math.cos(phi), math.sin(phi)
        # The longest joint-space ray from the start in direction phi within the limits.
        tmax = min((hi_a - a0) / da if da > 0 else (lo_a - a0) / da if da < 0 else 1e9,
                   (hi_b - b0) / db if db > 0 else (lo_b - b0) / db if db < 0 else 1e9)
        f = lambda t: angle_deg(ax, needle_axis(s, a0 + t * da, b0 + t * db)) - want
        if f(tmax) < 0:
            continue
        t0, t1 = 0.0, tmax
        for _ in range(60):
            tm = 0.5 * (t0 + t1)
            if f(tm) < 0:
                t0 = tm
            else:
                t1 = tm
        d = needle_axis(s, a0 + t1 * da, b0 + t1 * db)
        break
    else:
        sys.exit("make_random_scenarios: no reachable direction %.1f deg from the start of robot %d"
                 % (want, i))
    entry = add(add(tip, [r.uniform(-20, 20), r.uniform(-20, 20), r.uniform(-20, 20)]),
                [30 * x for x in ax])
    # The skin is the plane through the entry perpendicular to the path: the start tip stays
    # clear of it by more than a large rotation swings the tip (the needle is well away from
    # the patient at the start, whatever the misalignment).
    clearance = 40 + 100 * math.sin(math.radians(angle_deg(ax, d)))
    ahead = sum(x * y for x, y in zip(sub(entry, tip), d))
    if ahead < clearance:
        entry = add(entry, [(clearance - ahead) * x for x in d])
    target = add(entry, [80 * x for x in d])
    s["plan"] = {"entry_mm": [round(x, 3) for x in entry], "target_mm": [round(x, 3) for x in target]}
    return s, angle_deg(ax, d)

def vary(s, i, beta, preset):
    """Study options on top of make(i): a large |beta| start (the alpha lever changes with beta)
    and a tracker preset. Own seed, so make(i) stays as is when they are not given."""
    r = random.Random(7000 + i)
    if beta:
        s["robot"]["rotation_stage"]["start_deg"]["beta"] = round(r.choice([-1, 1]) * r.uniform(*beta), 3)
    if preset:
        s["tracker"] = {"preset": preset}
    return s

USAGE = """usage: make_random_scenarios.py [OUT_DIR] [--indices A-B] [--misalignment-deg LO HI]
                                 [--start-beta LO HI] [--preset NAME]

Without options: the checked-in robots random-1..3 (plans tilted 15-35 deg from the start).
--indices A-B          write random-A .. random-B instead (use indices far from the checked-in
                       ones, e.g. 5000-5015, for robots the controller was never tuned on)
--misalignment-deg LO HI
                       the plan's path along a reachable needle axis whose angle from the start
                       axis is drawn uniformly from [LO, HI] deg (0 <= LO <= HI <= 85); each
                       robot's angle is written to OUT_DIR/misalignment.csv
--start-beta LO HI     start beta of random sign with |beta| drawn from [LO, HI] deg
                       (0 <= LO <= HI <= 85; the alpha lever changes with beta)
--preset NAME          every robot's tracker preset (default: cycles fob/aurora/polaris)"""

if __name__ == "__main__":
    args = sys.argv[1:]
    out, indices, mis, beta, preset = ".", (1, 2, 3), None, None, None
    try:
        while args:
            a = args.pop(0)
            if a == "--indices":
                lo_i, hi_i = (int(x) for x in args.pop(0).split("-"))
                if not 0 <= lo_i <= hi_i:
                    raise ValueError("--indices: A-B with 0 <= A <= B")
                indices = range(lo_i, hi_i + 1)
            elif a == "--misalignment-deg":
                mis = (float(args.pop(0)), float(args.pop(0)))
                if not 0 <= mis[0] <= mis[1] <= 85:
                    raise ValueError("--misalignment-deg: LO HI with 0 <= LO <= HI <= 85")
            elif a == "--start-beta":
                beta = (float(args.pop(0)), float(args.pop(0)))
                if not 0 <= beta[0] <= beta[1] <= 85:
                    raise ValueError("--start-beta: LO HI with 0 <= LO <= HI <= 85")
            elif a == "--preset":
                preset = args.pop(0)
            elif a in ("-h", "--help"):
                print(USAGE)
                sys.exit(0)
            elif a.startswith("-"):
                raise ValueError("unknown option " + a)
            else:
                out = a
    except (ValueError, IndexError) as e:
        sys.exit("make_random_scenarios: %s\n%s" % (e or "missing value", USAGE))
    rows = []
    for i in indices:
        s = vary(make(i), i, beta, preset)
        if mis is None:
            s = with_plan(s, i)
        else:
            s, angle = with_misalignment(s, i, *mis)
            rows.append("random-%d.json,%.3f\n" % (i, angle))
        with open("%s/random-%d.json" % (out, i), "w") as f:
            json.dump(s, f, indent=2)
            f.write("\n")
    if rows:
        with open("%s/misalignment.csv" % out, "w") as f:
            f.write("scenario,initial_misalignment_deg\n" + "".join(rows))
