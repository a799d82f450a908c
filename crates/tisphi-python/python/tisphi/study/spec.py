"""What a study is: a base scene (or a Python function) and a table of cases, each case a set of
`--set`-style keys (or the function's keyword arguments), read from a small TOML file or built in
Python, and checked whole before anything runs."""

from __future__ import annotations

import base64
import dataclasses
import hashlib
import importlib
import inspect
import itertools
import json
import math
import pathlib
import runpy
import sys
from typing import Any, Callable, Mapping, Sequence

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.9 and 3.10
    import tomli as tomllib


class StudyError(ValueError):
    """A study that cannot run as written; the message names the problem."""


Value = Any
Case = dict


def flatten(table: Mapping[str, Any], prefix: str = "") -> dict:
    """`{"simulation": {"spacing": 0.004}}` as `{"simulation.spacing": 0.004}`, so that a TOML
    study may write a key quoted or as nested tables."""
    out = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, name + "."))
        else:
            out[name] = value
    return out


def grid(axes: Mapping[str, Sequence[Value]]) -> list[Case]:
    """Every combination of the values of `axes` (`{key: [values]}`), the last key varying
    fastest."""
    for key, values in axes.items():
        if isinstance(values, (str, bytes)) or not isinstance(values, Sequence):
            raise StudyError(f"grid: `{key}` must be a list of values, not {values!r}")
        if len(values) == 0:
            raise StudyError(f"grid: `{key}` has an empty list of values")
    keys = list(axes)
    return [dict(zip(keys, combo)) for combo in itertools.product(*(axes[k] for k in keys))]


def latin_hypercube(ranges: Mapping[str, Sequence[float]], samples: int, seed: int) -> list[Case]:
    """`samples` cases over the bounded `ranges` (`{key: [low, high]}`) by a Latin hypercube
    (scipy.stats.qmc, seeded: the same seed gives the same cases)."""
    if not isinstance(samples, int) or isinstance(samples, bool) or samples < 1:
        raise StudyError(f"latin_hypercube: samples must be a whole number >= 1, not {samples!r}")
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise StudyError(f"latin_hypercube: seed must be a whole number, not {seed!r}")
    if not ranges:
        raise StudyError("latin_hypercube: no ranges")
    bounds = []
    for key, pair in ranges.items():
        ok = isinstance(pair, Sequence) and len(pair) == 2 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in pair
        )
        if not ok:
            raise StudyError(f"latin_hypercube: `{key}` must be a range [low, high] of numbers, not {pair!r}")
        if not pair[0] < pair[1]:
            raise StudyError(f"latin_hypercube: `{key}` has an empty range [{pair[0]}, {pair[1]}]")
        bounds.append((float(pair[0]), float(pair[1])))
    try:
        from scipy.stats import qmc
    except ImportError:
        raise StudyError("latin_hypercube needs scipy: pip install 'tisphi[study]'") from None
    unit = qmc.LatinHypercube(d=len(bounds), seed=seed).random(samples)
    keys = list(ranges)
    return [
        {k: lo + u * (hi - lo) for k, (lo, hi), u in zip(keys, bounds, row)} for row in unit.tolist()
    ]


@dataclasses.dataclass
class Study:
    """A base scene file `scene` (or a Python `function`, "file.py:name" or "module:name",
    called as `function(out_dir, **common, **case)` and returning a dict of numbers) and its
    `cases`, each a dict of `--set` keys (or keyword arguments) and values; `common` goes to
    every case. Each case's body forces and positions are averaged over `window` (s), or over
    `window_fraction` of its end time (default the last tenth). A case runs on `threads`
    threads; a worker that dies mid-case is retried until `attempts` tries in all. With
    `keep_frames` false, a remote case's frames and checkpoint stay on its worker."""

    name: str
    cases: list
    scene: str | None = None
    function: str | Callable | None = None
    common: dict = dataclasses.field(default_factory=dict)
    window: tuple | None = None
    window_fraction: tuple = (0.9, 1.0)
    threads: int = 1
    attempts: int = 3
    keep_frames: bool = True
    base_dir: str = "."

    def scene_path(self) -> pathlib.Path:
        return (pathlib.Path(self.base_dir) / self.scene).resolve()

    def case_ids(self) -> list[str]:
        width = max(3, len(str(len(self.cases) - 1)))
        return [f"case-{k:0{width}d}" for k in range(len(self.cases))]

    def keys(self) -> list[str]:
        """The parameters that the cases set, in order of first appearance."""
        seen = {}
        for case in self.cases:
            for k in case:
                seen.setdefault(k, None)
        return list(seen)

    def check(self) -> None:
        """Raises `StudyError` naming the first problem: a missing scene or function, a bad
        window, a case whose keys the scene (or the function) does not take."""
        if not isinstance(self.name, str) or not self.name:
            raise StudyError("a study needs a name")
        if (self.scene is None) == (self.function is None):
            raise StudyError("a study has either a `scene` or a `function`, and not both")
        if not self.cases:
            raise StudyError(f"study {self.name}: no cases")
        for k, case in enumerate(self.cases):
            if not isinstance(case, Mapping):
                raise StudyError(f"case {k}: a case is a table of keys and values, not {case!r}")
        if not isinstance(self.threads, int) or self.threads < 1:
            raise StudyError(f"threads must be a whole number >= 1, not {self.threads!r}")
        if not isinstance(self.attempts, int) or self.attempts < 1:
            raise StudyError(f"attempts must be a whole number >= 1, not {self.attempts!r}")
        for what, pair in (("window", self.window), ("window_fraction", self.window_fraction)):
            if pair is None:
                continue
            if len(pair) != 2 or not all(isinstance(v, (int, float)) for v in pair) or not pair[0] < pair[1]:
                raise StudyError(f"{what} must be [start, end] with start < end, not {list(pair)!r}")
        if self.scene is not None:
            self._check_scene()
        else:
            self._check_function()

    def _check_scene(self) -> None:
        from .. import check_scene

        path = self.scene_path()
        if not path.is_file():
            raise StudyError(f"study {self.name}: no scene file {path}")
        for k, case in enumerate(self.cases):
            try:
                check_scene(path, {**self.common, **case})
            except ValueError as e:
                keys = ", ".join(f"{a}={b!r}" for a, b in case.items())
                raise StudyError(f"case {k} ({keys}): {e}") from None

    def _check_function(self) -> None:
        fn = resolve_function(self.function, self.base_dir)
        params = inspect.signature(fn).parameters
        if any(p.kind == p.VAR_KEYWORD for p in params.values()):
            return
        names = set(params) - {"out_dir"}
        for k, case in enumerate(self.cases):
            bad = sorted(set(case) - names)
            if bad:
                raise StudyError(
                    f"case {k}: {self.function} takes no argument {', '.join(bad)} "
                    f"(it takes {', '.join(sorted(names)) or 'none but out_dir'})"
                )
        bad = sorted(set(self.common) - names)
        if bad:
            raise StudyError(f"set: {self.function} takes no argument {', '.join(bad)}")

    def payload(self) -> dict:
        """What a worker needs to run any case, with no file system shared with the driver: the
        scene's text and the files it names (meshes, pose tables), or the function's source."""
        p = {
            "name": self.name,
            "common": self.common,
            "window": self.window,
            "window_fraction": self.window_fraction,
            "threads": self.threads,
        }
        if self.scene is not None:
            path = self.scene_path()
            p["scene"] = {"file": path.name, "text": path.read_text(), "files": _scene_files(path)}
        elif callable(self.function):
            p["function"] = {"object": self.function}
        else:
            p["function"] = _function_payload(self.function, self.base_dir)
        return p

    def fingerprint(self, payload: dict) -> str:
        """A hash of what decides the results: of the study's `payload`, the scene's text (or
        the function's source), the common settings and the window; and the cases."""
        p = dict(payload)
        if "function" in p and "object" in p["function"]:
            p["function"] = {"qualname": _qualname(p["function"]["object"])}
        p.pop("threads")
        p["cases"] = self.cases
        text = json.dumps(p, sort_keys=True, default=repr)
        return hashlib.sha256(text.encode()).hexdigest()

    def description(self, payload: dict) -> dict:
        """The study as `study.json` records it, with the fingerprint of its `payload`."""
        return {
            "name": self.name,
            "scene": None if self.scene is None else str(self.scene_path()),
            "function": _qualname(self.function) if callable(self.function) else self.function,
            "common": self.common,
            "window": self.window,
            "window_fraction": self.window_fraction,
            "threads": self.threads,
            "attempts": self.attempts,
            "keep_frames": self.keep_frames,
            "cases": dict(zip(self.case_ids(), self.cases)),
            "fingerprint": self.fingerprint(payload),
        }


def _qualname(fn: Callable) -> str:
    return f"{fn.__module__}.{fn.__qualname__}"


def _scene_files(path: pathlib.Path) -> dict:
    """The files a scene names relative to its folder (a body's mesh `file`, a pose `table`),
    base64-encoded by their relative path."""
    data = tomllib.loads(path.read_text())
    names = set()

    def walk(node):
        if isinstance(node, Mapping):
            for key, value in node.items():
                if key in ("file", "table") and isinstance(value, str):
                    names.add(value)
                else:
                    walk(value)
        elif isinstance(node, list):
            for item in node:
                walk(item)

    walk(data)
    files = {}
    for name in sorted(names):
        target = path.parent / name
        if target.is_file():
            files[name] = base64.b64encode(target.read_bytes()).decode()
    return files


def _function_payload(spec: str, base_dir: str) -> dict:
    if not isinstance(spec, str) or ":" not in spec:
        raise StudyError(f"function must be \"file.py:name\" or \"module:name\", not {spec!r}")
    where, name = spec.rsplit(":", 1)
    if where.endswith(".py"):
        path = (pathlib.Path(base_dir) / where).resolve()
        if not path.is_file():
            raise StudyError(f"function {spec}: no file {path}")
        return {"path": str(path), "file": path.name, "source": path.read_text(), "name": name}
    return {"module": where, "name": name}


def resolve_function(spec, base_dir: str = ".") -> Callable:
    """The callable that `spec` names ("file.py:name", "module:name") or is."""
    if callable(spec):
        return spec
    p = _function_payload(spec, base_dir)
    try:
        return load_function(p)
    except StudyError:
        raise
    except Exception as e:
        raise StudyError(f"function {spec}: cannot load it: {type(e).__name__}: {e}") from None


def load_function(p: dict) -> Callable:
    """The function of a payload: a callable shipped as is, a module's attribute, or a source
    file's, run as a module of its own: the file itself where this machine has it unchanged (so
    that it finds what lies beside it), else its shipped text."""
    if "object" in p:
        return p["object"]
    if "module" in p:
        namespace = vars(importlib.import_module(p["module"]))
    elif pathlib.Path(p["path"]).is_file() and pathlib.Path(p["path"]).read_text() == p["source"]:
        namespace = runpy.run_path(p["path"], run_name="tisphi_study_function")
    else:
        import tempfile

        with tempfile.TemporaryDirectory() as d:
            file = pathlib.Path(d) / p["file"]
            file.write_text(p["source"])
            namespace = runpy.run_path(str(file), run_name="tisphi_study_function")
    fn = namespace.get(p["name"])
    if not callable(fn):
        raise StudyError(f"{p.get('module') or p.get('file')} has no function {p['name']}")
    return fn


STUDY_KEYS = {"name", "scene", "function", "window", "window_fraction", "threads", "attempts", "keep_frames"}
TOP_KEYS = {"study", "set", "grid", "case", "latin_hypercube"}
LHS_KEYS = {"samples", "seed", "ranges"}


def _cases(data: dict) -> list:
    """The cases of exactly one of `[grid]`, `[[case]]` and `[latin_hypercube]`."""
    given = [k for k in ("grid", "case", "latin_hypercube") if k in data]
    if len(given) != 1:
        raise StudyError(
            "a study file has exactly one of [grid], [[case]] and [latin_hypercube]"
            + (f" (it has {', '.join(given)})" if given else "")
        )
    kind = given[0]
    if kind == "grid":
        return grid(flatten(data["grid"]))
    if kind == "case":
        if not isinstance(data["case"], list) or not data["case"]:
            raise StudyError("[[case]]: an empty list of cases")
        return [flatten(c) for c in data["case"]]
    lhs = data["latin_hypercube"]
    bad = sorted(set(lhs) - LHS_KEYS)
    if bad:
        raise StudyError(f"[latin_hypercube]: unknown key `{bad[0]}` (expected one of {', '.join(sorted(LHS_KEYS))})")
    if "samples" not in lhs or "ranges" not in lhs:
        raise StudyError("[latin_hypercube] needs `samples` and `ranges`")
    ranges = {}
    for key, value in lhs["ranges"].items():
        if isinstance(value, Mapping):
            ranges.update({f"{key}.{k}": v for k, v in flatten(value).items()})
        else:
            ranges[key] = value
    return latin_hypercube(ranges, lhs["samples"], lhs.get("seed", 0))


def load(path) -> Study:
    """The study of the TOML file `path`, checked (`StudyError` naming the problem)."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise StudyError(f"no study file {path}")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise StudyError(f"study file {path}: {e}") from None
    bad = sorted(set(data) - TOP_KEYS)
    if bad:
        raise StudyError(f"study file {path}: unknown table `{bad[0]}` (expected {', '.join(sorted(TOP_KEYS))})")
    head = data.get("study", {})
    bad = sorted(set(head) - STUDY_KEYS)
    if bad:
        raise StudyError(
            f"study file {path}: unknown key `study.{bad[0]}` (expected one of {', '.join(sorted(STUDY_KEYS))})"
        )
    try:
        study = Study(
            name=head.get("name", path.stem),
            cases=_cases(data),
            scene=head.get("scene"),
            function=head.get("function"),
            common=flatten(data.get("set", {})),
            window=tuple(head["window"]) if "window" in head else None,
            window_fraction=tuple(head.get("window_fraction", (0.9, 1.0))),
            threads=head.get("threads", 1),
            attempts=head.get("attempts", 3),
            keep_frames=head.get("keep_frames", True),
            base_dir=str(path.resolve().parent),
        )
        study.check()
    except StudyError as e:
        raise StudyError(f"study file {path}: {e}") from None
    return study
