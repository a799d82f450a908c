"""Writes the bundled meshes as closed, outward-oriented OBJ prisms (a polygon extruded along z):

  wheel.obj  a wheel of radius 0.05 m with 8 grousers 0.008 m high, 0.04 m wide, centred at the
             origin, axle along z (used by wheel_3d.toml);
  foot.obj   a foot 0.06 m long and 0.03 m wide with a rounded heel and a toe, sole at y = 0,
             0.03 m across in z (used by mesh_foot.toml);
  rft_plate.obj  Li, Zhang & Goldman's (2013) plate, 0.038 m long (x), 0.006 m thick (y),
             0.025 m wide (z), centred at the origin (used by rft_plate_3d.toml; validation/rft.py
             writes it turned for each attack angle with `plate_outline`).

usage: python3 scenes/meshes/make_meshes.py   (rewrites the files beside this script)
"""
import math, os

HERE = os.path.dirname(os.path.abspath(__file__))


def prism(outline, z0, z1, centre):
    """OBJ text of `outline` (counter-clockwise, star-shaped about `centre`) extruded from z0 to z1."""
    n = len(outline)
    v = [(x, y, z0) for x, y in outline] + [(x, y, z1) for x, y in outline]
    v += [(centre[0], centre[1], z0), (centre[0], centre[1], z1)]
    bottom, top = 2 * n, 2 * n + 1
    faces = []
    for k in range(n):
        a, b = k, (k + 1) % n
        faces += [(a, b, n + b), (a, n + b, n + a)]  # side, outward for a CCW outline
        faces += [(bottom, b, a), (top, n + a, n + b)]  # caps: -z and +z
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in v]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    return "\n".join(lines) + "\n"


def wheel(radius=0.05, grousers=8, height=0.008, per_gap=12):
    pts = []
    for g in range(grousers):
        start = 2 * math.pi * g / grousers
        width = 0.12  # angular half-width of a grouser, rad
        for k in range(per_gap + 1):
            a = start + width + (2 * math.pi / grousers - 2 * width) * k / per_gap
            pts.append((radius * math.cos(a), radius * math.sin(a)))
        a = start + 2 * math.pi / grousers - width
        b = start + 2 * math.pi / grousers + width
        for a_ in (a + 0.02, b - 0.02):
            pts.append(((radius + height) * math.cos(a_), (radius + height) * math.sin(a_)))
    return pts


def plate_outline(length, thickness, beta_degrees=0.0):
    """The corners (counter-clockwise) of a plate `length` long and `thickness` thick centred at
    the origin, its long axis at beta from the x axis (counter-clockwise)."""
    b = math.radians(beta_degrees)
    u, n = (math.cos(b), math.sin(b)), (-math.sin(b), math.cos(b))
    return [(su * length / 2 * u[0] + sn * thickness / 2 * n[0],
             su * length / 2 * u[1] + sn * thickness / 2 * n[1])
            for su, sn in ((-1, -1), (1, -1), (1, 1), (-1, 1))]


def foot():
    pts = [(0.0, 0.0), (0.045, 0.0), (0.06, 0.004), (0.06, 0.012), (0.045, 0.016),
           (0.02, 0.02), (0.02, 0.05), (0.005, 0.05), (0.005, 0.02)]
    heel = [(0.005 - 0.005 * math.sin(t), 0.01 + 0.01 * math.cos(t))
            for t in [math.pi * k / 8 for k in range(1, 8)]]
    return pts[:-1] + [pts[-1]] + heel


if __name__ == "__main__":
    with open(os.path.join(HERE, "wheel.obj"), "w") as f:
        f.write("# wheel radius 0.05 m, 8 grousers 0.008 m, width 0.04 m (make_meshes.py)\n")
        f.write(prism(wheel(), -0.02, 0.02, (0.0, 0.0)))
    with open(os.path.join(HERE, "foot.obj"), "w") as f:
        f.write("# foot 0.06 x 0.05 m outline, 0.03 m across (make_meshes.py)\n")
        f.write(prism(foot(), -0.015, 0.015, (0.012, 0.012)))
    with open(os.path.join(HERE, "rft_plate.obj"), "w") as f:
        f.write("# plate 0.038 x 0.006 m, 0.025 m wide in z (make_meshes.py)\n")
        f.write(prism(plate_outline(0.038, 0.006), -0.0125, 0.0125, (0.0, 0.0)))
