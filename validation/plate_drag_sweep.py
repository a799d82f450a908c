"""Horizontal plate drag at several speeds (scenes/plate_drag.toml) and the resistive-force fit
F = K |z| + lambda rho A v^2 (Schiebel et al. 2020; tiSPHi paper, Fig. 6: K = 580, lambda = 1.1).

usage (with the Python package and its study extra: pip install './crates/tisphi-python[study]'):
  python validation/plate_drag_sweep.py run OUT_DIR [SPACING] [JOBS]   run the speeds, a study
                                                                       (tisphi.study) in OUT_DIR
  python validation/plate_drag_sweep.py fit OUT_DIR                    mean drag per speed and the fit
  python validation/plate_drag_sweep.py compare FINE_DIR COARSE_DIR    both sweeps side by side

The speeds are the cases of a study, JOBS at a time (default one per core), one thread each;
a sweep stopped half-way goes on where it stopped when run again into the same OUT_DIR, and its
table (OUT_DIR/results.csv) lists each speed's plate force and position over the last tenth.

Each run drags the plate (after a 5 ms ramp) over TRAVEL metres, and at least to the paper's
duration of 0.1 s; the drag is the mean of -fx over the steady stretch, plate displacement
between STEADY[0] and STEADY[1] (the first 0.02 m build the wedge ahead of the plate). Where the
plate would come within AHEAD metres of the right wall by the end, the bed is lengthened to keep
that much sand ahead of it (2 m/s: 0.19 m of travel in 0.1 s). With one depth the fit is linear in v^2: the intercept is K |z|, the
slope lambda rho A. rho = 900 kg/m^3 (Table 1), A = 0.016 m (the plate length in 2D), |z| = 0.03 m
(plate bottom under the surface).
"""
import csv, json, os, sys

SPEEDS = [0.05, 0.1, 0.2, 0.5, 1.0, 2.0]
RAMP = 0.005
TRAVEL = 0.06
STEADY = (0.02, 0.06)
PAPER_DURATION = 0.1
PLATE_FRONT, BED_LENGTH, AHEAD = 0.044, 0.24, 0.09
RHO, AREA, DEPTH = 900.0, 0.016, 0.03
K_PAPER, LAMBDA_PAPER = 580.0, 1.1
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def case(v, spacing):
    """The overrides of one speed's run: the bed lengthened where the plate would come within
    AHEAD of the right wall, outputs at a quarter of the run and a 400th of it."""
    end = max(PAPER_DURATION, RAMP + TRAVEL / v)
    length = round(max(BED_LENGTH, PLATE_FRONT + v * (end - RAMP / 2) + AHEAD), 2)
    return {
        "bodies.0.velocity_schedule.1.1": v,
        "simulation.spacing": spacing,
        "simulation.end_time": end,
        "domain.max.0": length,
        "blocks.0.max.0": length,
        "output.interval": end / 4,
        "output.probe_interval": min(0.0005, end / 400),
    }


def run(out, spacing, jobs):
    from tisphi import study

    s = study.Study(name=f"plate_drag_sweep_dx{spacing:g}", scene=os.path.join(ROOT, "scenes", "plate_drag.toml"),
                    cases=[case(v, spacing) for v in SPEEDS])
    for row in study.run(s, out, jobs=jobs):
        print(f"v = {row['bodies.0.velocity_schedule.1.1']}: {row['status']}"
              + (f" ({row['error']})" if row["status"] != "ok" else f", {row['steps']} steps, {row['wall_seconds']:.0f} s"))


def folder(out, v):
    """The case folder of speed `v` in the study folder `out` (or, for a sweep run before the
    sweep was a study, `out/v<speed>`)."""
    old = os.path.join(out, f"v{v}")
    if os.path.exists(os.path.join(old, "bodies.csv")) or not os.path.exists(os.path.join(out, "study.json")):
        return old
    with open(os.path.join(out, "study.json")) as f:
        cases = json.load(f)["cases"]
    for name, params in cases.items():
        if params["bodies.0.velocity_schedule.1.1"] == v:
            return os.path.join(out, "cases", name)
    return old


def mean_drag(out, v):
    rows = list(csv.DictReader(open(os.path.join(folder(out, v), "bodies.csv"))))
    x0 = float(rows[0]["x"])
    f = [-float(r["fx"]) for r in rows
         if STEADY[0] <= float(r["x"]) - x0 <= STEADY[1]]
    if not f:
        raise ValueError(f"v = {v}: the plate never reached the steady stretch")
    return sum(f) / len(f), len(f)


def paper_trend(v):
    return K_PAPER * DEPTH + LAMBDA_PAPER * RHO * AREA * v * v


def compare(fine, coarse):
    """Markdown table: each speed's drag at both spacings, the change, and the paper's trend."""
    print("| v (m/s) | coarse (N/m) | fine (N/m) | change | paper's trend (N/m) | fine against it |")
    print("|---|---|---|---|---|---|")
    for v in SPEEDS:
        have = [os.path.exists(os.path.join(folder(d, v), "bodies.csv")) for d in (fine, coarse)]
        if not all(have):
            continue
        f, _ = mean_drag(fine, v)
        c, _ = mean_drag(coarse, v)
        paper = paper_trend(v)
        print(f"| {v} | {c:.2f} | {f:.2f} | {100 * (f / c - 1):+.1f}% | {paper:.2f} "
              f"| {100 * (f / paper - 1):+.1f}% |")


def fit(out):
    points = []
    for v in SPEEDS:
        if os.path.exists(os.path.join(folder(out, v), "bodies.csv")):
            try:
                f, n = mean_drag(out, v)
            except ValueError as e:
                print(e)
                continue
            points.append((v, f, n))
    if len(points) < 2:
        print("fewer than two speeds have a steady stretch: no fit")
        return
    # Least squares F = a + b v^2.
    xs = [v * v for v, _, _ in points]
    ys = [f for _, f, _ in points]
    n = len(points)
    mx, my = sum(xs) / n, sum(ys) / n
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    a = my - b * mx
    ss_res = sum((y - (a + b * x)) ** 2 for x, y in zip(xs, ys))
    ss_tot = sum((y - my) ** 2 for y in ys)
    r2 = 1 - ss_res / ss_tot if ss_tot > 0 else float("nan")
    k, lam = a / DEPTH, b / (RHO * AREA)
    print("v [m/s]  mean drag [N/m]  samples  fit [N/m]  paper trend [N/m]  against the trend")
    for v, f, m in points:
        paper = paper_trend(v)
        print(f"{v:7.3f}  {f:15.3f}  {m:7d}  {a + b * v * v:9.3f}  {paper:17.3f}  "
              f"{100 * (f / paper - 1):+16.1f}%")
    print(f"fit: K |z| = {a:.3f} N/m -> K = {k:.0f} (paper 580), "
          f"lambda = {lam:.3f} (paper 1.1), R^2 = {r2:.4f}")
    low = [f for v, f, _ in points if v <= 0.2]
    if low:
        worst = max(abs(f / a - 1) for f in low)
        print(f"low speeds (v <= 0.2 m/s) against the depth-linear part K |z|: "
              f"largest deviation {100 * worst:.1f}%")


if __name__ == "__main__":
    mode, out = sys.argv[1], sys.argv[2]
    if mode == "compare":
        compare(out, sys.argv[3])
        sys.exit(0)
    if mode == "run":
        spacing = float(sys.argv[3]) if len(sys.argv) > 3 else 0.002
        jobs = int(sys.argv[4]) if len(sys.argv) > 4 else None
        run(out, spacing, jobs)
    fit(out)
