"""Run by test_study_ray.py in a network namespace of its own with only the loopback device (so
that nothing can listen on or reach another address): starts a Ray cluster of two nodes (a head
and a second node, one CPU each, both at 127.0.0.1), runs the coarse plate-drag speed study on it
and on this machine's cores, and checks that the tables and the cases' outputs are the same bit
for bit; then runs it on the cluster again, leaving the frames on the workers, kills the worker
process of a case running on the second node, and checks that every case still finishes, once,
with the same results; and calibrates x of x^3 = 2 through Ray Tune on the cluster.

usage: python ray_two_nodes.py STUDY.toml WORK_DIR     (prints "ok" at the end)
"""
import dataclasses
import json
import os
import pathlib
import secrets
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

from tisphi import study

PORT = 6397


def ray(*args):
    cli = pathlib.Path(sys.executable).with_name("ray")
    r = subprocess.run([str(cli), *args], capture_output=True, text=True, timeout=120)
    if r.returncode != 0:
        raise SystemExit(f"ray {' '.join(args)} failed:\n{r.stdout}{r.stderr}")


def start(work):
    token = work / "token"
    token.write_text(secrets.token_hex(32) + "\n")
    os.environ["RAY_AUTH_TOKEN_PATH"] = str(token)
    common = ["--node-ip-address", "127.0.0.1", "--num-cpus", "1", "--object-store-memory", "100000000",
              "--disable-usage-stats"]
    # Ray's sockets live under its temporary folder, whose path must stay short (a Unix socket's
    # path is limited to 107 bytes).
    temp = tempfile.mkdtemp(prefix="ray-", dir="/tmp")
    (work / "ray-temp").write_text(temp)
    ray("start", "--head", "--port", str(PORT), "--include-dashboard", "false", "--temp-dir", temp, *common)
    ray("start", "--address", f"127.0.0.1:{PORT}", *common)


def physics(rows):
    """The rows without the columns that say how a case ran (wall time, worker, attempts)."""
    return [{k: v for k, v in r.items() if k not in study.RUN_COLUMNS} for r in rows]


def same_outputs(a, b, case):
    for name in ("bodies.csv", "probes.csv", "final.csv"):
        x = (a / "cases" / case / name).read_bytes()
        y = (b / "cases" / case / name).read_bytes()
        assert x == y, f"{case}/{name} differs between {a} and {b}"


def kill_on_second_node(folder, killed):
    """Kills the worker of the first case seen running away from the driver's node."""
    deadline = time.time() + 120
    while time.time() < deadline and not killed:
        try:
            running = json.loads((folder / "progress.json").read_text())["running"]
        except (OSError, ValueError, KeyError):
            running = {}
        for case, where in running.items():
            if not where["driver_node"] and where["attempt"] == 1:
                os.kill(where["pid"], signal.SIGKILL)
                killed.append(case)
                return
        time.sleep(0.05)


def cube(out_dir, x):
    return {"value": x ** 3}


def main(spec, work):
    work = pathlib.Path(work)
    work.mkdir(parents=True, exist_ok=True)
    s = study.load(spec)
    local = study.run(s, work / "local", jobs=2, quiet=True)
    assert all(r["status"] == "ok" for r in local), local
    start(work)
    try:
        address = f"127.0.0.1:{PORT}"
        first = study.run(s, work / "ray", ray=address, quiet=True)
        assert physics(first) == physics(local), "the Ray table differs from the local one"
        for r in local:
            same_outputs(work / "local", work / "ray", r["case"])
        nodes = {r["worker"] for r in first}
        assert len({w.split(":")[1] for w in nodes}) >= 2, f"one worker ran every case: {nodes}"
        # The second run leaves the frames and checkpoints on the workers.
        killed = []
        killer = threading.Thread(target=kill_on_second_node, args=(work / "ray-killed", killed))
        killer.start()
        second = study.run(dataclasses.replace(s, keep_frames=False), work / "ray-killed", ray=address, quiet=True)
        killer.join()
        assert killed, "no case was seen running on the second node"
        journal = [json.loads(l) for l in (work / "ray-killed" / "journal.jsonl").read_text().splitlines()]
        assert sorted(j["case"] for j in journal) == [r["case"] for r in local], "a case finished twice or not at all"
        assert physics(second) == physics(local), "the table after the kill differs from the local one"
        attempts = {r["case"]: r["attempts"] for r in second}
        assert attempts[killed[0]] == 2, f"the killed case {killed[0]} ran {attempts[killed[0]]} times"
        for r in local:
            same_outputs(work / "local", work / "ray-killed", r["case"])
        for r in second:
            here = work / "ray-killed" / "cases" / r["case"]
            there = pathlib.Path(r["worker_folder"])
            assert not list(here.glob("*.vtu")) and not (here / "checkpoint.bin").exists(), here
            assert list(there.glob("*.vtu")) and (there / "checkpoint.bin").exists(), there
            shutil.rmtree(there)
        print(f"killed the worker of {killed[0]}; attempts {attempts}")
        tuned = study.calibrate(study.Study(name="cube", function=cube, cases=[{}]), "x", (0.0, 3.0), 2.0,
                                "result.value", work / "tune", method="tune", max_runs=12, quiet=True)
        assert tuned["runs"] == 12 and abs(tuned["value"] - 2.0 ** (1 / 3)) < 0.2, tuned
        print(f"Ray Tune: x = {tuned['value']:.4f} against {2.0 ** (1 / 3):.4f} in {tuned['runs']} trials")
    finally:
        import ray as ray_module

        ray_module.shutdown()
        ray("stop", "--force")
        shutil.rmtree((work / "ray-temp").read_text(), ignore_errors=True)
    print("ok")


if __name__ == "__main__":
    main(*sys.argv[1:])
