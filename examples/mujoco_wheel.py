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

The rig's settings are a `Rig`: spacing, axle speed, the vertical load (a counterweight on the
carriage sets it, as on a soil-bin rig), a scale of wheel and bin, and overrides of the scene's
keys (`materials.sand.friction_angle = 31.8`, say).

usage: python examples/mujoco_wheel.py [2|3] [SPACING] [SLIPS] [PNG] [--load L1,L2,..]
           [--omega W] [--scale K] [--sand loose|dense] [--smooth] [--rim-friction D1,D2,..]
           [--set KEY=VALUE ...] [--out DIR] [--jobs N]
   e.g. python examples/mujoco_wheel.py 2 0.004 0,0.1,0.2,0.3,0.4,0.5,0.6 docs/wheel_rig_2d.png
        python examples/mujoco_wheel.py 3 0.01 0,0.2,0.4,0.6 docs/wheel_rig_3d.png
        python examples/mujoco_wheel.py 2 0.005 0,0.2,0.5,0.8 loads.png --load 0.5,1,1.5
        python examples/mujoco_wheel.py 2 0.004 0,0.1,0.2,0.3,0.4,0.5,0.6 docs/wheel_rig_coulomb_2d.png \
            --load 1 --sand dense --smooth --rim-friction rough,21.2
(the PNG needs matplotlib; the figures go to a CSV beside it, one curve per load and rim.)
Each curve is a study (tisphi.study) of one case per slip in a folder of its own under --out,
the slips run side by side, one per core: a sweep stopped half-way goes on where it stopped when
the same command is run again. studies/wheel_slips.toml is the 2D sweep as a study file.
"""
import argparse
import dataclasses
import hashlib
import math
import pathlib
import re
import time
import tomllib

import mujoco
import numpy as np

import tisphi

ROOT = pathlib.Path(__file__).resolve().parents[1]
RIM = 0.05  # m, the wheel's rim radius (its grousers reach 0.058 m), at scale 1
SURFACE = 0.08  # m, height of the sand's surface in both scenes, at scale 1
GRAVITY = 9.81  # m/s^2, as in both scenes
GROUSERS = 8
SETTLE, RAMP = 0.1, 0.05  # s
TAIL = 0.05  # m of travel averaged over, at scale 1
CONTROL_DT = 2.5e-4  # s
# The two sands of the paper: the loose one of its column collapse (wheel.toml's own, phi =
# 21.9 deg) and the dense one of its vertical intrusion (plate_vertical.toml, phi = 31.8 deg).
SANDS = {"loose": "wheel.toml", "dense": "plate_vertical.toml"}


def sand_overrides(name):
    """The overrides that give the wheel scene the sand of the bundled scene `SANDS[name]`."""
    if name not in SANDS:
        raise ValueError(f"unknown sand {name!r}: one of {', '.join(SANDS)}")
    material = tomllib.loads((ROOT / "scenes" / SANDS[name]).read_text())["materials"]["sand"]
    return tuple((f"materials.sand.{k}", v) for k, v in material.items() if k != "model")


@dataclasses.dataclass(frozen=True)
class Rig:
    """One rig: `dimension` 2 (plane strain, per metre of width) or 3; particle `spacing` (m);
    axle speed `omega` (rad/s); `travel` (m) of sand driven over after the spin-up, whatever the
    slip; vertical `load` on the sand in wheel weights (the default, 1 + `carriage`, is wheel
    and carriage with no counterweight); carriage mass `carriage` in wheel masses; `scale`
    enlarges wheel, bin and travel alike (2D only; omega is divided by it, so the travel speed
    stays); `smooth` a plain rim of radius RIM without the grousers (2D); `sand` one of
    `SANDS`; `rim_friction` the friction angle (degrees) of the wheel's surface (rim and
    grousers) against the sand, a Coulomb one that slips (default: rough, no-slip); `overrides`
    of the scene's keys."""

    dimension: int = 2
    spacing: float = 0.004
    omega: float = 4.0
    travel: float = 0.12
    load: float | None = None
    carriage: float = 0.5
    scale: float = 1.0
    smooth: bool = False
    sand: str = "loose"
    rim_friction: float | None = None
    overrides: tuple = ()

    def __post_init__(self):
        if self.dimension not in (2, 3):
            raise ValueError(f"dimension must be 2 or 3, not {self.dimension}")
        for name in ("spacing", "omega", "travel", "carriage", "scale"):
            if not 0.0 < getattr(self, name) < math.inf:
                raise ValueError(f"{name} must be positive and finite, not {getattr(self, name)}")
        if self.load is not None and not 0.0 < self.load < math.inf:
            raise ValueError(f"the load must be positive and finite (in wheel weights), not {self.load}")
        sand_overrides(self.sand)
        if self.rim_friction is not None and not 0.0 <= self.rim_friction < 90.0:
            raise ValueError(f"the rim's friction angle must lie in [0, 90) degrees, not {self.rim_friction}")

    @property
    def rim(self):
        return RIM * self.scale

    @property
    def surface(self):
        return SURFACE * self.scale

    @property
    def spin(self):
        """The set axle speed, rad/s."""
        return self.omega / self.scale

    @property
    def weights(self):
        """The vertical load in wheel weights."""
        return 1.0 + self.carriage if self.load is None else self.load

    def drive_time(self, slip):
        """Seconds of driving after the spin-up that cover the travel at slip `slip`."""
        return self.travel * self.scale / ((1.0 - slip) * self.spin * self.rim)

    def window(self, slip):
        """Seconds averaged over at the end of a run: the last TAIL of the travel, at least two
        grouser passes (over which the drawbar pull is periodic)."""
        passes = 2 * 2 * math.pi / (GROUSERS * self.spin)
        return max(passes, TAIL * self.scale / ((1.0 - slip) * self.spin * self.rim))

    def folder(self):
        """A folder name for this rig's sweep: its dimension, spacing and a hash of the rest."""
        digest = hashlib.sha256(repr(self).encode()).hexdigest()[:8]
        return f"{self.dimension}d-dx{self.spacing:g}-{digest}"

    def label(self):
        phi = dict(sand_overrides(self.sand))["materials.sand.friction_angle"]
        parts = [f"{self.sand} sand (phi {phi:g} deg)", f"load {self.weights:g} W"]
        if self.smooth:
            parts.append("no grousers")
        if self.scale != 1.0:
            parts.append(f"r = {self.rim:g} m")
        parts.append("no-slip rim" if self.rim_friction is None else f"rim delta {self.rim_friction:g} deg")
        parts += [f"{k} = {v}" for k, v in self.overrides]
        return ", ".join(parts)


def _scaled(text, scale):
    """The 2D scene with every length of its geometry times `scale`."""
    if scale == 1.0:
        return text

    def times(match):
        return re.sub(r"-?\d+\.\d*(?:e-?\d+)?", lambda m: f"{float(m.group(0)) * scale:.9g}", match.group(0))

    text = re.sub(r"vertices = \[.*?\n\]", times, text, flags=re.S)
    return re.sub(r"^(min|max|centre|radius) = (\[[^\]]*\]|\S+)", times, text, flags=re.M)


def scene_text(rig):
    """The bundled wheel scene with the wheel prescribed in every degree of freedom (MuJoCo
    commands it), its mesh path made absolute, its surface of friction angle
    `rig.rim_friction`, scaled by `rig.scale`."""
    def edit(text, old, new):
        if old not in text:
            raise ValueError(f"the bundled wheel scene no longer holds {old!r}")
        return text.replace(old, new)

    if rig.dimension == 2:
        text = (ROOT / "scenes" / "wheel.toml").read_text()
        text = edit(text, 'angular_velocity = [-4.0]\nfree = ["x", "y"]', "velocity = [0.0, 0.0]\nangular_velocity = [0.0]")
        if rig.smooth:
            # The outline's centre, the rim's lowest point 0.5 mm above the sand as the grousered
            # wheel's is.
            plain = f'shape = "ball"\ncentre = [0.08, {SURFACE + 0.0005 + RIM:.4f}]\nradius = {RIM}\n'
            text = edit(text, 'shape = "polygon"\n', plain)
            text, found = re.subn(r"vertices = \[\n.*?\n\]\n", "", text, count=1, flags=re.S)
            if found != 1:
                raise ValueError("the bundled wheel scene no longer holds its outline's vertices")
    elif rig.scale != 1.0 or rig.smooth:
        raise ValueError("the 3D rig's wheel is the grousered mesh: scale or smooth it in scenes/meshes/make_meshes.py")
    else:
        text = (ROOT / "scenes" / "wheel_3d.toml").read_text()
        mesh = (ROOT / "scenes" / "meshes" / "wheel.obj").as_posix()
        text = edit(text, 'file = "meshes/wheel.obj"', f'file = "{mesh}"')
        text = edit(
            text,
            'angular_velocity = [0.0, 0.0, -4.0]\nfree = ["x", "y"]',
            "velocity = [0.0, 0.0, 0.0]\nangular_velocity = [0.0, 0.0, 0.0]",
        )
    if rig.rim_friction is not None:
        text = edit(text, 'name = "wheel"\n', f'name = "wheel"\nfriction_angle = {rig.rim_friction}\n')
    return _scaled(text, rig.scale)


def mujoco_rig(wheel, carriage_mass, rim):
    """The rig in MuJoCo, the wheel with tisphi's mass and axial inertia, its centre where
    tisphi built it. Velocity servos stiff enough to hold their set speeds within 0.1%
    (integrated implicitly)."""
    mass = wheel["mass"]
    axial = wheel["inertia"][2][2]
    total = mass + carriage_mass
    xml = f"""
    <mujoco>
      <option gravity="0 0 -{GRAVITY}" integrator="implicitfast" timestep="{CONTROL_DT}"/>
      <worldbody>
        <body name="carriage">
          <joint name="tow" type="slide" axis="1 0 0"/>
          <joint name="heave" type="slide" axis="0 0 1"/>
          <inertial pos="0 0 0" mass="{carriage_mass}" diaginertia="1 1 1"/>
          <body name="wheel">
            <joint name="axle" type="hinge" axis="0 1 0"/>
            <inertial pos="0 0 0" mass="{mass}" diaginertia="{axial} {axial} {axial}"/>
            <geom type="cylinder" size="{rim} 0.02" euler="90 0 0" contype="0" conaffinity="0"/>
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


def run(rig, slip, drive=None):
    """One towed run of `rig` at slip `slip` (0 <= slip < 1), driven for `drive` seconds after
    the spin-up (default: `rig.drive_time(slip)`): the history (t, x, z, vx, spin, fx, fz, mz,
    tow force, drive torque) per control step, and the wall time."""
    if not 0.0 <= slip < 1.0:
        raise ValueError(f"a towed run needs a slip in [0, 1), not {slip}")
    drive = rig.drive_time(slip) if drive is None else drive
    overrides = {"simulation.spacing": rig.spacing, **dict(sand_overrides(rig.sand)), **dict(rig.overrides)}
    world = tisphi.World.from_toml(scene_text(rig), overrides)
    wheel = world.body("wheel")
    model, data = mujoco_rig(wheel, rig.carriage * wheel["mass"], rig.rim)
    body = model.body("wheel").id
    counterweight = (1.0 + rig.carriage - rig.weights) * wheel["mass"] * GRAVITY
    data.xfrc_applied[model.body("carriage").id] = [0.0, 0.0, counterweight, 0.0, 0.0, 0.0]
    tow, axle = model.actuator("tow").id, model.actuator("drive").id
    end = SETTLE + RAMP + drive
    # In 3D the wheel stays at its depth in z (tisphi's axle axis).
    depth, still = [wheel["position"][2]] * (rig.dimension - 2), [0.0] * (rig.dimension - 2)
    history = []
    start = time.perf_counter()
    while world.time < end - 0.5 * CONTROL_DT:
        t = world.time
        spin = rig.spin * min(max((t - SETTLE) / RAMP, 0.0), 1.0)
        data.ctrl[axle] = spin
        data.ctrl[tow] = (1.0 - slip) * spin * rig.rim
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


def summary(rig, history, slip, seconds=None):
    """Means over the last `seconds` (default `rig.window(slip)`): set and measured slip,
    drawbar pull, towing force, vertical force, sinkage, driving torque."""
    t, x, z, vx, spin, fx, fz, mz, tow, torque = history.T
    last = t > t[-1] - (rig.window(slip) if seconds is None else seconds)
    measured = 1.0 - np.mean(vx[last]) / (np.mean(spin[last]) * rig.rim)
    return {
        "slip": slip,
        "measured_slip": measured,
        "drawbar_pull": np.mean(fx[last]),
        "tow_force": np.mean(tow[last]),
        "vertical_force": np.mean(fz[last]),
        "sinkage": rig.surface - (np.mean(z[last]) - rig.rim),
        "torque": np.mean(torque[last]),
    }


def plot(curves, png):
    """Drawbar pull over load and sinkage against slip, two panels, one curve per `(rig, rows)`
    of `curves`, to `png`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rig = curves[0][0]
    rows_of_legend = (len(curves) + 1) // 2
    unit = "N/m" if rig.dimension == 2 else "N"
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.6 + 0.25 * rows_of_legend), dpi=100)
    for rig, rows in curves:
        s = [r["measured_slip"] for r in rows]
        weight = np.mean([r["vertical_force"] for r in rows])
        label = f"{rig.label()} ({weight:.3g} {unit})"
        a.plot(s, [r["drawbar_pull"] / weight for r in rows], "o-", label=label)
        b.plot(s, [1e3 * r["sinkage"] for r in rows], "s-", label=label)
    a.axhline(0.0, color="grey", lw=0.8)
    a.set_ylabel("drawbar pull / load DP/W")
    a.set_title("drawbar pull")
    b.set_ylabel("sinkage (mm)")
    b.set_title("sinkage of the rim")
    for ax in (a, b):
        ax.set_xlabel("slip ratio s = 1 - v / (omega r)")
        ax.grid(alpha=0.3)
    fig.suptitle(
        f"single-wheel rig, tisphi + MuJoCo, {rig.dimension}D, dx = {rig.spacing:g} m, "
        f"omega = {rig.spin:g} rad/s, {100 * rig.travel * rig.scale:.0f} cm of travel",
        fontsize=10,
    )
    fig.legend(*a.get_legend_handles_labels(), loc="lower center", ncol=2, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.03 + 0.035 * rows_of_legend, 1, 1))
    fig.savefig(png)
    plt.close(fig)


def slip_case(out_dir, slip, dimension=2, spacing=0.004, omega=Rig.omega, travel=Rig.travel, load=None,
              carriage=Rig.carriage, scale=1.0, smooth=False, sand="loose", rim_friction=None, overrides=()):
    """One towed run at slip `slip` of the rig of the other arguments (the fields of `Rig`, its
    overrides as [key, value] pairs), as a case of a study (tisphi.study): its history goes to
    `out_dir/history.csv`; returns the means of `summary` and the run's wall time."""
    rig = Rig(dimension, spacing, omega, travel, load, carriage, scale, smooth, sand, rim_friction,
              tuple(tuple(kv) for kv in overrides))
    history, wall = run(rig, slip)
    np.savetxt(pathlib.Path(out_dir) / "history.csv", history, delimiter=",", comments="",
               header="t,x,z,vx,spin,fx,fz,mz,tow_force,drive_torque")
    return {**summary(rig, history, slip), "run_seconds": wall}


def sweep(rig, slips, out, jobs=None):
    """The rows of `summary` at each slip of `slips`: a study of one case per slip in the folder
    `out` (resumable: the slips already run there are not run again), `jobs` slips at a time
    (default one per core), longest first, printed in the order of `slips` when all are in."""
    from tisphi import study

    common = {**dataclasses.asdict(rig), "overrides": [list(kv) for kv in rig.overrides]}
    # The longest runs (the highest slips drive slowest over the same sand) first, so that the
    # cores stay busy to the end.
    order = sorted(slips, key=rig.drive_time, reverse=True)
    s = study.Study(name=pathlib.Path(out).name, function=f"{pathlib.Path(__file__).resolve()}:slip_case",
                    common=common, cases=[{"slip": slip} for slip in order])
    table = sorted(study.run(s, out, jobs=jobs), key=lambda r: slips.index(r["slip"]))
    if failed := [r for r in table if r["status"] != "ok"]:
        raise RuntimeError(f"{len(failed)} slips failed, the first: {failed[0]['error']}")
    rows = [{k[len("result."):]: v for k, v in r.items() if k.startswith("result.") and k != "result.run_seconds"}
            for r in table]
    print(f"{rig.label()}  ({out})")
    print(f"{'slip':>5} {'measured':>8} {'DP':>9} {'tow':>9} {'Fz':>8} {'sinkage mm':>10} {'torque':>8} {'wall s':>7}")
    for r, t in zip(rows, table):
        print(
            f"{r['slip']:5.2f} {r['measured_slip']:8.4f} {r['drawbar_pull']:9.3f} {r['tow_force']:9.3f} "
            f"{r['vertical_force']:8.2f} {1e3 * r['sinkage']:10.3f} {r['torque']:8.4f} {t['result.run_seconds']:7.1f}",
            flush=True,
        )
    return rows


def write(curves, png):
    """The figure and, beside it, a CSV of every curve's rows."""
    plot(curves, png)
    keys = ["sand", "wheel", "rim_friction", "load", *curves[0][1][0]]
    lines = [",".join(keys)]
    for rig, rows in curves:
        wheel = ["smooth" if rig.smooth else "grousered", "rough" if rig.rim_friction is None else f"{rig.rim_friction:g}"]
        lines += [",".join([rig.sand, *wheel] + [f"{v:.6g}" for v in [rig.weights, *r.values()]]) for r in rows]
    pathlib.Path(png).with_suffix(".csv").write_text("\n".join(lines) + "\n")


def _value(text):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return {"true": True, "false": False}.get(text, text)


def _numbers(option, text, **words):
    """The comma-separated numbers of `text`, each word of `words` standing for its value."""
    values = []
    for item in (part.strip() for part in text.split(",")):
        if item in words:
            values.append(words[item])
            continue
        try:
            values.append(float(item))
        except ValueError:
            named = "".join(f" or {w!r}" for w in words)
            raise ValueError(f"{option} takes comma-separated numbers{named}, not {item!r}") from None
    return values


def main():
    cli = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    cli.add_argument("dimension", type=int, nargs="?", default=2, choices=[2, 3])
    cli.add_argument("spacing", type=float, nargs="?")
    cli.add_argument("slips", nargs="?", default="0,0.1,0.2,0.3,0.4,0.5,0.6")
    cli.add_argument("png", nargs="?")
    cli.add_argument("--load", help="vertical loads in wheel weights, comma-separated (default 1.5)")
    cli.add_argument("--omega", type=float, default=Rig.omega, help="axle speed at scale 1, rad/s")
    cli.add_argument("--scale", type=float, default=1.0, help="wheel and bin enlarged by this (2D)")
    cli.add_argument("--sand", default="loose", choices=list(SANDS), help="the paper's loose or dense sand")
    cli.add_argument("--smooth", action="store_true", help="a plain rim without grousers (2D)")
    cli.add_argument("--rim-friction", metavar="DEG,..", help="the wheel's surface (rim and grousers) a Coulomb one of these friction angles, comma-separated, 'rough' for the default no-slip one; a curve for each angle and load")
    cli.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a scene key")
    cli.add_argument("--out", default="out/wheel_rig", help="the studies' folder: a study per curve, one case per slip (default out/wheel_rig)")
    cli.add_argument("--jobs", type=int, help="slips run at a time, one thread each (default: one per core)")
    args = cli.parse_args()
    spacing = args.spacing or (0.004 if args.dimension == 2 else 0.01)
    try:
        if bad := [item for item in args.set if "=" not in item]:
            raise ValueError(f"--set takes KEY=VALUE, not {bad[0]!r}")
        overrides = tuple((k, _value(v)) for k, v in (item.split("=", 1) for item in args.set))
        loads = [None] if args.load is None else _numbers("--load", args.load)
        frictions = [None] if args.rim_friction is None else _numbers("--rim-friction", args.rim_friction, rough=None)
        slips = _numbers("slips", args.slips)
        rigs = [Rig(args.dimension, spacing, args.omega, load=load, scale=args.scale, sand=args.sand,
                    smooth=args.smooth, rim_friction=delta, overrides=overrides) for delta in frictions for load in loads]
        if not all(0.0 <= s < 1.0 for s in slips):
            raise ValueError(f"slips must lie in [0, 1): {args.slips}")
    except ValueError as error:
        cli.error(str(error))
    start = time.perf_counter()
    curves = [(rig, sweep(rig, slips, pathlib.Path(args.out) / rig.folder(), args.jobs)) for rig in rigs]
    if args.png:
        write(curves, args.png)
    print(f"sweep: {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
