"""Soak test of the soil solver: randomised plate-drag scenes, each run to a short end time.

usage: python3 validation/soak.py OUT_DIR [COUNT] [JOBS] [SEED]    (tisphi on PATH or
                                                                     target/release/tisphi)

Each scene is a sand bed with a plate dragged through it (as scenes/plate_drag.toml): plate speed
0.05-3 m/s, plate bottom 0.015-0.05 m under the surface, friction angle 20-40 deg, density
900-2500 kg/m^3, Young's modulus 2-10 MPa, spacing 0.002-0.004 m in 2D and 0.004-0.006 m in 3D
(one scene in four is 3D: a plate across the middle half of a bed 0.04-0.06 m deep between
no-slip front and back walls). The end time lets the plate travel 0.03 m after its 5 ms ramp, or
stops at 0.04 s. Every scene must complete without a numerical failure; the table lists each
scene, the exit status, the steps, the extremes of the final soil density against the rest
density, and the largest speed. The scene files are kept in OUT_DIR, so a failure can be rerun.
"""
import csv, os, random, subprocess, sys
from concurrent.futures import ThreadPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def binary():
    local = os.environ.get("TISPHI", os.path.join(ROOT, "target", "release", "tisphi"))
    return local if os.path.exists(local) else "tisphi"


def vec(v):
    return "[" + ", ".join(f"{x:.6g}" for x in v) + "]"


def scene(k, rng):
    dim = 3 if k % 4 == 3 else 2
    dx = rng.choice([0.004, 0.005, 0.006]) if dim == 3 else rng.choice([0.002, 0.0025, 0.003, 0.004])
    speed = round(rng.uniform(0.05, 3.0), 3)
    depth = round(rng.uniform(0.015, 0.05), 4)
    phi = round(rng.uniform(20.0, 40.0), 1)
    rho = round(rng.uniform(900.0, 2500.0))
    young = round(rng.uniform(2e6, 10e6), -4)
    # Lengths on the lattice, so that the bed fills the walls' box exactly.
    lattice = lambda x: round(round(x / dx) * dx, 6)
    surface = lattice(0.08)
    end = round(min(0.04, 0.005 + 0.03 / speed), 4)
    length = lattice(max(0.16, 0.044 + speed * end + 0.06))
    height = lattice(0.14)
    plate_h = 0.016
    bottom = surface - depth
    if dim == 2:
        lo, hi = [0.0, 0.0], [length, height]
        bed = ([0.0, 0.0], [length, surface])
        plate = ([0.04, bottom], [0.04 + max(0.004, 2 * dx), bottom + plate_h])
        sides = '["left", "right", "bottom"]'
        schedule = f"[[0.0, 0.0, 0.0], [0.005, {speed}, 0.0]]"
    else:
        width = lattice(rng.uniform(0.04, 0.06))
        lo, hi = [0.0, 0.0, 0.0], [length, height, width]
        bed = ([0.0, 0.0, 0.0], [length, surface, width])
        plate = ([0.04, bottom, width / 4], [0.04 + 2 * dx, bottom + plate_h, 3 * width / 4])
        sides = '["left", "right", "bottom", "front", "back"]'
        schedule = f"[[0.0, 0.0, 0.0, 0.0], [0.005, {speed}, 0.0, 0.0]]"
    text = f"""# soak scene {k}: {dim}D, dx = {dx}, plate at {speed} m/s, bottom {depth} m deep,
# phi = {phi} deg, rho = {rho} kg/m^3, E = {young:.3g} Pa
[simulation]
dimension = {dim}
spacing = {dx}
end_time = {end}
integrator = "leap_frog"

[domain]
min = {vec(lo)}
max = {vec(hi)}

[walls]
sides = {sides}
condition = "no_slip"

[materials.sand]
model = "drucker_prager"
density = {rho}
youngs_modulus = {young}
poisson_ratio = 0.3
friction_angle = {phi}
cohesion = 0.0
dilatancy_angle = 0.0

[[blocks]]
material = "sand"
min = {vec(bed[0])}
max = {vec(bed[1])}
initial_stress = "geostatic"

[[bodies]]
name = "plate"
shape = "box"
min = {vec(plate[0])}
max = {vec(plate[1])}
density = 7000.0
motion = "prescribed"
velocity_schedule = {schedule}

[output]
interval = 0.0
vtk = false
png = false

[[probes]]
type = "global"
name = "max_speed"
quantity = "max_speed"
"""
    return dict(k=k, dim=dim, dx=dx, speed=speed, depth=depth, phi=phi, rho=rho, young=young,
                end=end, text=text)


def run(out, s):
    d = os.path.join(out, f"scene{s['k']:02d}")
    os.makedirs(d, exist_ok=True)
    path = os.path.join(d, "scene.toml")
    open(path, "w").write(s["text"])
    r = subprocess.run([binary(), "run", path, "--out", d, "--threads", "1", "--quiet"],
                       capture_output=True, text=True)
    s = dict(s, code=r.returncode, message=(r.stdout + r.stderr).strip().splitlines()[-1:])
    final = os.path.join(d, "final.csv")
    if os.path.exists(final):
        rho = [float(q["rho"]) for q in csv.DictReader(open(final)) if q["kind"] == "soil"]
        s["rho_min"], s["rho_max"] = min(rho) / s["rho"], max(rho) / s["rho"]
    speeds = [float(q["max_speed"]) for q in csv.DictReader(open(os.path.join(d, "probes.csv")))]
    s["vmax"] = max(speeds) if speeds else float("nan")
    return s


if __name__ == "__main__":
    out = sys.argv[1]
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 24
    jobs = int(sys.argv[3]) if len(sys.argv) > 3 else 2
    seed = int(sys.argv[4]) if len(sys.argv) > 4 else 10
    rng = random.Random(seed)
    scenes = [scene(k, rng) for k in range(count)]
    os.makedirs(out, exist_ok=True)
    with ThreadPoolExecutor(jobs) as pool:
        results = list(pool.map(lambda s: run(out, s), scenes))
    print("| # | dim | dx (m) | v (m/s) | depth (m) | phi (deg) | rho (kg/m^3) | E (MPa) | end (s) "
          "| exit | rho/rho_0 final | max speed (m/s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    failed = 0
    for s in results:
        failed += s["code"] != 0
        span = (f"{s['rho_min']:.4f}-{s['rho_max']:.4f}" if "rho_min" in s else "-")
        print(f"| {s['k']} | {s['dim']}D | {s['dx']} | {s['speed']} | {s['depth']} | {s['phi']} "
              f"| {s['rho']} | {s['young'] / 1e6:.2f} | {s['end']} | {s['code']} | {span} "
              f"| {s['vmax']:.2f} |")
        if s["code"] != 0:
            print(f"|   | {' '.join(s['message'])} |")
    print(f"{len(results) - failed} completed, {failed} failed")
    sys.exit(1 if failed else 0)
