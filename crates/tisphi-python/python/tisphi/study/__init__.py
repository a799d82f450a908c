"""Studies of many runs: a base scene (or a Python function, e.g. a MuJoCo co-simulation) and a
table of cases (a grid, a list, a seeded Latin hypercube over `--set` keys or the function's
arguments), run on this machine's cores or on a Ray cluster, with every finished case kept as it
comes in, and a calibration that searches a parameter for a target.

    from tisphi import study
    s = study.Study(name="speeds", scene="scenes/plate_drag.toml",
                    common={"simulation.spacing": 0.004},
                    cases=study.grid({"bodies.0.velocity_schedule.1.1": [0.1, 0.2, 0.5]}))
    rows = study.run(s, "out/speeds")            # or ray="auto", or ray="HOST:PORT"

or from a TOML file: `python -m tisphi.study STUDY.toml` (see `load` for its tables). The folder
holds `study.json`, `journal.jsonl`, `results.csv`, `results.parquet` and `cases/<case>/`; a
rerun in it runs only the unfinished cases (and the failed ones with `retry_failed`).
"""

from __future__ import annotations

import os
import pathlib

from .calibrate import calibrate
from .progress import Progress
from .spec import Study, StudyError, grid, latin_hypercube, load
from .store import RUN_COLUMNS, Store

__all__ = ["Study", "StudyError", "grid", "latin_hypercube", "load", "run", "calibrate", "cores", "RUN_COLUMNS"]


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def run(study, out=None, *, jobs=None, ray=None, retry_failed=False, restart=False, quiet=False,
        runtime_env=None, in_process=False) -> list:
    """Runs the cases of `study` (a `Study`, or the path of a study file) that have no row in
    the folder `out` yet (default `out/<study name>`), and returns the table: a row (dict) per
    finished case, in case order. Locally, `jobs` cases at a time (default: one per core, each
    on the study's `threads`); with `ray` ("auto" or "HOST:PORT") on that Ray cluster, the
    packages reaching its workers by their own install or `runtime_env`. `retry_failed` runs
    the failed cases again; `restart` clears a folder that holds another study; `in_process`
    runs the cases one after another in this process (for debugging, or inside a Ray Tune
    trial; a crash of a case then ends the study). A bad study, a folder of another study or a
    Ray address that does not answer raise `StudyError` before anything runs; Ctrl-C raises
    KeyboardInterrupt after keeping what finished."""
    if isinstance(study, (str, os.PathLike)):
        study = load(study)
    else:
        study.check()
    return run_checked(study, out, jobs=jobs, ray=ray, retry_failed=retry_failed, restart=restart,
                       quiet=quiet, runtime_env=runtime_env, in_process=in_process)


def run_checked(study, out, *, jobs, ray, retry_failed, restart, quiet, runtime_env, in_process) -> list:
    """`run` of a study already checked (as `load` checks it)."""
    if jobs is not None and (not isinstance(jobs, int) or jobs < 1):
        raise StudyError(f"jobs must be a whole number >= 1, not {jobs!r}")
    if ray is not None:
        from .cluster import connect

        connect(ray, runtime_env)
    payload = study.payload()
    store = Store(pathlib.Path("out") / study.name if out is None else out, study, payload, restart=restart)
    pending = store.pending(retry_failed)
    progress = Progress(len(pending), len(store.rows), quiet)
    try:
        if in_process:
            from .local import run_inline

            run_inline(store, payload, pending, progress)
        elif ray is None:
            from .local import run_local

            run_local(store, payload, pending, jobs or max(1, cores() // study.threads), study.attempts, progress)
        else:
            from .cluster import run_ray

            run_ray(store, payload, pending, study.attempts, study.keep_frames, progress, ray, runtime_env)
    finally:
        progress.close()
    return store.table()
