"""Convergence of the granular column collapse with the spacing.

usage: python3 validation/column_collapse_convergence.py OUT_DIR:SPACING [OUT_DIR:SPACING ...]

Each OUT_DIR is a run of scenes/column_collapse.toml (final.csv, probes.csv) at SPACING, finest
last. Prints per run the run-out (where the deposit thins below THICKNESS = 10 mm, a tenth of the
column height, linear between column centres: the scene's `runout` probe), the farthest particle,
the height at the wall, the surface profile (height of the highest particle above the floor,
taken on 5 mm wide strips so that every spacing is read alike), and the mechanical energy
dissipated, E0 - E at the end over E0; then the change of each between the last two runs.
"""
import csv, math, os, sys

THICKNESS = 0.01
TANK = 0.5
STRIP = 0.005
PROFILE_X = [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35]


def measure(out, dx):
    soil = [(float(r["x"]), float(r["y"])) for r in csv.DictReader(open(os.path.join(out, "final.csv")))
            if r["kind"] == "soil"]
    ncol = int(round(TANK / dx))
    count = [0] * ncol
    for x, _ in soil:
        c = int(math.floor(x / dx))
        if 0 <= c < ncol:
            count[c] += 1
    thick = [n * dx for n in count]
    last = max(c for c in range(ncol) if thick[c] >= THICKNESS)
    nxt = thick[last + 1] if last + 1 < ncol else 0.0
    runout = (last + 0.5) * dx + dx * (thick[last] - THICKNESS) / (thick[last] - nxt)
    tip = max(x for x, _ in soil) + 0.5 * dx

    def height(x0):
        ys = [y for x, y in soil if x0 <= x < x0 + STRIP]
        return max(ys) + 0.5 * dx if ys else 0.0

    rows = list(csv.DictReader(open(os.path.join(out, "probes.csv"))))
    e = [float(r["kinetic_energy"]) + float(r["potential_energy"]) for r in rows]
    return dict(dx=dx, runout=runout, tip=tip, wall=height(0.0),
                profile=[height(x) for x in PROFILE_X], dissipated=(e[0] - e[-1]) / e[0],
                ke=float(rows[-1]["kinetic_energy"]), t=float(rows[-1]["time"]))


if __name__ == "__main__":
    runs = []
    for arg in sys.argv[1:]:
        out, dx = arg.rsplit(":", 1)
        runs.append(measure(out, float(dx)))
    print("| dx (m) | t (s) | run-out at 10 mm (m) | farthest particle (m) | height at the wall (m) "
          "| dissipated | final KE (J/m) |")
    print("|---|---|---|---|---|---|---|")
    for r in runs:
        print(f"| {r['dx']} | {r['t']:.3f} | {r['runout']:.4f} | {r['tip']:.4f} | {r['wall']:.4f} "
              f"| {100 * r['dissipated']:.1f}% | {r['ke']:.2e} |")
    print()
    print("surface profile, height above the floor (m), on 5 mm strips from x:")
    print("| dx (m) | " + " | ".join(f"{x:.2f}" for x in PROFILE_X) + " |")
    print("|---|" + "---|" * len(PROFILE_X))
    for r in runs:
        print(f"| {r['dx']} | " + " | ".join(f"{h:.4f}" for h in r["profile"]) + " |")
    if len(runs) >= 2:
        a, b = runs[-2], runs[-1]
        rel = lambda key: 100 * (b[key] / a[key] - 1)
        worst = max(abs(p - q) for p, q in zip(a["profile"], b["profile"]))
        print()
        print(f"dx {a['dx']} -> {b['dx']}: run-out {rel('runout'):+.1f}%, height at the wall "
              f"{rel('wall'):+.1f}%, dissipated energy {rel('dissipated'):+.1f}% "
              f"({100 * a['dissipated']:.1f}% -> {100 * b['dissipated']:.1f}%), "
              f"surface profile within {1000 * worst:.1f} mm")
