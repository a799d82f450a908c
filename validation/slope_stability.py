"""Factor of safety of a cohesive-frictional slope by shear-strength reduction, against Bishop's
simplified method (scenes/slope_stability.toml).

usage:
  python validation/slope_stability.py run OUT_DIR SPACING F [F ...]   trials at these factors
  python validation/slope_stability.py report OUT_DIR [PNG]             table, FoS, figure

The slope (10 cm high at 45 degrees on a 10 cm foundation, c = 500 Pa, phi = 20 degrees,
rho = 2040 kg/m^3) settles once at its own strength (OUT_DIR/dxSPACING/base/settled.bin). Each
trial starts from that state with the strength divided by F, c/F and atan(tan(phi)/F), and runs
0.3 s without the settling's damping (Bui et al. 2011 reduce the strength the same way); the
crest's edge (the probe `crest_edge_x`) moves horizontally by d(F). A stable slope only
readjusts (d well under a spacing); one that fails slides, d growing with F. The factor of
safety is where the line through the failed trials (d above a fifth of a spacing) reaches 0.

Bishop's simplified method (circles through the crest and the toe region, entry and exit inside
the domain, above the rigid floor; a grid of centres and radii refined by pattern search):
- on the nominal Mohr-Coulomb strength (c, phi);
- on the model's own: the plane-strain Drucker-Prager cone without dilatancy is, in the plane,
  Mohr-Coulomb with sin(phi_e) = 3 alpha and c_e cos(phi_e) = k (alpha = tan(phi)/sqrt(9 + 12
  tan^2 phi), k = 3 c / sqrt(9 + 12 tan^2 phi)); its factor is the F at which the reduced
  strength's equivalent has Bishop's factor 1.
`report` needs numpy; its figure needs matplotlib.
"""
import json, math, os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from vtu import read_vtu

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE = os.path.join(ROOT, "scenes", "slope_stability.toml")
SURFACE = [(0.0, 0.2), (0.2, 0.2), (0.3, 0.1), (0.6, 0.1)]
C, PHI, RHO, G = 500.0, 20.0, 2040.0, 9.81
END = 0.3


def surface_at(x):
    """The height of the initial surface at x, m."""
    for (x0, y0), (x1, y1) in zip(SURFACE, SURFACE[1:]):
        if x <= x1:
            return y0 + (y1 - y0) * (max(x, x0) - x0) / (x1 - x0)
    return SURFACE[-1][1]


def tisphi(out, sets):
    binary = os.environ.get("TISPHI", os.path.join(ROOT, "target", "release", "tisphi"))
    cmd = [binary, "run", SCENE, "--out", out, "--quiet", "--threads", "1"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True)


def reduced(F):
    """The strength divided by F: (c / F, atan(tan(phi) / F) in degrees)."""
    return C / F, math.degrees(math.atan(math.tan(math.radians(PHI)) / F))


def run(out, dx, factors):
    base = os.path.join(out, "dx%g" % dx, "base")
    if not os.path.exists(os.path.join(base, "settled.bin")):
        tisphi(base, ["simulation.spacing=%r" % dx, "simulation.end_time=0.001"])
    for F in factors:
        case = os.path.join(out, "dx%g" % dx, "F%g" % F)
        if os.path.exists(os.path.join(case, "run.json")):
            continue
        c, phi = reduced(F)
        tisphi(case, ["simulation.spacing=%r" % dx, "settling.enabled=false",
                      "simulation.start_from=" + os.path.join(os.path.abspath(base), "settled.bin"),
                      "materials.soil.cohesion=%r" % c, "materials.soil.friction_angle=%r" % phi,
                      "simulation.end_time=%r" % END])


def crest_displacement(case):
    rows = list(csvrows(os.path.join(case, "probes.csv")))
    return abs(float(rows[-1]["crest_edge_x"]) - float(rows[0]["crest_edge_x"]))


def csvrows(path):
    import csv
    return csv.DictReader(open(path))


# --- Bishop's simplified method ------------------------------------------------------------
def bishop(c, phi, xc, yc, R, n=200):
    """Bishop's factor of the circle (xc, yc, R) for a slope facing +x, or None if the circle
    does not cut one contiguous mass inside the domain above the floor."""
    import numpy as np
    xs = np.linspace(SURFACE[0][0], SURFACE[-1][0], 4001)
    ys = np.interp(xs, *zip(*SURFACE))
    below = yc - np.sqrt(np.maximum(R * R - (xs - xc) ** 2, 0))
    idx = np.where((np.abs(xs - xc) < R) & (below < ys))[0]
    if len(idx) < 2 or (np.diff(idx) != 1).any() or idx[0] == 0 or idx[-1] == len(xs) - 1:
        return None
    x0, x1 = xs[idx[0]], xs[idx[-1]]
    xm = x0 + (np.arange(n) + 0.5) * (x1 - x0) / n
    b = (x1 - x0) / n
    yb = yc - np.sqrt(R * R - (xm - xc) ** 2)
    if (yb < 0).any():
        return None
    W = RHO * G * b * np.maximum(np.interp(xm, *zip(*SURFACE)) - yb, 0)
    sa = (xc - xm) / R
    ca = np.sqrt(1 - sa * sa)
    tp = math.tan(math.radians(phi))
    drive = (W * sa).sum()
    if drive <= 0:
        return None
    F = 1.0
    for _ in range(200):
        Fn = ((c * b + W * tp) / (ca + sa * tp / F)).sum() / drive
        if abs(Fn - F) < 1e-12:
            break
        F = Fn
    return F


def critical_circle(c, phi, start=None):
    """The smallest Bishop factor over circles and its circle (xc, yc, R): a grid of circles,
    then a pattern search from the best (or from the circle `start`)."""
    import numpy as np
    best = (math.inf, None)
    if start is not None:
        best = (bishop(c, phi, *start), start)
    else:
        for xc in np.linspace(0.15, 0.5, 36):
            for yc in np.linspace(0.21, 0.6, 40):
                for R in np.linspace(0.03, 0.6, 58):
                    F = bishop(c, phi, xc, yc, R, 100)
                    if F is not None and F < best[0]:
                        best = (F, (xc, yc, R))
    F, (xc, yc, R) = best
    for step in (0.01, 0.003, 0.001, 0.0003, 0.0001):
        moved = True
        while moved:
            moved = False
            for d in ((step, 0, 0), (-step, 0, 0), (0, step, 0), (0, -step, 0), (0, 0, step), (0, 0, -step)):
                f = bishop(c, phi, xc + d[0], yc + d[1], R + d[2])
                if f is not None and f < F - 1e-12:
                    F, xc, yc, R, moved = f, xc + d[0], yc + d[1], R + d[2], True
    return F, (xc, yc, R)


def equivalent(c, phi):
    """The Mohr-Coulomb strength (c_e, phi_e) of the plane-strain Drucker-Prager cone."""
    t = math.tan(math.radians(phi))
    root = math.sqrt(9 + 12 * t * t)
    phi_e = math.asin(3 * t / root)
    return 3 * c / root / math.cos(phi_e), math.degrees(phi_e)


def model_factor(circle):
    """The F at which the equivalent of the strength reduced by F has Bishop's factor 1 (the
    critical circle searched from `circle`, the nominal strength's)."""
    lo, hi = 1.0, 4.0
    for _ in range(16):
        F = 0.5 * (lo + hi)
        if critical_circle(*equivalent(*reduced(F)), start=circle)[0] > 1.0:
            lo = F
        else:
            hi = F
    return 0.5 * (lo + hi)


def report(out, png=None):
    rows = {}
    for d in sorted(os.listdir(out)):
        if not d.startswith("dx"):
            continue
        dx = float(d[2:])
        trials = sorted((float(f[1:]), crest_displacement(os.path.join(out, d, f)))
                        for f in os.listdir(os.path.join(out, d))
                        if f.startswith("F") and os.path.exists(os.path.join(out, d, f, "run.json")))
        failed = [(F, u) for F, u in trials if u > 0.2 * dx]
        fos = None
        if len(failed) >= 2:
            n = len(failed)
            mf, mu = sum(F for F, _ in failed) / n, sum(u for _, u in failed) / n
            slope = sum((F - mf) * (u - mu) for F, u in failed) / sum((F - mf) ** 2 for F, _ in failed)
            fos = mf - mu / slope
        rows[dx] = dict(trials=trials, fos=fos)
    nominal, circle = critical_circle(C, PHI)
    own = model_factor(circle)
    print("Bishop, nominal c = %g Pa, phi = %g deg: F = %.4f, circle centre (%.4f, %.4f), R = %.4f"
          % (C, PHI, nominal, *circle))
    print("Bishop on the model's equivalent Mohr-Coulomb strength: F = %.4f" % own)
    print("| dx (m) | crest displacement in %.1f s (mm) at F = ... | strength reduction FoS | against Bishop (nominal / model's) |" % END)
    print("|---|---|---|---|")
    for dx, r in sorted(rows.items(), reverse=True):
        trials = ", ".join("%g: %.2f" % (F, 1e3 * u) for F, u in r["trials"])
        fos = r["fos"]
        print("| %g | %s | %s | %s |" % (dx, trials, "%.3f" % fos if fos else "-",
              "%+.1f%% / %+.1f%%" % (100 * (fos / nominal - 1), 100 * (fos / own - 1)) if fos else "-"))
    json.dump(dict(rows={str(k): v for k, v in rows.items()}, bishop=nominal, circle=circle,
                   bishop_model=own), open(os.path.join(out, "slope_stability.json"), "w"), indent=1)
    if png:
        figure(out, rows, circle, png)


def figure(out, rows, circle, png):
    """The plastic strain of the finest spacing's first failed trial, and Bishop's circle."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    dx = min(rows)
    failed = [F for F, u in rows[dx]["trials"] if u > 0.2 * dx]
    case = os.path.join(out, "dx%g" % dx, "F%g" % failed[0])
    frames = sorted(f for f in os.listdir(case) if f.endswith(".vtu"))
    f = read_vtu(os.path.join(case, frames[-1]))
    pts = [(x, e) for x, e, k in zip(f["Points"], f["eps_p"], f["kind"]) if k == 0]
    fig, ax = plt.subplots(figsize=(8, 3.6))
    sc = ax.scatter([p[0][0] for p in pts], [p[0][1] for p in pts], c=[max(p[1], 1e-5) for p in pts],
                    s=4, cmap="viridis", norm=matplotlib.colors.LogNorm(1e-4, 1e-1))
    xc, yc, R = circle
    t = [i / 200 * 2 * math.pi for i in range(201)]
    arc = [(xc + R * math.cos(a), yc + R * math.sin(a)) for a in t]
    arc = [(x, y) for x, y in arc if y < yc and 0 <= x <= 0.6 and y <= surface_at(x) + 1e-3]
    ax.plot([p[0] for p in arc], [p[1] for p in arc], "r-", lw=1.5, label="Bishop's critical circle")
    ax.plot(*zip(*SURFACE), "k--", lw=0.8, label="initial surface")
    ax.set_aspect("equal"); ax.set_xlim(0, 0.6); ax.set_ylim(0, 0.24)
    ax.set_xlabel("x (m)"); ax.set_ylabel("y (m)")
    ax.set_title("accumulated plastic strain at %.1f s, F = %g, dx = %g m" % (END, failed[0], dx))
    fig.colorbar(sc, ax=ax, label="eps_p")
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout(); fig.savefig(png, dpi=120)


if __name__ == "__main__":
    if sys.argv[1] == "run":
        run(sys.argv[2], float(sys.argv[3]), [float(f) for f in sys.argv[4:]])
    else:
        report(sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)
