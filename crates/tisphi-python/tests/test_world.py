"""The Python package against the Rust library: the same commanded-plate loop gives the numbers
of `tisphi run` of the equivalent prescribed-motion scene; bad calls raise the right exception
with a message that names the problem; a numerical failure raises SimulationError and leaves the
state readable; the README's example runs as written."""

import concurrent.futures
import csv
import importlib
import multiprocessing
import math
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import tomllib

import numpy as np
import pytest

import tisphi

ROOT = pathlib.Path(__file__).resolve().parents[3]
SCENES = ROOT / "scenes"
PLATE = {"simulation.spacing": 0.004}


def mujoco_example(name):
    """The module `examples/<name>.py`, which needs MuJoCo: the test skips without it, except
    where `.ci/run` installs it (TISPHI_REQUIRE_MUJOCO=1), where it must not skip."""
    if os.environ.get("TISPHI_REQUIRE_MUJOCO") == "1":
        import mujoco  # noqa: F401
    else:
        pytest.importorskip("mujoco")
    sys.path.insert(0, str(ROOT / "examples"))
    return importlib.import_module(name)


def _one_thread_worker(examples):
    os.environ["RAYON_NUM_THREADS"] = "1"
    sys.path.insert(0, examples)


def _call(job):
    module, function, args = job
    return getattr(importlib.import_module(module), function)(*args)


def in_workers(jobs, seconds):
    """`module.function(*args)` of each of `jobs` ((module, function, args), modules of
    examples/), in worker processes of one thread each, the longest first by `seconds`: on two
    cores two one-thread runs side by side finish sooner than the same runs one after another on
    both threads, and a run's numbers do not depend on its thread count."""
    order = sorted(range(len(jobs)), key=lambda i: -seconds[i])
    workers = max(1, min(len(jobs), os.cpu_count() or 1))
    with concurrent.futures.ProcessPoolExecutor(
        workers, mp_context=multiprocessing.get_context("spawn"),
        initializer=_one_thread_worker, initargs=(str(ROOT / "examples"),),
    ) as pool:
        done = dict(zip(order, pool.map(_call, [jobs[i] for i in order])))
    return [done[i] for i in range(len(jobs))]


def towed_runs(jobs):
    """The histories of the wheel rig's towed runs `jobs` ((rig, slip, drive) each; a slip of
    None a self-propelled climb of `drive` seconds), in worker processes (`in_workers`)."""
    calls = [("mujoco_wheel", "climb", (rig, drive)) if slip is None
             else ("mujoco_wheel", "run", (rig, slip, drive)) for rig, slip, drive in jobs]
    seconds = [rig.drive_time(slip) if drive is None else drive for rig, slip, drive in jobs]
    return [history for history, _ in in_workers(calls, seconds)]


def tisphi_binary():
    path = os.environ.get("TISPHI_BIN", str(ROOT / "target" / "release" / "tisphi"))
    if not os.path.exists(path):
        pytest.fail(f"the tisphi binary is needed for this test ({path}); set TISPHI_BIN")
    return path


def run_scene(scene_text, sets, out):
    scene = pathlib.Path(out) / "scene.toml"
    scene.write_text(scene_text)
    args = [tisphi_binary(), "run", str(scene), "--out", str(out), "--quiet"]
    for k, v in sets.items():
        args += ["--set", f"{k}={v}"]
    subprocess.run(args, check=True, capture_output=True)
    with open(pathlib.Path(out) / "final.csv") as f:
        return list(csv.DictReader(f))


def test_commanded_plate_matches_the_prescribed_run():
    """Intervals of several adaptive steps, a constant commanded velocity, against `tisphi run`
    with the velocity prescribed and probes at the interval: the same particles to rounding. (The
    wheel is built for any x86-64 processor, the binary for the one that built it, with wider
    SIMD lanes in the pair loops: the two part by an ulp or so.)"""
    text = (SCENES / "plate_drag.toml").read_text().replace(
        "velocity_schedule = [[0.0, 0.0, 0.0], [0.005, 0.2, 0.0]]", "velocity = [0.2, 0.0]"
    )
    interval, intervals = 2.5e-4, 20
    end = 0.0
    for _ in range(intervals):
        end += interval
    with tempfile.TemporaryDirectory() as out:
        rows = run_scene(
            text,
            {
                "simulation.spacing": 0.004,
                "simulation.end_time": repr(end),
                "output.probe_interval": repr(interval),
                "output.interval": repr(end),
            },
            out,
        )
    world = tisphi.World.from_toml(text, PLATE)
    for _ in range(intervals):
        world.set_velocity("plate", [0.2, 0.0])
        world.advance(interval)
    assert world.time == end
    ids = world.ids()
    x = world.positions()
    s = world.stresses()
    by_id = {int(i): k for k, i in enumerate(ids)}
    assert len(rows) == len(world)
    order = [by_id[int(r["id"])] for r in rows]
    for column, ours in [
        ("x", x[order, 0]),
        ("y", x[order, 1]),
        ("syy", s[order, 1, 1]),
        ("sxy", s[order, 0, 1]),
        ("vx", world.velocities()[order, 0]),
        ("rho", world.densities()[order]),
    ]:
        theirs = np.array([float(r[column]) for r in rows])
        scale = np.max(np.abs(theirs))
        assert np.max(np.abs(ours - theirs)) <= 1e-12 * scale, column
    f = world.body("plate")["mean_force"]
    assert f[0] < -1.0, "the sand resists the plate"


def test_arrays_have_their_shapes_and_units():
    world = tisphi.World.from_file(SCENES / "plate_drag.toml", PLATE)
    n = len(world)
    assert world.positions().shape == (n, 2)
    assert world.velocities().shape == (n, 2)
    assert world.stresses().shape == (n, 3, 3)
    assert world.densities().shape == (n,)
    kinds = world.kinds()
    assert set(np.unique(kinds)) == {0, 2, 3}
    soil = kinds == 0
    # Geostatic start: the vertical stress is compressive, about -rho g depth.
    assert np.all(world.stresses()[soil, 1, 1] <= 0.0)
    assert abs(np.mean(world.densities()[soil]) - 900.0) < 20.0
    ids = world.ids()
    assert len(set(ids.tolist())) == n


BAD_CALLS = [
    ("dt zero", lambda w: w.advance(0.0), ValueError, "positive, finite dt"),
    ("dt negative", lambda w: w.advance(-1e-3), ValueError, "positive, finite dt"),
    ("dt nan", lambda w: w.advance(math.nan), ValueError, "positive, finite dt"),
    ("dt infinite", lambda w: w.advance(math.inf), ValueError, "positive, finite dt"),
    ("dt below the tolerance", lambda w: w.advance(1e-20), ValueError, "landing tolerance"),
    ("unknown body", lambda w: w.body("rover"), ValueError, "`rover`"),
    ("body index", lambda w: w.body(3), ValueError, "index 3"),
    ("body of a wrong type", lambda w: w.body(1.5), ValueError, "name or its index"),
    ("three components in 2D", lambda w: w.set_velocity("wheel", [0.1, 0, 0]), ValueError, "2 components"),
    ("velocity not numbers", lambda w: w.set_velocity("wheel", ["fast", 0]), ValueError, "sequence of numbers"),
    ("infinite velocity", lambda w: w.set_velocity("wheel", [math.inf, math.nan]), ValueError, "inf"),
    ("velocity on a free dof", lambda w: w.set_velocity("wheel", [math.nan, -0.1]), ValueError, "is free"),
    ("load on a prescribed rotation", lambda w: w.set_load("wheel", [0, 0], [0, 0, 5.0]), ValueError, "prescribed"),
    ("nan load", lambda w: w.set_load("wheel", [0, math.nan]), ValueError, "NaN"),
    ("pose of a free body", lambda w: w.set_pose("wheel", [0.1, 0.1], [1, 0, 0, 0]), ValueError, "free degrees"),
    ("scene typo", lambda w: tisphi.World.from_toml("[simulation]\ndimenson = 2\n"), ValueError, "dimenson"),
    ("missing scene file", lambda w: tisphi.World.from_file("no/such/scene.toml"), FileNotFoundError, "no/such/scene.toml"),
    ("bad overrides", lambda w: tisphi.World.from_file(SCENES / "wheel.toml", 5), ValueError, "overrides"),
]


@pytest.mark.parametrize("what,call,error,message", BAD_CALLS, ids=[c[0] for c in BAD_CALLS])
def test_bad_calls_raise_named_errors(what, call, error, message):
    world = tisphi.World.from_file(SCENES / "wheel.toml", PLATE)
    with pytest.raises(error) as e:
        call(world)
    assert message in str(e.value), f"{what}: {e.value}"
    world.advance(1e-4)
    assert world.time == pytest.approx(1e-4)


def test_numerical_failure_raises_simulation_error_and_keeps_the_state():
    world = tisphi.World.from_file(SCENES / "wheel.toml", PLATE)
    world.set_load("wheel", [0.0, 1e9])
    with pytest.raises(tisphi.SimulationError) as e:
        world.advance(2e-3)
    assert "left the domain" in str(e.value)
    assert 0.0 < world.time < 2e-3
    assert np.all(np.isfinite(world.positions()))
    assert world.body("wheel")["position"][1] > 0.1


def test_the_readme_example_runs_as_written():
    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", readme, re.S)
    assert blocks, "README has a Python example"
    example = blocks[0]
    assert len(example.strip().splitlines()) <= 20
    done = subprocess.run(
        [sys.executable, "-c", example], cwd=ROOT, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip(), "the example prints its result"


def test_mujoco_drop_matches_the_two_way_coupled_scene():
    """examples/mujoco_drop.py at a coarse control step: the cylinder integrated by MuJoCo with
    tisphi's ground force sinks as deep and comes to rest as soon as tisphi's own free cylinder,
    within 5%."""
    mujoco_drop = mujoco_example("mujoco_drop")

    runs = [("mujoco_drop", f, (0.004, 0.25, 2e-4)) for f in ("cosimulate", "native")]
    cosim, native = (mujoco_drop.landing(r) for r in in_workers(runs, [1, 1]))
    for name, a, b in [("sinkage", cosim[0], native[0]), ("time to rest", cosim[1], native[1])]:
        assert abs(a / b - 1) < 0.05, f"{name}: {a} (MuJoCo) vs {b} (tisphi)"
    assert cosim[0] > 0.005, "the cylinder sinks into the sand"


def test_mujoco_wheel_rig_pull_and_sinkage_grow_with_slip():
    """examples/mujoco_wheel.py, short and coarse: towed at 50% slip the wheel pulls harder and
    sinks deeper than at 0% (Wong's trends; the full sweep is in docs/VALIDATION.md), MuJoCo's
    towing servo holds the carriage back by the drawbar pull, the set slips are met, and the
    sand carries the set load (1.5 wheel weights; a counterweight brings it to 0.5)."""
    mujoco_wheel = mujoco_example("mujoco_wheel")

    heavy, light = mujoco_wheel.Rig(2, 0.006), mujoco_wheel.Rig(2, 0.006, load=0.5)
    wheel = tisphi.World.from_toml(mujoco_wheel.scene_text(heavy), {"simulation.spacing": 0.006})
    weight = wheel.body("wheel")["mass"] * mujoco_wheel.GRAVITY
    runs = [(heavy, 0.0), (heavy, 0.5), (light, 0.5)]
    histories = towed_runs([(rig, slip, 0.3) for rig, slip in runs])
    rows = {(rig.weights, slip): mujoco_wheel.summary(rig, history, slip, seconds=0.1)
            for (rig, slip), history in zip(runs, histories)}
    for (load, _), r in rows.items():
        assert abs(r["measured_slip"] - r["slip"]) < 0.01, r
        assert abs(r["tow_force"] + r["drawbar_pull"]) < 0.02 * weight, r
        # The wheel still heaves over the grousers in so short a run: within 15%, where a
        # missing counterweight would be three times off.
        assert abs(r["vertical_force"] / (load * weight) - 1) < 0.15, (load, r)
    slow, fast = rows[1.5, 0.0], rows[1.5, 0.5]
    assert fast["drawbar_pull"] > slow["drawbar_pull"] + 0.1 * weight, rows
    assert fast["sinkage"] > slow["sinkage"] + 0.001, rows
    assert 0.005 < slow["sinkage"] < 0.03, rows
    assert rows[0.5, 0.5]["sinkage"] < fast["sinkage"] - 0.005, "a lighter wheel sinks less"


def test_mujoco_wheel_rig_pull_levels_off_where_the_rim_slips():
    """The smooth wheel of Wong and Reece's theory with a metal rim (Coulomb friction delta = 2/3
    phi) in the dense sand, the whole protocol at a coarse spacing: the drawbar pull rises with
    slip and levels off once the rim slips over the whole contact (the driving torque then at its
    Coulomb limit W r tan(delta)), and the sinkage grows with slip. The full sweep is in
    docs/VALIDATION.md; a rough rim, glued to the sand, keeps rising instead."""
    mujoco_wheel = mujoco_example("mujoco_wheel")

    delta = 2.0 / 3.0 * dict(mujoco_wheel.sand_overrides("dense"))["materials.sand.friction_angle"]
    rig = mujoco_wheel.Rig(2, 0.008, load=1.0, smooth=True, sand="dense", rim_friction=delta)
    slips = (0.0, 0.2, 0.4, 0.6)
    histories = towed_runs([(rig, slip, None) for slip in slips])
    rows = {slip: mujoco_wheel.summary(rig, history, slip) for slip, history in zip(slips, histories)}
    weight = np.mean([r["vertical_force"] for r in rows.values()])
    pull = {s: r["drawbar_pull"] / weight for s, r in rows.items()}
    rise, last = pull[0.2] - pull[0.0], pull[0.6] - pull[0.4]
    assert rise > 0.05, pull
    assert pull[0.4] > pull[0.2], pull
    # Levelled off: over the last 0.2 of slip the pull no longer rises (under a fifth of its
    # first rise), where a rough rim keeps rising (+0.05 W over 0.4-0.6 at dx = 0.004 m). How
    # far it then falls, as the sinkage grows, is within this coarse run's scatter: at
    # dx = 0.006 m two runs that differ only by rounding in the coupling's force average gave
    # -0.21 and -0.49 of the first rise, at this test's 0.008 m -0.66 (rise 0.15 W).
    assert last < 0.2 * rise, f"no plateau: {pull}"
    sinkage = [rows[s]["sinkage"] for s in sorted(rows)]
    assert all(b > a for a, b in zip(sinkage, sinkage[1:])), sinkage
    limit = weight * rig.rim * math.tan(math.radians(delta))
    assert 0.9 < rows[0.6]["torque"] / limit < 1.2, (rows[0.6]["torque"], limit)
    assert rows[0.0]["torque"] < 0.7 * limit, (rows[0.0]["torque"], limit)


def test_mujoco_wheel_climbs_a_slope_at_a_higher_slip():
    """The self-propelled wheel (`mujoco_wheel.climb`: the carriage free, gravity leaning by the
    slope in MuJoCo and in tisphi alike) on level ground and up a 20 degree slope of the dense
    sand, short and coarse: up the slope it climbs at a far higher slip; in both the sand carries
    the load's normal component W cos(theta) and pulls the wheel up the slope by about its
    downhill one, the balance tan(theta) of a steady climb (a gravity leaning in one simulator
    only would leave the pull far from it). The sweep of 0-30 degrees is in docs/VALIDATION.md."""
    mujoco_wheel = mujoco_example("mujoco_wheel")

    rigs = [mujoco_wheel.Rig(2, 0.008, load=1.0, sand="dense", slope=theta) for theta in (0.0, 20.0)]
    wheel = tisphi.World.from_toml(mujoco_wheel.scene_text(rigs[0]), {"simulation.spacing": 0.008}).body("wheel")
    weight = wheel["mass"] * mujoco_wheel.GRAVITY
    histories = towed_runs([(rig, None, 0.4) for rig in rigs])
    level, steep = (mujoco_wheel.climb_summary(rig, h, seconds=0.2) for rig, h in zip(rigs, histories))
    assert steep["measured_slip"] > level["measured_slip"] + 0.3, (level, steep)
    assert 0.0 < steep["measured_slip"] < 1.0, f"the coarse wheel still climbs 20 degrees: {steep}"
    for rig, r in zip(rigs, (level, steep)):
        theta = math.radians(rig.slope)
        assert abs(r["normal_force"] / (weight * math.cos(theta)) - 1) < 0.1, (rig.slope, r)
        assert abs(r["pull_over_normal"] - math.tan(theta)) < 0.1, (rig.slope, r)


def test_mujoco_wheel_rig_variants_build_the_wheel_they_name():
    """The rig's smooth wheel is a disc of the rim's radius (its mass rho pi r^2 per metre within
    2%), its scaled wheel k^2 times as heavy, and bad settings are refused with their name."""
    mujoco_wheel = mujoco_example("mujoco_wheel")

    def mass(rig):
        world = tisphi.World.from_toml(mujoco_wheel.scene_text(rig), {"simulation.spacing": rig.spacing})
        return world.body("wheel")["mass"]

    smooth = mujoco_wheel.Rig(2, 0.004, smooth=True, rim_friction=15.0)
    assert "friction_angle = 15.0" in mujoco_wheel.scene_text(smooth)
    disc = 1500.0 * math.pi * mujoco_wheel.RIM**2
    assert abs(mass(smooth) / disc - 1) < 0.02, (mass(smooth), disc)
    grousered = mass(mujoco_wheel.Rig(2, 0.004))
    scaled = mass(mujoco_wheel.Rig(2, 0.012, scale=3.0))
    assert abs(scaled / (9 * grousered) - 1) < 0.05, (scaled, grousered)
    big_disc = tisphi.World.from_toml(
        mujoco_wheel.scene_text(mujoco_wheel.Rig(2, 0.012, smooth=True, scale=3.0)), {"simulation.spacing": 0.012}
    ).body("wheel")
    assert abs(big_disc["mass"] / (9 * disc) - 1) < 0.02, big_disc["mass"]
    assert abs(big_disc["position"][1] - 3 * (mujoco_wheel.SURFACE + mujoco_wheel.RIM) - 0.0015) < 0.002
    tilted = mujoco_wheel.scene_text(mujoco_wheel.Rig(2, 0.004, slope=30.0))
    gravity = tomllib.loads(tilted)["simulation"]["gravity"]
    assert np.allclose(gravity, [-9.81 / 2, -9.81 * math.sqrt(3) / 2], rtol=1e-12), gravity
    for bad, name in [({"load": 0.0}, "load"), ({"sand": "wet"}, "sand"), ({"rim_friction": 90.0}, "friction"),
                      ({"dimension": 3, "smooth": True}, "mesh"), ({"slope": 90.0}, "slope")]:
        with pytest.raises(ValueError, match=name):
            mujoco_wheel.scene_text(mujoco_wheel.Rig(**{"dimension": 2, **bad}))
