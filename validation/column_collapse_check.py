"""Compare a column-collapse run (final.csv, probes.csv) with the reference numbers.

usage: python3 validation/column_collapse_check.py OUT_DIR [SPACING]
References (docs/REFERENCES.md): final wall height 0.100 m, run-out ~0.32 m
(Lube et al. 2005) / 0.33-0.34 m (straight slope at phi), Rankine failure plane 55.95 deg,
SPHinXsys mechanical energy 19.99 -> 13.79 J/m (31% dissipated).
"""
import csv, math, os, sys

out = sys.argv[1]
dx = float(sys.argv[2]) if len(sys.argv) > 2 else 0.002
here = os.path.dirname(os.path.abspath(__file__))
ref_dir = os.path.join(here, "data")

rows = [r for r in csv.DictReader(open(os.path.join(out, "final.csv"))) if r["kind"] == "soil"]
pts = [(float(r["x"]), float(r["y"]), float(r["eps_eq"])) for r in rows]

# Surface profile on dx-wide columns.
ncol = int(round(0.5 / dx))
count = [0] * ncol
top = [0.0] * ncol
xmax = [0.0] * ncol
for x, y, _ in pts:
    c = int(math.floor(x / dx))
    if 0 <= c < ncol:
        count[c] += 1
        top[c] = max(top[c], y + 0.5 * dx)
        xmax[c] = max(xmax[c], x)
# Run-out: where the deposit (particle layers times the spacing) thins below THICKNESS, linear
# between column centres (the `runout` probe of tisphi, src/probes.rs).
THICKNESS = 0.01
thick = [n * dx for n in count]
last = max(c for c in range(ncol) if thick[c] >= THICKNESS)
nxt = thick[last + 1] if last + 1 < ncol else 0.0
runout = (last + 0.5) * dx + dx * (thick[last] - THICKNESS) / (thick[last] - nxt)
runout_tip = max(xmax[c] + 0.5 * dx for c in range(ncol) if count[c] >= 1)
wall_height = top[0]
print("run-out (deposit >= 10 mm): %.4f m   [Lube 2005: ~0.32 m; slope at phi: 0.33-0.34 m; band 0.28-0.40]" % runout)
print("farthest particle:          %.4f m" % runout_tip)
print("height at the wall:    %.4f m   [experiment: 0.100 m; criterion >= 0.095 m]" % wall_height)

# Final profile and the straight slope at the friction angle from the toe.
phi = math.radians(21.9)
print("profile x [m] : height [m] (straight slope at phi from the run-out toe)")
for xq in [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35]:
    c = min(int(xq / dx), ncol - 1)
    slope = max(0.0, min(0.1, (runout - xq) * math.tan(phi)))
    print("  %.2f : %.4f  (%.4f)" % (xq, top[c], slope))

# Failure surface: boundary of the undisturbed zone (eps_eq below a threshold), fitted by a line.
thr = 0.02
boundary = []
nrow = int(round(0.1 / dx))
for k in range(nrow):
    y0, y1 = k * dx, (k + 1) * dx
    xs = [x for x, y, e in pts if y0 <= y < y1 and e < thr]
    if xs and 0.1 * 0.1 < y1 < 0.9 * 0.1:
        boundary.append((max(xs), 0.5 * (y0 + y1)))
if len(boundary) > 3:
    n = len(boundary)
    mx = sum(b[0] for b in boundary) / n
    my = sum(b[1] for b in boundary) / n
    sxy = sum((b[0] - mx) * (b[1] - my) for b in boundary)
    sxx = sum((b[0] - mx) ** 2 for b in boundary)
    slope = sxy / sxx
    angle = math.degrees(math.atan(abs(slope)))
    print("failure surface (eps_eq < %.2f boundary, %d rows): %.1f deg from horizontal   [Rankine 45 + phi/2 = 55.95 deg]" % (thr, n, angle))

# Energies.
probes = list(csv.DictReader(open(os.path.join(out, "probes.csv"))))
e = [(float(p["time"]), float(p["kinetic_energy"]), float(p["potential_energy"])) for p in probes]
e0 = e[0][1] + e[0][2]
t_end, ke_end, pe_end = e[-1]
released = e0 - pe_end
print("E0 = %.3f J/m, final KE = %.3e J/m (%.4f%% of the %.3f J/m released)" % (e0, ke_end, 100 * ke_end / released, released))
print("dissipated: %.1f%%   [SPHinXsys 31%%; straight slope at phi ~21%%; band 15-40%%]" % (100 * (e0 - ke_end - pe_end) / e0))
ref = list(csv.DictReader(open(os.path.join(ref_dir, "sphinxsys_column_collapse_energy.csv"))))
print("mechanical energy, t [s]: this run / SPHinXsys (J/m)")
for r in ref[::4]:
    t = float(r["approx_time_s"])
    near = min(e, key=lambda q: abs(q[0] - t))
    if abs(near[0] - t) < 0.01:
        print("  %.3f: %.3f / %.3f" % (t, near[1] + near[2], float(r["total_mechanical_energy_J_per_m"])))
