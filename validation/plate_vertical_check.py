"""Force on the vertically intruding plate (scenes/plate_vertical.toml) against its depth.

usage: python3 validation/plate_vertical_check.py OUT_DIR [OUT_DIR ...]

Depth is that of the plate's lower face below the initial surface (y = 0.1 m): the plate is
0.004 m thick, its centre starts at y = 0.102 m. The force is the upward force fy of the sand on
the plate (N per metre of depth), also given as a mean pressure over the plate width 0.016 m.
"""
import csv, os, sys

SURFACE, HALF_THICKNESS, WIDTH = 0.1, 0.002, 0.016

for out in sys.argv[1:]:
    rows = list(csv.DictReader(open(os.path.join(out, "bodies.csv"))))
    depth = [SURFACE - (float(r["y"]) - HALF_THICKNESS) for r in rows]
    force = [float(r["fy"]) for r in rows]
    v = float(rows[-1]["vy"])
    print(f"{out}: plate speed {-v:.2f} m/s")
    print("  depth [m]  fy [N/m]  mean pressure [kPa]")
    for target in [0.005, 0.01, 0.015, 0.02, 0.025, 0.03, 0.035, 0.04]:
        near = [f for d, f in zip(depth, force) if abs(d - target) <= 0.0025]
        if near:
            f = sum(near) / len(near)
            print(f"  {target:9.3f}  {f:8.2f}  {f / WIDTH / 1000:8.2f}")
