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

if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "."
    for i in (1, 2, 3):
        s = with_plan(make(i), i)
        with open("%s/random-%d.json" % (out, i), "w") as f:
            json.dump(s, f, indent=2)
            f.write("\n")
