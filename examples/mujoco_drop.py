"""Co-simulation with MuJoCo: a free cylinder dropped onto sand, its dynamics integrated by
MuJoCo, the ground's force and moment from tisphi, against tisphi's own two-way coupled
`cylinder_drop.toml` (the same scene, the cylinder free in tisphi).

Each control step passes MuJoCo's pose and velocity of the cylinder to tisphi (where the
cylinder is prescribed), advances tisphi by the step and applies the interval-averaged force and
moment in MuJoCo (`xfrc_applied`) for its own step. The 2D scene is per metre of depth: the
MuJoCo body has the mass and inertia of one metre of the cylinder, and moves in the x-z plane
(tisphi's x-y; tisphi's z axis is MuJoCo's -y).

usage: python examples/mujoco_drop.py [SPACING] [END] [CONTROL_DT]   (0.004 m, 0.5 s, 1e-4 s)
"""
import math
import pathlib
import sys

import mujoco
import numpy as np

import tisphi

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENE = ROOT / "scenes" / "cylinder_drop.toml"
RADIUS, DENSITY, CENTRE = 0.02, 2700.0, (0.15, 0.16)


def mujoco_cylinder():
    mass = DENSITY * math.pi * RADIUS**2
    axial = 0.5 * mass * RADIUS**2
    xml = f"""
    <mujoco>
      <option gravity="0 0 -9.81" integrator="Euler"/>
      <worldbody>
        <body name="cylinder" pos="0 0 0">
          <joint name="x" type="slide" axis="1 0 0"/>
          <joint name="z" type="slide" axis="0 0 1"/>
          <joint name="turn" type="hinge" axis="0 1 0"/>
          <inertial pos="0 0 0" mass="{mass}" diaginertia="{axial} {axial} {axial}"/>
          <geom type="sphere" size="{RADIUS}" contype="0" conaffinity="0"/>
        </body>
      </worldbody>
    </mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.qpos[:] = [CENTRE[0], CENTRE[1], 0.0]
    return model, data


def cosimulate(spacing, end, control_dt):
    """The cylinder's height and vertical speed over time, MuJoCo owning its dynamics."""
    text = SCENE.read_text().replace('motion = "free"', 'motion = "prescribed"\nvelocity = [0.0, 0.0]')
    world = tisphi.World.from_toml(text, {"simulation.spacing": spacing})
    model, data = mujoco_cylinder()
    model.opt.timestep = control_dt
    body = model.body("cylinder").id
    history = []
    while world.time < end - 0.5 * control_dt:
        x, z, turn = data.qpos
        vx, vz, spin = data.qvel
        # tisphi's rotation about its z is MuJoCo's about -y.
        angle = -turn
        world.set_pose("cylinder", [x, z], [math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)])
        world.set_velocity("cylinder", [vx, vz], [0.0, 0.0, -spin])
        world.advance(control_dt)
        load = world.body("cylinder")
        f, m = load["mean_force"], load["mean_moment"]
        data.xfrc_applied[body] = [f[0], 0.0, f[1], 0.0, -m[2], 0.0]
        mujoco.mj_step(model, data)
        history.append((world.time, data.qpos[1], data.qvel[1], f[1]))
    return np.array(history)


def native(spacing, end, control_dt):
    """The same in tisphi alone, the cylinder free (two-way coupled)."""
    world = tisphi.World.from_file(SCENE, {"simulation.spacing": spacing})
    history = []
    while world.time < end - 0.5 * control_dt:
        world.advance(control_dt)
        b = world.body("cylinder")
        history.append((world.time, b["position"][1], b["velocity"][1], b["mean_force"][1]))
    return np.array(history)


def landing(history):
    """Sinkage below the first contact, and the time after which the cylinder stays slower
    than 2% of its fastest."""
    t, y, v, f = history.T
    weight = DENSITY * math.pi * RADIUS**2 * 9.81
    contact = int(np.argmax(f > 0.01 * weight))
    slow = np.abs(v) < 0.02 * np.max(np.abs(v))
    moving = np.nonzero(~slow)[0]
    rest = t[moving[-1] + 1] if len(moving) and moving[-1] + 1 < len(t) else float("nan")
    return y[contact] - y[-1], rest, t[contact]


def main():
    spacing = float(sys.argv[1]) if len(sys.argv) > 1 else 0.004
    end = float(sys.argv[2]) if len(sys.argv) > 2 else 0.5
    control_dt = float(sys.argv[3]) if len(sys.argv) > 3 else 1e-4
    results = {}
    for name, run in [("MuJoCo + tisphi", cosimulate), ("tisphi alone", native)]:
        sinkage, rest, contact = landing(run(spacing, end, control_dt))
        results[name] = (sinkage, rest)
        print(f"{name:>16}: first contact at {contact:.4f} s, sinkage {1e3 * sinkage:.3f} mm, at rest from {rest:.4f} s")
    (s1, r1), (s2, r2) = results.values()
    print(f"differences: sinkage {100 * (s1 / s2 - 1):+.2f}%, time to rest {100 * (r1 / r2 - 1):+.2f}%")
    return results


if __name__ == "__main__":
    main()
