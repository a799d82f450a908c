"""A study's cases on a Ray cluster: each case a Ray task of `threads` CPUs, run on whichever
node has them, in a scratch folder of its own; its row and its outputs (without the frames and
checkpoint if the study does not keep them) come back to the driver, which records them as they
arrive. No file system is shared: the scene's text and files travel with the task. A task whose
worker or node dies is rescheduled by Ray until the study's attempts are spent. The workers
import `tisphi` from their own Python: an install on each node, or Ray's runtime environment
(`runtime_env={"pip": ["tisphi-....whl"]}`)."""

from __future__ import annotations

import os
import pathlib
import shutil
import socket
import tempfile
import time

from .case import execute, pack, unpack
from .spec import StudyError


def _import_ray():
    try:
        import ray
    except ImportError:
        raise StudyError("running a study on Ray needs ray: pip install 'tisphi[ray]'") from None
    return ray


def check_address(address: str, timeout: float = 5.0) -> None:
    """Raises `StudyError` unless something answers at `address` ("host:port", or "auto" for
    the cluster this machine runs or RAY_ADDRESS names)."""
    if address == "auto":
        return
    host, sep, port = address.rpartition(":")
    if not sep or not port.isdigit():
        raise StudyError(f"--ray takes 'auto' or HOST:PORT, not {address!r}")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout).close()
    except OSError as e:
        raise StudyError(f"no Ray cluster answers at {address} ({e.strerror or e})") from None


def connect(address: str, runtime_env: dict | None):
    """Joins the Ray cluster at `address`, or raises `StudyError` saying why not."""
    ray = _import_ray()
    check_address(address)
    if ray.is_initialized():
        return ray
    try:
        ray.init(address=address, runtime_env=runtime_env, log_to_driver=False, configure_logging=False)
    except (ConnectionError, RuntimeError, ValueError) as e:
        raise StudyError(f"cannot join the Ray cluster at {address}: {e}") from None
    return ray


def _tracker_class(ray):
    @ray.remote(num_cpus=0)
    class Tracker:
        """Where each case runs now, and how many times it has started."""

        def __init__(self):
            self.where, self.starts = {}, {}

        def start(self, case, where):
            self.where[case] = {"where": where, "since": time.time()}
            self.starts[case] = self.starts.get(case, 0) + 1

        def end(self, case):
            self.where.pop(case, None)

        def state(self):
            return self.where, self.starts

    return Tracker


def _task(payload, case, params, keep_frames, tracker):
    import ray

    node = ray.get_runtime_context().get_node_id()
    ray.get(tracker.start.remote(case, {"node": node, "host": socket.gethostname(), "pid": os.getpid()}))
    with tempfile.TemporaryDirectory(prefix=f"tisphi-{case}-") as folder:
        out = os.path.join(folder, case)
        row = execute(payload, case, params, out)
        files = pack(pathlib.Path(out), keep_frames)
        if not keep_frames:
            # The large files stay on the worker, where the row says.
            kept = os.path.join(tempfile.gettempdir(), "tisphi-study", payload["name"], case)
            shutil.rmtree(kept, ignore_errors=True)
            shutil.copytree(out, kept)
            row["worker_folder"] = kept
    tracker.end.remote(case)
    return row, files


def run_ray(store, payload, pending, attempts, keep_frames, progress, address, runtime_env=None):
    """Runs the cases `pending` of `store`'s study on the Ray cluster at `address`."""
    ray = connect(address, runtime_env)
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

    here = ray.get_runtime_context().get_node_id()
    tracker = _tracker_class(ray).options(
        scheduling_strategy=NodeAffinitySchedulingStrategy(here, soft=False)
    ).remote()
    task = ray.remote(_task).options(
        num_cpus=payload["threads"],
        max_retries=attempts - 1,
        retry_exceptions=False,
        runtime_env={"env_vars": {"RAYON_NUM_THREADS": str(payload["threads"])}},
    )
    refs = {task.remote(payload, case, store.params[case], keep_frames, tracker): case for case in pending}
    started = time.time()
    try:
        while refs:
            done, _ = ray.wait(list(refs), num_returns=1, timeout=1.0)
            where, starts = ray.get(tracker.state.remote())
            progress.set_running(len(where))
            store.write_progress({
                c: {**w["where"], "driver_node": w["where"]["node"] == here, "since": w["since"],
                    "attempt": starts.get(c, 1)}
                for c, w in where.items()
            })
            for ref in done:
                case = refs.pop(ref)
                scratch = store.scratch_dir(case)
                shutil.rmtree(scratch, ignore_errors=True)
                try:
                    row, files = ray.get(ref)
                    unpack(files, scratch)
                except ray.exceptions.RayError as e:
                    row = {"case": case, "status": "failed",
                           "error": f"lost on the cluster after {attempts} attempts: {type(e).__name__}: {e}".splitlines()[0],
                           "wall_seconds": time.time() - started, "worker": "-"}
                row["attempts"] = ray.get(tracker.state.remote())[1].get(case, attempts)
                store.finish(row, scratch)
                progress.finished(row)
    except BaseException:
        for ref in refs:
            ray.cancel(ref, force=True)
        raise
    finally:
        store.write_progress({})
        ray.kill(tracker)
