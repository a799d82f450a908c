"""Surge fronts of the dam-break runs against the published curves, and still water.

usage:
  python3 validation/dambreak_check.py ko OUT_DIR            Koshizuka & Oka column (dambreak_ko.toml)
  python3 validation/dambreak_check.py paper OUT_DIR [OUT_FIXED]   the paper's dam break (dambreak.toml)
  python3 validation/dambreak_check.py still OUT_DIR SPACING  still water (hydrostatic_water.toml)

Fronts come from the `front` column of OUT_DIR/probes.csv (largest x of water with water
behind it), in the non-dimensional form Z = x / a, T = t sqrt(2 g / a) of the experiments,
a the initial column width. Reference data: validation/data/ (sources in docs/REFERENCES.md).
"""
import csv, math, os, sys

G = 9.81
DATA = os.path.join(os.path.dirname(__file__), "data")


def series(out, column):
    rows = list(csv.DictReader(open(os.path.join(out, "probes.csv"))))
    return [float(r["time"]) for r in rows], [float(r[column]) for r in rows]


def at(ts, fs, t):
    for k in range(1, len(ts)):
        if ts[k] >= t:
            a = (t - ts[k - 1]) / (ts[k] - ts[k - 1])
            return fs[k - 1] + a * (fs[k] - fs[k - 1])
    return float("nan")


def reference(name):
    rows = list(csv.DictReader(open(os.path.join(DATA, name))))
    return [(float(r["T"]), float(r["Z"])) for r in rows]


def compare(out, width, name, t_max, x_end=float("inf")):
    """Prints the deviation at each reference point up to T = t_max while the front has not
    reached the end wall at x_end."""
    ts, fs = series(out, "front")
    scale = math.sqrt(2 * G / width)
    worst = 0.0
    print("%s: T, Z_ref, Z_sim, deviation" % name)
    for T, Z in reference(name):
        if T > t_max or T / scale > ts[-1]:
            continue
        z = at(ts, fs, T / scale) / width
        if z * width >= x_end - 0.05:
            break
        dev = (z - Z) / Z
        worst = max(worst, abs(dev))
        print("  %.3f %.3f %.3f %+.1f%%" % (T, Z, z, 100 * dev))
    print("  largest deviation %.1f%%" % (100 * worst))


def steps_of(out):
    import json
    return json.load(open(os.path.join(out, "run.json")))["steps"]


mode, out = sys.argv[1], sys.argv[2]
if mode == "ko":
    for name in ("koshizuka_oka_1996_exp_surge.csv", "koshizuka_oka_1996_mps_surge.csv"):
        compare(out, 0.146, name, 3.0)
elif mode == "paper":
    # Martin & Moyce's columns are sqrt(2) times higher than wide; the paper's is half as
    # high as wide, so its front is slower in these units: reported, not expected to agree.
    for name in ("martin_moyce_1952_n2_2_a2.25in.csv", "martin_moyce_1952_n2_2_a1.125in.csv"):
        compare(out, 2.0, name, 10.0, x_end=5.366)
    ts, fs = series(out, "front")
    hit = next((t for t, f in zip(ts, fs) if f >= 5.366 - 0.02), None)
    print("front reaches the right wall (x >= 5.346 m) at t = %s s" % hit)
    for col in ("p_wall_0.1", "p_wall_0.3", "p_wall_0.6"):
        t2, p = series(out, col)
        peak = max((v, t) for v, t in zip(p, t2) if v == v)
        print("%s: peak %.0f Pa at t = %.3f s (rho g H = %.0f Pa)" % (col, peak[0], peak[1], 1000 * G))
    if len(sys.argv) > 3:
        fixed = sys.argv[3]
        tf, ff = series(fixed, "front")
        print("adaptive %d steps, fixed %d steps to the end" % (steps_of(out), steps_of(fixed)))
        for t in (0.3, 0.5, 0.7):
            a, b = at(ts, fs, t), at(tf, ff, t)
            print("  front at t = %.1f s: adaptive %.4f m, fixed %.4f m (%+.2f%%)" % (t, a, b, 100 * (a - b) / b))
elif mode == "still":
    dx = float(sys.argv[3])
    rows = [r for r in csv.DictReader(open(os.path.join(out, "final.csv"))) if r["kind"] == "water"]
    H = 0.5
    errs = [(float(r["p"]) - 1000 * G * (H - float(r["y"]))) / (1000 * G * H)
            for r in rows if float(r["y"]) < H - 3 * dx]
    print("water particles %d, below the top three layers %d" % (len(rows), len(errs)))
    print("RMS (p - rho g d)/(rho g H) = %.3f%%, max %.3f%%" % (
        100 * math.sqrt(sum(e * e for e in errs) / len(errs)), 100 * max(abs(e) for e in errs)))
    cols = {}
    for r in rows:
        c = int(float(r["x"]) / dx)
        cols[c] = max(cols.get(c, -1.0), float(r["y"]))
    print("free surface: highest particle per column between %.5f and %.5f m (%.2f spacings)" % (
        min(cols.values()), max(cols.values()), (max(cols.values()) - min(cols.values())) / dx))
    inside = all(0 <= float(r["x"]) <= 1.0 and float(r["y"]) >= 0 for r in rows)
    print("all water inside the tank:", inside)
else:
    sys.exit(__doc__)
