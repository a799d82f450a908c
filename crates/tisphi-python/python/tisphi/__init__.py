"""tisphi: smoothed particle hydrodynamics of granular ground, water and the rigid bodies that
move through them, as a ground model a robot simulator drives.

    import tisphi
    world = tisphi.World.from_file("scenes/plate_drag.toml", {"simulation.spacing": 0.004})
    world.set_velocity("plate", [0.1, 0.0])
    world.advance(1e-3)
    print(world.body("plate")["mean_force"])

`tisphi.run_scene` runs a scene file as `tisphi run` does, `tisphi.check_scene` validates one,
and `tisphi.study` runs studies of many cases (sweeps, calibrations) locally or on Ray.

Units are SI; stress is negative in compression.
"""

from ._tisphi import SimulationError, World, check_scene, run_scene

__all__ = ["World", "SimulationError", "check_scene", "run_scene"]
