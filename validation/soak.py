"""Soak test of the soil solver: randomised plate-drag scenes, each run to a short end time.

usage: python validation/soak.py OUT_DIR [COUNT] [JOBS] [SEED]   (the Python package with its
                                                                   study extra installed)

Each scene is a sand bed with a plate dragged through it (as scenes/plate_drag.toml): plate speed
0.05-3 m/s, plate bottom 0.015-0.05 m under the surface, friction angle 20-40 deg, density
900-2500 kg/m^3, Young's modulus 2-10 MPa, spacing 0.002-0.004 m in 2D and 0.004-0.006 m in 3D
(one scene in four is 3D: a plate across the middle half of a bed 0.04-0.06 m deep between
no-slip front and back walls). The end time lets the plate travel 0.03 m after its 5 ms ramp, or
stops at 0.04 s. Every scene must complete without a numerical failure; the table lists each
scene, the exit status, the steps, the extremes of the final soil density against the rest
density, and the largest speed. The soak is a study (tisphi.study): one case per scene, JOBS at
a time (default one per core), each scene file kept in its case folder, OUT_DIR/cases/<case>/,
so that a failure can be rerun; a soak stopped half-way goes on where it stopped.
"""
import csv, os, random, sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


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


def soak_case(out_dir, k, seed):
    """Scene `k` of the soak of `seed`, written to out_dir/scene.toml and run there on one
    thread: the final soil density's extremes against the rest density and the largest speed.
    A numerical failure raises (the study records it)."""
    import tisphi

    rng = random.Random(seed)
    for j in range(k + 1):
        s = scene(j, rng)
    path = os.path.join(out_dir, "scene.toml")
    open(path, "w").write(s["text"])
    tisphi.run_scene(path, out_dir, threads=1)
    rho = [float(q["rho"]) for q in csv.DictReader(open(os.path.join(out_dir, "final.csv"))) if q["kind"] == "soil"]
    speeds = [float(q["max_speed"]) for q in csv.DictReader(open(os.path.join(out_dir, "probes.csv")))]
    return {"rho_min": min(rho) / s["rho"], "rho_max": max(rho) / s["rho"], "vmax": max(speeds)}


if __name__ == "__main__":
    from tisphi import study

    out = sys.argv[1]
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 24
    jobs = int(sys.argv[3]) if len(sys.argv) > 3 else None
    seed = int(sys.argv[4]) if len(sys.argv) > 4 else 10
    rng = random.Random(seed)
    scenes = [scene(k, rng) for k in range(count)]
    soak = study.Study(name=f"soak-{seed}", function=f"{os.path.abspath(__file__)}:soak_case",
                       cases=[{"k": k, "seed": seed} for k in range(count)])
    rows = study.run(soak, out, jobs=jobs)
    print("| # | dim | dx (m) | v (m/s) | depth (m) | phi (deg) | rho (kg/m^3) | E (MPa) | end (s) "
          "| status | rho/rho_0 final | max speed (m/s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    failed = 0
    for s, r in zip(scenes, rows):
        ok = r["status"] == "ok"
        failed += not ok
        span = f"{r['result.rho_min']:.4f}-{r['result.rho_max']:.4f}" if ok else "-"
        vmax = f"{r['result.vmax']:.2f}" if ok else "-"
        print(f"| {s['k']} | {s['dim']}D | {s['dx']} | {s['speed']} | {s['depth']} | {s['phi']} "
              f"| {s['rho']} | {s['young'] / 1e6:.2f} | {s['end']} | {r['status']} | {span} | {vmax} |")
        if not ok:
            print(f"|   | {r['error']} |")
    print(f"{len(rows) - failed} completed, {failed} failed")
    sys.exit(1 if failed else 0)
