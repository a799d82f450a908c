"""Calibration: the value of one scene key (or function argument) for which a study's case
reproduces a measured number or curve. Each evaluation is a one-case study in a folder of its
own, named by the value, so a calibration stopped half-way goes on where it was: its evaluations
are found finished and not run again.

Methods:
- "root": Brent's root finding (scipy.optimize.brentq) on metric - target, for a scalar metric
  that changes monotonically over the bounds (it must change sign there); the fewest runs;
- "bounded": Brent's bounded minimisation (scipy.optimize.minimize_scalar) of the squared
  misfit, for a curve or a metric that is not monotone;
- "tune": Ray Tune with a search algorithm (Optuna's TPE unless `search` gives another Tune
  searcher), trials in parallel on the Ray cluster `ray` (default: a local one)."""

from __future__ import annotations

import dataclasses
import json
import math
import pathlib

from .spec import Study, StudyError


class _Spent(Exception):
    """The calibration's runs are spent."""


def _misfit(value, target) -> float:
    v, t = _vector(value), _vector(target)
    if len(v) != len(t):
        raise StudyError(f"the metric has {len(v)} values, the target {len(t)}")
    return sum((a - b) ** 2 for a, b in zip(v, t))


def _vector(x):
    if isinstance(x, (int, float)):
        return [float(x)]
    return [float(a) for a in x]


@dataclasses.dataclass
class _Evaluator:
    base: Study
    parameter: str
    metric: object
    out: pathlib.Path
    max_runs: int
    quiet: bool
    ray: str | None
    in_process: bool = False
    history: list = dataclasses.field(default_factory=list)

    def __call__(self, x: float):
        from . import run

        if len(self.history) >= self.max_runs:
            raise _Spent()
        x = float(x)
        study = dataclasses.replace(self.base, name=f"{self.base.name}-{self.parameter}={x!r}", cases=[{self.parameter: x}])
        folder = self.out / "evaluations" / f"{self.parameter}={x!r}"
        [row] = run(study, folder, jobs=1, ray=self.ray, quiet=True, in_process=self.in_process)
        if row["status"] != "ok":
            raise StudyError(f"the run at {self.parameter} = {x} failed: {row.get('error')}")
        value = self.metric(row, folder / "cases" / row["case"]) if callable(self.metric) else row[self.metric]
        self.history.append({"value": x, "metric": value, "folder": str(folder)})
        if not self.quiet:
            print(f"calibration run {len(self.history)}: {self.parameter} = {x:.6g} -> {value}", flush=True)
        return value


def calibrate(study: Study, parameter: str, bounds, target, metric, out, *, method="root",
              tolerance=None, max_runs=20, ray=None, search=None, quiet=False) -> dict:
    """The value of `parameter` within `bounds` whose run of `study` (its first case's other
    keys kept) gives `metric` closest to `target`: `metric` names a column of the study's table
    (`"final.runout"`) or is a function `(row, case_folder) -> number or sequence`. `tolerance`
    is on the parameter (default a thousandth of the bounds' width); at most `max_runs` runs.
    Returns `{"value", "metric", "target", "runs", "converged", "history", "method"}`, written
    also to `out/calibration.json`; where the runs are spent before the tolerance is reached,
    the best run so far, with `converged` false."""
    lo, hi = (float(b) for b in bounds)
    if not lo < hi:
        raise StudyError(f"calibration of {parameter}: empty bounds [{lo}, {hi}]")
    if method not in ("root", "bounded", "tune"):
        raise StudyError(f"calibration method must be 'root', 'bounded' or 'tune', not {method!r}")
    if not isinstance(max_runs, int) or max_runs < 1:
        raise StudyError(f"max_runs must be a whole number >= 1, not {max_runs!r}")
    tolerance = (hi - lo) / 1000 if tolerance is None else float(tolerance)
    # Absolute paths: a Ray Tune trial runs in a folder of its own.
    base = dataclasses.replace(study, cases=[dict(study.cases[0]) if study.cases else {}],
                               base_dir=str(pathlib.Path(study.base_dir).resolve()))
    base.cases[0].pop(parameter, None)
    base.check()
    out = pathlib.Path(out).resolve()
    evaluate = _Evaluator(base, parameter, metric, out, max_runs, quiet, ray)
    converged = True
    try:
        best = _search(evaluate, method, lo, hi, target, tolerance, max_runs, search, ray)
    except _Spent:
        # Out of runs: the best run so far is the answer, said to be unconverged.
        converged = False
        best = min(evaluate.history, key=lambda h: _misfit(h["metric"], target))["value"]
    nearest = min(evaluate.history, key=lambda h: abs(h["value"] - best))
    answer = {
        "parameter": parameter,
        "value": float(best),
        "metric": nearest["metric"] if math.isclose(nearest["value"], best) else None,
        "target": target,
        "runs": len(evaluate.history),
        "converged": converged,
        "method": method,
        "history": evaluate.history,
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / "calibration.json").write_text(json.dumps(answer, indent=1) + "\n")
    return answer


def _search(evaluate, method, lo, hi, target, tolerance, max_runs, search, ray):
    """The parameter's value that the method finds, each evaluation a run."""
    if method == "tune":
        return _tune(evaluate, lo, hi, target, max_runs, search, ray)
    try:
        from scipy import optimize
    except ImportError:
        raise StudyError("calibration needs scipy: pip install 'tisphi[study]'") from None
    if method == "bounded":
        result = optimize.minimize_scalar(lambda x: _misfit(evaluate(x), target), bounds=(lo, hi),
                                          method="bounded", options={"xatol": tolerance, "maxiter": max_runs})
        return result.x
    if isinstance(target, (list, tuple)):
        raise StudyError("method 'root' calibrates to a single number; use 'bounded' for a curve")
    f_lo, f_hi = evaluate(lo) - target, evaluate(hi) - target
    if f_lo * f_hi > 0:
        raise StudyError(
            f"the metric does not cross the target {target} between {evaluate.parameter} = {lo} and {hi} "
            f"({f_lo + target} and {f_hi + target}): widen the bounds or use method 'bounded'"
        )
    known = {lo: f_lo + target, hi: f_hi + target}
    return optimize.brentq(lambda x: (known[x] if x in known else evaluate(x)) - target, lo, hi, xtol=tolerance)


def _tune(evaluate, lo, hi, target, max_runs, search, ray_address):
    try:
        import ray
        from ray import tune
    except ImportError:
        raise StudyError("method 'tune' needs Ray Tune: pip install 'tisphi[ray]'") from None
    if search is None:
        try:
            from ray.tune.search.optuna import OptunaSearch
        except ImportError:
            raise StudyError("method 'tune' uses Optuna's search unless given one: pip install optuna") from None
        search = OptunaSearch(seed=0)
    if not ray.is_initialized():
        from .cluster import connect

        if ray_address is None:
            ray.init(log_to_driver=False, configure_logging=False, include_dashboard=False)
        else:
            connect(ray_address, None)
    # Each trial is a Ray task already: its evaluation runs in the trial's process.
    evaluate.ray, evaluate.in_process = None, True

    def trial(config):
        value = evaluate(config["x"])
        return {"misfit": _misfit(value, target), "metric": value if isinstance(value, (int, float)) else None}

    tuner = tune.Tuner(
        tune.with_resources(trial, {"cpu": evaluate.base.threads}),
        param_space={"x": tune.uniform(lo, hi)},
        tune_config=tune.TuneConfig(metric="misfit", mode="min", search_alg=search, num_samples=max_runs),
        run_config=tune.RunConfig(storage_path=str((evaluate.out / "tune").resolve()), verbose=0),
    )
    results = tuner.fit()
    best = results.get_best_result()
    for r in results:
        if r.metrics and "misfit" in r.metrics:
            evaluate.history.append({"value": r.config["x"], "metric": r.metrics.get("metric"),
                                     "misfit": r.metrics["misfit"]})
    return best.config["x"]
