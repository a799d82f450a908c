"""Co-simulation with MuJoCo: the single-wheel test rig of terramechanics, towed at a set slip.

The rig lives in MuJoCo: a carriage on a horizontal slide (towed by a velocity servo) carrying
the wheel on a vertical slide (free, loaded by the weight of carriage and wheel) and an axle
(driven by a velocity servo at the angular speed omega). tisphi owns the sand and the wheel's
contact with it: each control step passes MuJoCo's pose and velocity of the wheel to tisphi
(where the wheel is prescribed), advances tisphi by the step and applies the interval-averaged
ground force and moment to the wheel in MuJoCo (`xfrc_applied`) for its own step.

A run first lets the wheel settle under its load at rest, then spins it up to omega over
`RAMP` while the carriage is towed at v = (1 - s) omega r (slip s, rim radius r), and drives
on over the same length of sand `TRAVEL` whatever the slip, as a soil-bin test does (a run of
fixed duration would leave the slow, high-slip runs short of steady state); the figures are
averaged over the last `TAIL` of the travel, at least two grouser passes:
- drawbar pull DP: the ground's horizontal force on the wheel, positive forward (the towing
  servo holds it back by as much: its force is reported as a check);
- sinkage: depth of the rim's lowest point below the sand's initial surface;
- driving torque, and the slip measured from MuJoCo's carriage speed and wheel spin.

The 2D rig (scenes/wheel.toml, plane strain) is per metre of wheel width: MuJoCo's bodies carry
the mass and inertia of one metre, the load is in N/m. The 3D rig is scenes/wheel_3d.toml (the
0.04 m wide OBJ wheel between side walls). MuJoCo's x-z plane is tisphi's x-y plane; tisphi's z
axis (the axle) is MuJoCo's -y.

usage: python examples/mujoco_wheel.py [2|3] [SPACING] [SLIPS] [PNG]
   e.g. python examples/mujoco_wheel.py 2 0.004 0,0.1,0.2,0.3,0.4,0.5,0.6 docs/wheel_rig_2d.png
        python examples/mujoco_wheel.py 3 0.01 0,0.2,0.4,0.6 docs/wheel_rig_3d.png
(the PNG needs matplotlib; the figures go to a CSV beside it.)
"""
import math
import pathlib
import sys
import time

import mujoco
import numpy as np

import tisphi

ROOT = pathlib.Path(__file__).resolve().parents[1]
RIM = 0.05  # m, the wheel's rim radius (its grousers reach 0.058 m)
SURFACE = 0.08  # m, height of the sand's surface in both scenes
OMEGA = 4.0  # rad/s, the axle's set speed
GROUSERS = 8
SETTLE, RAMP = 0.1, 0.05  # s
TRAVEL, TAIL = 0.12, 0.05  # m
CARRIAGE = 0.5  # the carriage's mass over the wheel's: the load is 1.5 times the wheel's weight
CONTROL_DT = 2.5e-4  # s


def scene_text(dimension):
    """The bundled wheel scene with the wheel prescribed in every degree of freedom (MuJoCo
    commands it), its mesh path made absolute."""
    def edit(text, old, new):
        if old not in text:
            raise ValueError(f"the bundled wheel scene no longer holds {old!r}")
        return text.replace(old, new)

    if dimension == 2:
        text = (ROOT / "scenes" / "wheel.toml").read_text()
        return edit(text, 'angular_velocity = [-4.0]\nfree = ["x", "y"]', "velocity = [0.0, 0.0]\nangular_velocity = [0.0]")
    text = (ROOT / "scenes" / "wheel_3d.toml").read_text()
    mesh = (ROOT / "scenes" / "meshes" / "wheel.obj").as_posix()
    text = edit(text, 'file = "meshes/wheel.obj"', f'file = "{mesh}"')
    return edit(
        text,
        'angular_velocity = [0.0, 0.0, -4.0]\nfree = ["x", "y"]',
        "velocity = [0.0, 0.0, 0.0]\nangular_velocity = [0.0, 0.0, 0.0]",
    )


def mujoco_rig(wheel, carriage_mass):
    """The rig in MuJoCo, the wheel with tisphi's mass and axial inertia, its centre where
    tisphi built it. Velocity servos stiff enough to hold their set speeds within 0.1%
    (integrated implicitly)."""
    mass = wheel["mass"]
    axial = wheel["inertia"][2][2]
    total = mass + carriage_mass
    xml = f"""
    <mujoco>
      <option gravity="0 0 -9.81" integrator="implicitfast" timestep="{CONTROL_DT}"/>
      <worldbody>
        <body name="carriage">
          <joint name="tow" type="slide" axis="1 0 0"/>
          <joint name="heave" type="slide" axis="0 0 1"/>
          <inertial pos="0 0 0" mass="{carriage_mass}" diaginertia="1 1 1"/>
          <body name="wheel">
            <joint name="axle" type="hinge" axis="0 1 0"/>
            <inertial pos="0 0 0" mass="{mass}" diaginertia="{axial} {axial} {axial}"/>
            <geom type="cylinder" size="{RIM} 0.02" euler="90 0 0" contype="0" conaffinity="0"/>
          </body>
        </body>
      </worldbody>
      <actuator>
        <velocity name="tow" joint="tow" kv="{2e4 * total}"/>
        <velocity name="drive" joint="axle" kv="{2e4 * axial}"/>
      </actuator>
    </mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    centre = wheel["position"]
    data.qpos[:] = [centre[0], centre[1], 0.0]
    return model, data


def drive_time(slip, omega=OMEGA, travel=TRAVEL):
    """Seconds of driving after the spin-up that cover `travel` at slip `slip`."""
    return travel / ((1.0 - slip) * omega * RIM)


def window(slip, omega=OMEGA):
    """Seconds averaged over at the end of a run: the last TAIL of the travel, at least two
    grouser passes (over which the drawbar pull is periodic)."""
    return max(2 * 2 * math.pi / (GROUSERS * omega), TAIL / ((1.0 - slip) * omega * RIM))


def run(dimension, spacing, slip, carriage=CARRIAGE, drive=None, omega=OMEGA):
    """One towed run at slip `slip`, driven at `omega` for `drive` seconds after the spin-up
    (default: `drive_time(slip)`): the history (t, x, z, vx, spin, fx, fz, mz, tow force, drive
    torque) per control step, and the wall time. The carriage weighs `carriage` times the
    wheel."""
    drive = drive_time(slip, omega) if drive is None else drive
    world = tisphi.World.from_toml(scene_text(dimension), {"simulation.spacing": spacing})
    wheel = world.body("wheel")
    model, data = mujoco_rig(wheel, carriage * wheel["mass"])
    body = model.body("wheel").id
    tow, axle = model.actuator("tow").id, model.actuator("drive").id
    end = SETTLE + RAMP + drive
    # In 3D the wheel stays at its depth in z (tisphi's axle axis).
    depth, still = [wheel["position"][2]] * (dimension - 2), [0.0] * (dimension - 2)
    history = []
    start = time.perf_counter()
    while world.time < end - 0.5 * CONTROL_DT:
        t = world.time
        spin = omega * min(max((t - SETTLE) / RAMP, 0.0), 1.0)
        data.ctrl[axle] = spin
        data.ctrl[tow] = (1.0 - slip) * spin * RIM
        x, z, turn = data.qpos
        vx, vz, w = data.qvel
        world.set_pose("wheel", [x, z] + depth, [math.cos(turn / 2), 0.0, 0.0, -math.sin(turn / 2)])
        world.set_velocity("wheel", [vx, vz] + still, [0.0, 0.0, -w])
        world.advance(CONTROL_DT)
        load = world.body("wheel")
        f, m = load["mean_force"], load["mean_moment"]
        data.xfrc_applied[body] = [f[0], 0.0, f[1], 0.0, -m[2], 0.0]
        mujoco.mj_step(model, data)
        history.append(
            (world.time, *data.qpos[:2], data.qvel[0], data.qvel[2], f[0], f[1], m[2],
             data.actuator_force[tow], data.actuator_force[axle])
        )
    return np.array(history), time.perf_counter() - start


def summary(history, slip, seconds=None):
    """Means over the last `seconds` (default `window(slip)`): set and measured slip, drawbar
    pull, towing force, vertical force, sinkage, driving torque."""
    t, x, z, vx, spin, fx, fz, mz, tow, torque = history.T
    last = t > t[-1] - (window(slip) if seconds is None else seconds)
    measured = 1.0 - np.mean(vx[last]) / (np.mean(spin[last]) * RIM)
    return {
        "slip": slip,
        "measured_slip": measured,
        "drawbar_pull": np.mean(fx[last]),
        "tow_force": np.mean(tow[last]),
        "vertical_force": np.mean(fz[last]),
        "sinkage": SURFACE - (np.mean(z[last]) - RIM),
        "torque": np.mean(torque[last]),
    }


def plot(rows, dimension, spacing, png):
    """Drawbar pull and sinkage against slip, two panels, to `png`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = [r["measured_slip"] for r in rows]
    unit = "N/m" if dimension == 2 else "N"
    weight = rows[0]["vertical_force"]
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.6), dpi=100)
    a.plot(s, [r["drawbar_pull"] for r in rows], "o-", color="tab:blue")
    a.axhline(0.0, color="grey", lw=0.8)
    a.set_xlabel("slip ratio s = 1 - v / (omega r)")
    a.set_ylabel(f"drawbar pull DP ({unit})")
    a.set_title(f"drawbar pull, load {weight:.0f} {unit}")
    b.plot(s, [1e3 * r["sinkage"] for r in rows], "s-", color="tab:brown")
    b.set_xlabel("slip ratio s = 1 - v / (omega r)")
    b.set_ylabel("sinkage (mm)")
    b.set_title("sinkage of the rim")
    for ax in (a, b):
        ax.grid(alpha=0.3)
    fig.suptitle(
        f"single-wheel rig, tisphi + MuJoCo, {dimension}D, dx = {spacing} m, omega = {OMEGA} rad/s, "
        f"{100 * TRAVEL:.0f} cm of travel",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)


def sweep(dimension, spacing, slips, png=None):
    rows = []
    print(f"{'slip':>5} {'measured':>8} {'DP':>9} {'tow':>9} {'Fz':>8} {'sinkage mm':>10} {'torque':>8} {'wall s':>7}")
    for slip in slips:
        history, wall = run(dimension, spacing, slip)
        r = summary(history, slip)
        rows.append(r)
        print(
            f"{slip:5.2f} {r['measured_slip']:8.4f} {r['drawbar_pull']:9.3f} {r['tow_force']:9.3f} "
            f"{r['vertical_force']:8.2f} {1e3 * r['sinkage']:10.3f} {r['torque']:8.4f} {wall:7.1f}",
            flush=True,
        )
    if png:
        plot(rows, dimension, spacing, png)
        table = pathlib.Path(png).with_suffix(".csv")
        keys = list(rows[0])
        lines = [",".join(keys)] + [",".join(f"{r[k]:.6g}" for k in keys) for r in rows]
        table.write_text("\n".join(lines) + "\n")
    return rows


def main():
    dimension = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    spacing = float(sys.argv[2]) if len(sys.argv) > 2 else (0.004 if dimension == 2 else 0.01)
    slips = [float(s) for s in sys.argv[3].split(",")] if len(sys.argv) > 3 else [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    png = sys.argv[4] if len(sys.argv) > 4 else None
    start = time.perf_counter()
    sweep(dimension, spacing, slips, png)
    print(f"sweep: {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
