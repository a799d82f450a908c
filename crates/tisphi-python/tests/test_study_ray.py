"""tisphi.study on a two-node Ray cluster on this machine (ray_two_nodes.py), in a network
namespace of its own whose only device is the loopback, so that no Ray process can listen on or
reach another address, and in a process namespace of its own, so that no Ray process outlives
the test (a timed-out run left its cluster running before). Skipped without ray, or without
`unshare` and `ip`, unless TISPHI_REQUIRE_RAY=1 (set by .ci/run), under which it must run."""
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

HERE = pathlib.Path(__file__).resolve().parent
STUDY = HERE.parents[2] / "studies" / "plate_drag_speeds.toml"
REQUIRED = os.environ.get("TISPHI_REQUIRE_RAY") == "1"


def missing():
    try:
        import ray  # noqa: F401
    except ImportError:
        return "ray is not installed (pip install 'tisphi[ray]')"
    for tool in ("unshare", "ip"):
        if shutil.which(tool) is None:
            return f"`{tool}` is not on PATH"
    return None


def test_two_node_cluster_gives_the_local_results_and_survives_a_killed_worker(tmp_path):
    why = missing()
    if why:
        if REQUIRED:
            pytest.fail(f"TISPHI_REQUIRE_RAY=1 but {why}")
        pytest.skip(why)
    script = f'ip link set lo up && exec "{sys.executable}" "{HERE / "ray_two_nodes.py"}" "{STUDY}" "{tmp_path}"'
    # A process namespace of its own too, whose processes the kernel kills with it: `unshare`
    # dies on the timeout, its child (the namespace's first process) with it, and so every Ray
    # process the script started, which would otherwise outlive the test.
    # It takes about 110 s on an idle two-core machine; beside the other tests, which pytest-xdist
    # runs at the same time on the same cores, it took over 300 s once (2026-12-25).
    namespace = ["unshare", "--map-root-user", "--net", "--pid", "--mount-proc", "--kill-child"]
    run = subprocess.run([*namespace, "sh", "-c", script], capture_output=True, text=True, timeout=900)
    tail = (run.stdout + run.stderr)[-6000:]
    assert run.returncode == 0 and run.stdout.strip().endswith("ok"), tail
