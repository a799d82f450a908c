"""The cost of driving tisphi from Python (issue 12): a loop of `advance(1 ms)` calls against
`tisphi run` of the same scene with probes every 1 ms (so that both take the same steps), and
the time to fetch the particle positions as a numpy array.

usage: python crates/tisphi-python/bench.py [SPACING ...]   (tisphi on PATH or target/release)

Run it on a quiet machine; it prints one row per spacing.
"""
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import tisphi

ROOT = pathlib.Path(__file__).resolve().parents[2]
BINARY = os.environ.get("TISPHI_BIN", str(ROOT / "target" / "release" / "tisphi"))
SCENE = ROOT / "scenes" / "plate_drag.toml"
INTERVAL = 1e-3


def run_binary(spacing, end):
    with tempfile.TemporaryDirectory() as out:
        args = [BINARY, "run", str(SCENE), "--out", out, "--quiet", "--threads", "2"]
        for k, v in {
            "simulation.spacing": spacing,
            "simulation.end_time": end,
            "output.probe_interval": INTERVAL,
            "output.interval": end,
        }.items():
            args += ["--set", f"{k}={v!r}"]
        t = time.perf_counter()
        subprocess.run(args, check=True, capture_output=True)
        return time.perf_counter() - t


def run_python(spacing, intervals):
    t = time.perf_counter()
    world = tisphi.World.from_file(SCENE, {"simulation.spacing": spacing})
    for _ in range(intervals):
        world.advance(INTERVAL)
        world.body("plate")
    elapsed = time.perf_counter() - t
    fetch = []
    for _ in range(20):
        t = time.perf_counter()
        world.positions()
        fetch.append(time.perf_counter() - t)
    return elapsed, len(world), world.steps, min(fetch)


def main():
    spacings = [float(s) for s in sys.argv[1:]] or [0.002, 0.00044]
    print(f"{'spacing':>9} {'particles':>10} {'steps':>7} {'run s':>8} {'python s':>9} {'overhead':>9} {'positions ms':>13}")
    for dx in spacings:
        intervals = 5 if dx < 0.001 else 100
        end = 0.0
        for _ in range(intervals):
            end += INTERVAL
        run = run_binary(dx, end)
        py, n, steps, fetch = run_python(dx, intervals)
        print(f"{dx:>9} {n:>10} {steps:>7} {run:>8.2f} {py:>9.2f} {100 * (py / run - 1):>8.1f}% {1e3 * fetch:>13.2f}")


if __name__ == "__main__":
    main()
