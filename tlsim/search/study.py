"""The Optuna study behind a search: seeded samplers, the local and Ray backends, resume.

Determinism: the sampler of trial ``n`` is built from ``(seed, n)`` (:class:`TrialSeeded`), and on
the local backend trials are asked and told in batches of ``workers`` in trial order. A trial's
values therefore depend only on the seed and the trials before it: the same on a rerun, after a
resume, and on ``--backend ray`` with one worker. With several workers Ray Tune asks a trial as
soon as a worker is free, so the history a trial was sampled from depends on which trials had
finished: its values may differ from the local backend's (the README says so).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable, Optional

import optuna

from tlsim.errors import TlsimError
from tlsim.fsutil import atomic_write_text
from tlsim.search.space import SearchSpace
from tlsim.search.trial import TrialJob, as_trial, run_trial_job
from tlsim.suite.backends import ray_session
from tlsim.suite.pool import IsolatedPool

SAMPLERS = ("tpe", "random")
#: TPE's random start-up trials (Optuna's default is 10; the done-when runs 30 trials).
TPE_STARTUP_TRIALS = 8


def _optuna():
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


class TrialSeeded(optuna.samplers.BaseSampler):
    """Delegates to a TPE or random sampler made afresh for each trial from ``(seed, number)``.

    A sampler seeded once draws from one random stream, so a resumed study (a new sampler) would
    continue differently from an uninterrupted one; seeding per trial removes that. Module level,
    so that Ray Tune can pickle it with its searcher.
    """

    def __init__(self, kind: str, seed: int) -> None:
        if kind not in SAMPLERS:
            raise TlsimError(f"--sampler {kind!r} is unknown", f"use one of: {', '.join(SAMPLERS)}")
        self.kind, self.seed = kind, seed
        self._inner = self._make(0)

    def _make(self, number: int):
        s = (self.seed * 1_000_003 + number) % (2**32)
        if self.kind == "tpe":
            return optuna.samplers.TPESampler(seed=s, n_startup_trials=TPE_STARTUP_TRIALS)
        return optuna.samplers.RandomSampler(seed=s)

    def before_trial(self, study, trial) -> None:
        self._inner = self._make(trial.number)
        self._inner.before_trial(study, trial)

    def infer_relative_search_space(self, study, trial):
        return self._inner.infer_relative_search_space(study, trial)

    def sample_relative(self, study, trial, search_space):
        return self._inner.sample_relative(study, trial, search_space)

    def sample_independent(self, study, trial, param_name, param_distribution):
        return self._inner.sample_independent(study, trial, param_name, param_distribution)

    def after_trial(self, study, trial, state, values) -> None:
        self._inner.after_trial(study, trial, state, values)


def make_sampler(kind: str, seed: int) -> TrialSeeded:
    """The search's sampler: TPE or random, seeded per trial."""
    return TrialSeeded(kind, seed)


class DefineByRun:
    """The space as Optuna's define-by-run function for Ray Tune; returns the trial number as a constant."""

    def __init__(self, space: SearchSpace) -> None:
        self.space = space

    def __call__(self, trial) -> dict:
        self.space.suggest(trial)
        return {"trial_number": trial.number}


def open_study(out: Path, name: str, sampler_kind: str, seed: int):
    """The search's study in ``out/study.db`` (created, or loaded to resume)."""
    optuna = _optuna()
    out.mkdir(parents=True, exist_ok=True)
    storage = optuna.storages.RDBStorage(f"sqlite:///{(out / 'study.db').resolve()}")
    return optuna.create_study(
        study_name=name,
        storage=storage,
        sampler=make_sampler(sampler_kind, seed),
        direction="minimize",
        load_if_exists=True,
    ), storage


def trial_name(case_name: str, number: int) -> str:
    return f"{case_name}__t{number:04d}"


def trial_path(out: Path, number: int) -> Path:
    return out / "trials" / f"{number:04d}.json"


def write_trial(out: Path, result: dict) -> None:
    """Keep one trial's result as ``out/trials/NNNN.json`` (atomic)."""
    atomic_write_text(trial_path(out, result["number"]), json.dumps(result, indent=1, sort_keys=True, default=str))


def trial_files(out: Path) -> list[Path]:
    return sorted((out / "trials").glob("[0-9][0-9][0-9][0-9].json"))


def _tell(study, trial, result: dict) -> None:
    optuna = _optuna()
    if result["status"] == "error":
        study.tell(trial, state=optuna.trial.TrialState.FAIL)
    else:
        study.tell(trial, result["objective"])


def run_local(
    study,
    space: SearchSpace,
    case_path: str,
    case_name: str,
    trials: int,
    workers: int,
    out: Path,
    on_result: Callable,
    timeout_s: float,
    pipeline: str = "auto",
) -> None:
    """Run trials until the study has ``trials`` finished ones, ``workers`` at a time in isolated
    worker processes (:class:`~tlsim.suite.pool.IsolatedPool`): a trial past ``timeout_s`` [s] or
    whose worker dies is an ``error`` trial (a failed trial for Optuna), and the search goes on."""
    optuna = _optuna()
    states = optuna.trial.TrialState
    # An interrupted run leaves trials RUNNING: rerun them with the values they were given.
    pending = [t for t in study.get_trials(deepcopy=False) if t.state == states.RUNNING]
    done = sum(t.state in (states.COMPLETE, states.FAIL) for t in study.get_trials(deepcopy=False))
    folder = str(out / "trials")
    with IsolatedPool(folder, workers, run_trial_job, (case_path, space.objective, pipeline)) as pool:
        while done < trials:
            batch = []
            while pending and len(batch) < workers:
                frozen = pending.pop(0)
                batch.append((frozen.number, dict(frozen.params)))
            while len(batch) < min(workers, trials - done):
                t = study.ask()
                batch.append((t.number, space.suggest(t)))
            jobs = [TrialJob(trial_name(case_name, n), timeout_s, n, values) for n, values in batch]
            got: dict = {}
            pool.run(jobs, lambda r, got=got: got.__setitem__(r["name"], r))
            for job in jobs:  # told in trial order, whatever order they finished in
                result = as_trial(got[job.name], job)
                result["number"] = job.number
                write_trial(out, result)
                _tell(study, job.number, result)
                on_result(result)
                done += 1


def run_ray(
    study_name: str,
    sampler,
    storage,
    space: SearchSpace,
    case_path: str,
    case_name: str,
    trials: int,
    workers: int,
    out: Path,
    on_result: Callable,
    address: Optional[str] = None,
    pipeline: str = "auto",
    timeout_s: Optional[float] = None,
) -> None:
    """Run the trials with Ray Tune's Optuna searcher on the same study (``workers`` at a time).

    Each trial runs in an isolated process under its Tune trial, within ``timeout_s`` [s] when
    given (:class:`~tlsim.suite.pool.IsolatedPool`), as on the local backend."""
    try:
        import ray  # lazy: optional and slow to import; only --backend ray needs it
        from ray import tune  # lazy: as above
        from ray.tune.search import ConcurrencyLimiter  # lazy: as above
        from ray.tune.search.optuna import OptunaSearch  # lazy: as above
    except ImportError:
        raise TlsimError(
            "--backend ray needs Ray Tune installed", "pip install -e '.[ray]' (or make install)"
        ) from None
    optuna = _optuna()
    states = optuna.trial.TrialState
    existing = optuna.load_study(study_name=study_name, storage=storage)
    for t in existing.get_trials(deepcopy=False):
        if t.state == states.RUNNING:  # interrupted: Tune cannot rerun it; count it failed and go on
            existing.tell(t.number, state=states.FAIL)
    done = sum(t.state in (states.COMPLETE, states.FAIL) for t in existing.get_trials(deepcopy=False))
    remaining = trials - done
    if remaining <= 0:
        return
    trial_dir = str((out / "trials").resolve())
    objective = space.objective

    def trainable(config: dict) -> dict:
        number = int(config["trial_number"])
        values = {p.path: config[p.path] for p in space.parameters}
        job = TrialJob(trial_name(case_name, number), timeout_s or float("inf"), number, values)
        got: list = []
        with IsolatedPool(trial_dir, 1, run_trial_job, (case_path, objective, pipeline)) as pool:
            pool.run([job], got.append)
        result = as_trial(got[0], job)
        result["number"] = number
        write_trial(out, result)  # the driver reads it back: Tune's result dicts are flattened
        return {"objective": result.get("objective", 1e9)}

    with ray_session(ray, workers, address):
        searcher = OptunaSearch(
            space=DefineByRun(space),
            metric="objective",
            mode="min",
            sampler=sampler,
            study_name=study_name,
            storage=storage,
        )
        tuner = tune.Tuner(
            tune.with_resources(trainable, {"cpu": 1}),
            tune_config=tune.TuneConfig(
                search_alg=ConcurrencyLimiter(searcher, max_concurrent=max(1, workers)), num_samples=remaining
            ),
            run_config=tune.RunConfig(storage_path=str((out / "ray").resolve()), name="tune", verbose=0),
        )
        before = set(trial_files(out))
        tuner.fit()
        for path in sorted(set(trial_files(out)) - before):
            on_result(json.loads(path.read_text()))
