"""The infinite slope as a tilted box (scenes/infinite_slope.toml): stands below its limit angle,
flows above it.

usage: python validation/infinite_slope.py OUT_DIR [SPACING ...]   (default spacings 0.005 0.0025)

For each spacing, runs the scene with gravity leaning theta = phi - 3 and phi + 3 degrees
(phi = 21.9) with the command-line binary (target/release/tisphi, or $TISPHI), each from its
settling stage, and reports the displacement of the middle third of the layer (x in 1/3..2/3 m,
away from the end walls) over the 0.5 s after settling: the largest and the mean, against the
spacing. The slope stands where the largest is under one spacing and flows where the mean is
over three.

The limit of the model: the Drucker-Prager cone matched to Mohr-Coulomb in plane strain
(alpha = tan(phi) / sqrt(9 + 12 tan^2 phi)) under a flow rule without dilatancy keeps s_zz = 0 at
yield, so that in the plane it is Mohr-Coulomb with sin(phi_eff) = 3 alpha: phi_eff = 21.4 degrees
for phi = 21.9. Both test angles lie 2.5-3.5 degrees from it.
"""
import json, math, os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from vtu import read_vtu

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE = os.path.join(ROOT, "scenes", "infinite_slope.toml")
PHI = 21.9
SOIL = 0


def run(out, spacing, theta):
    """Runs the scene at `spacing` with gravity leaning `theta` degrees into `out`."""
    binary = os.environ.get("TISPHI", os.path.join(ROOT, "target", "release", "tisphi"))
    g = 9.81
    sets = ["simulation.spacing=%r" % spacing,
            "simulation.gravity.0=%r" % (g * math.sin(math.radians(theta))),
            "simulation.gravity.1=%r" % (-g * math.cos(math.radians(theta)))]
    cmd = [binary, "run", SCENE, "--out", out, "--quiet", "--threads", "1"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True)


def middle_displacement(out):
    """Largest and mean displacement of the soil in the middle third, first to last frame."""
    frames = sorted(f for f in os.listdir(out) if f.endswith(".vtu"))
    a, b = read_vtu(os.path.join(out, frames[0])), read_vtu(os.path.join(out, frames[-1]))
    start = {i: x for i, x, k in zip(a["id"], a["Points"], a["kind"]) if k == SOIL}
    moved = [math.dist(x, start[i]) for i, x, k in zip(b["id"], b["Points"], b["kind"])
             if k == SOIL and 1 / 3 <= start[i][0] <= 2 / 3]
    return max(moved), sum(moved) / len(moved), len(moved)


def main():
    out = sys.argv[1]
    spacings = [float(s) for s in sys.argv[2:]] or [0.005, 0.0025]
    rows = []
    for dx in spacings:
        for theta in (PHI - 3.0, PHI + 3.0):
            case = os.path.join(out, "dx%g_theta%g" % (dx, theta))
            if not os.path.exists(os.path.join(case, "run.json")):
                run(case, dx, theta)
            largest, mean, n = middle_displacement(case)
            settling = json.load(open(os.path.join(case, "settling.json")))
            verdict = "stands" if largest < dx else ("flows" if mean > 3 * dx else "creeps")
            rows.append(dict(spacing=dx, theta=theta, largest=largest, mean=mean, particles=n,
                             settled=settling["settled"], residual=settling["residual"],
                             settling_time=settling["duration"], verdict=verdict))
    print("| dx (m) | theta (deg) | middle third: largest / mean displacement in 0.5 s (mm) | "
          "in spacings | settling: time (s), residual | verdict |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print("| %g | %.1f | %.3f / %.3f | %.3f / %.3f | %.3f, %.2e%s | %s |" % (
            r["spacing"], r["theta"], 1e3 * r["largest"], 1e3 * r["mean"],
            r["largest"] / r["spacing"], r["mean"] / r["spacing"], r["settling_time"],
            r["residual"], "" if r["settled"] else " (not below the fraction)", r["verdict"]))
    json.dump(rows, open(os.path.join(out, "infinite_slope.json"), "w"), indent=1)


if __name__ == "__main__":
    main()
