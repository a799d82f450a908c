"""Calibration of a sand's friction angle to a run-out (tisphi.study.calibrate): the column
collapse of the paper (scenes/column_collapse.toml) is first run at a known friction angle, its
final run-out taken as the measurement; the calibration then searches the friction angle that
reproduces that run-out, starting from nothing but bounds, and is judged by how close it comes
to the known angle.

usage: python examples/calibrate_column.py [OUT] [--known DEG] [--bounds LO,HI] [--spacing DX]
           [--end T] [--method root|bounded|tune] [--ray auto|HOST:PORT]
   e.g. python examples/calibrate_column.py out/calibration --known 27 --bounds 18,36

Each run is a case of a one-case study in OUT/evaluations/phi=<value>/, so a calibration stopped
half-way goes on where it stopped when run again; the answer goes to OUT/calibration.json.
"""
import argparse
import pathlib
import time

from tisphi import study

ROOT = pathlib.Path(__file__).resolve().parents[1]
PHI = "materials.sand.friction_angle"


def main():
    cli = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    cli.add_argument("out", nargs="?", default="out/calibrate_column")
    cli.add_argument("--known", type=float, default=27.0, help="the friction angle of the 'measured' run, deg")
    cli.add_argument("--bounds", default="18,36", help="the search's bounds on the friction angle, deg")
    cli.add_argument("--spacing", type=float, default=0.004, help="particle spacing of every run, m")
    cli.add_argument("--end", type=float, default=0.8, help="simulated time of every run, s")
    cli.add_argument("--method", default="root", choices=["root", "bounded", "tune"])
    cli.add_argument("--ray", help="run the evaluations on this Ray cluster")
    args = cli.parse_args()
    lo, hi = (float(b) for b in args.bounds.split(","))
    common = {"simulation.spacing": args.spacing, "simulation.end_time": args.end, "output.interval": args.end}
    out = pathlib.Path(args.out)
    start = time.perf_counter()
    measured = study.Study(name="measured", scene=str(ROOT / "scenes" / "column_collapse.toml"), common=common,
                           cases=[{PHI: args.known}], threads=study.cores())
    [row] = study.run(measured, out / "measured", ray=args.ray, quiet=True)
    target = row["final.runout"]
    print(f"'measured' run-out at phi = {args.known} deg: {target:.5f} m")
    # One run at a time, on every core.
    search = study.Study(name="search", scene=str(ROOT / "scenes" / "column_collapse.toml"), common=common,
                         cases=[{}], threads=study.cores())
    answer = study.calibrate(search, PHI, (lo, hi), target, "final.runout", out, method=args.method,
                             tolerance=0.05, max_runs=20, ray=args.ray)
    print(f"calibrated phi = {answer['value']:.3f} deg (known {args.known} deg, "
          f"off by {answer['value'] - args.known:+.3f} deg) in {answer['runs']} runs, "
          f"{time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
