"""One case of a study, run in this process into a folder of its own, and the row of the study's
table that it gives: the case's status, steps, simulated and wall time, the final value of each
probe, each body's mean force, moment and position over the study's window, and what the user's
function returned. The local pool and the Ray workers both run cases through `execute`, so a
case gives the same row whichever way it ran."""

from __future__ import annotations

import base64
import csv
import os
import pathlib
import socket
import tempfile
import time
import traceback

from .spec import load_function

# The columns of bodies.csv averaged over the window, by dimension.
BODY_COLUMNS = {2: ("x", "y", "fx", "fy", "mz"), 3: ("x", "y", "z", "fx", "fy", "fz", "mx", "my", "mz")}
# Outputs that stay on a remote worker when a study does not keep its frames.
LARGE = (".vtu", ".pvd", "checkpoint.bin")


def _number(value):
    """A function's result as a table cell: numbers as floats (numpy's included), text and
    flags as they are, anything else as its text."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    try:
        return float(value)
    except (TypeError, ValueError):
        return str(value)


def body_means(bodies_csv: pathlib.Path, dimension: int, window) -> dict:
    """Each body's mean of `BODY_COLUMNS` over the rows of `bodies_csv` with `window[0] <= t <=
    window[1]`, as `{"<body>.<column>": mean}` (no entry for a body without rows in it)."""
    sums, counts = {}, {}
    with open(bodies_csv, newline="") as f:
        for row in csv.DictReader(f):
            t = float(row["time"])
            if not window[0] <= t <= window[1]:
                continue
            body = row["body"]
            acc = sums.setdefault(body, [0.0] * len(BODY_COLUMNS[dimension]))
            for k, column in enumerate(BODY_COLUMNS[dimension]):
                acc[k] += float(row[column])
            counts[body] = counts.get(body, 0) + 1
    return {
        f"{body}.{column}": acc[k] / counts[body]
        for body, acc in sums.items()
        for k, column in enumerate(BODY_COLUMNS[dimension])
    }


def _window(payload: dict, end_time: float):
    if payload["window"] is not None:
        return tuple(payload["window"])
    a, b = payload["window_fraction"]
    return (a * end_time, b * end_time)


def _stage_scene(payload: dict, folder: pathlib.Path) -> pathlib.Path:
    """The study's scene and the files it names, written into `folder`."""
    scene = payload["scene"]
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in scene["files"].items():
        target = folder / name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(base64.b64decode(data))
    path = folder / scene["file"]
    path.write_text(scene["text"])
    return path


def _run_scene(payload: dict, params: dict, out: pathlib.Path) -> dict:
    from .. import SimulationError, check_scene, run_scene

    with tempfile.TemporaryDirectory(prefix="tisphi-scene-") as staging:
        path = _stage_scene(payload, pathlib.Path(staging))
        overrides = {**payload["common"], **params}
        info = check_scene(path, overrides)
        try:
            summary = run_scene(path, out, overrides, threads=payload["threads"])
        except SimulationError as e:
            return {"status": "failed", "error": str(e)}
    row = {"status": "ok", "error": None, "steps": summary["steps"], "time": summary["time"]}
    for name, value in summary["final_probes"].items():
        row[f"final.{name}"] = value
    if info["bodies"]:
        row.update(body_means(out / "bodies.csv", info["dimension"], _window(payload, info["end_time"])))
    return row


def _run_function(payload: dict, params: dict, out: pathlib.Path) -> dict:
    fn = load_function(payload["function"])
    result = fn(out_dir=str(out), **payload["common"], **params)
    row = {"status": "ok", "error": None}
    if result is None:
        return row
    if not isinstance(result, dict):
        raise TypeError(f"the study's function returned {type(result).__name__}, not a dict")
    row.update({f"result.{k}": _number(v) for k, v in result.items()})
    return row


def execute(payload: dict, case_id: str, params: dict, out) -> dict:
    """Runs the case `params` of the study `payload` into the folder `out` and returns its row.
    A numerical failure, or an exception of the user's function, is a row with status
    "failed" and the error, not an exception."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    try:
        if "scene" in payload:
            row = _run_scene(payload, params, out)
        else:
            row = _run_function(payload, params, out)
    except Exception as e:
        last = traceback.format_exception_only(type(e), e)[-1].strip()
        row = {"status": "failed", "error": last}
    row["wall_seconds"] = time.perf_counter() - start
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return {"case": case_id, **params, **row}


def pack(out: pathlib.Path, keep_frames: bool) -> dict:
    """The files of a case's folder by relative path (bytes), the frames and checkpoint left
    out unless `keep_frames`."""
    files = {}
    for path in sorted(out.rglob("*")):
        if path.is_file() and (keep_frames or not path.name.endswith(LARGE)):
            files[str(path.relative_to(out))] = path.read_bytes()
    return files


def unpack(files: dict, out: pathlib.Path) -> None:
    for name, data in files.items():
        target = out / name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(data)

