"""Running studies: one spec in any process, many in parallel (joblib loky, or a Dask cluster), resumable.

``run_study`` runs the specs the store does not hold yet. Each worker computes a trial under the store's
lock for it, so two studies started on one folder share the work instead of fighting over it. Workers
watch the process that started them and exit if it dies (``kill -9`` of a study leaves nothing running).
"""
from __future__ import annotations

import os
import threading
import time

from .._provenance import provenance
from ..flows import get_flow
from ..loop import Lattice, run_trial
from ..loop.strategies import make_strategy
from ..models import make_model
from .specs import check_names
from .store import ResultStore

_FLOW_CACHE = {}


def _flow(name, params):
    key = (name, tuple(sorted((k, tuple(v) if isinstance(v, list) else v) for k, v in params.items())))
    if key not in _FLOW_CACHE:
        _FLOW_CACHE[key] = get_flow(name, **params)
    return _FLOW_CACHE[key]


def _strategy(spec):
    params = dict(spec.strategy_params)
    if spec.strategy == "lattice":
        return Lattice(**params)
    if spec.strategy == "active" and spec.acquisition:
        from ..acquisitions import make_acquisition

        return make_strategy("active", make_acquisition(spec.acquisition, **dict(spec.acquisition_params)))
    strat = make_strategy(spec.strategy)
    return type(strat)(**params) if params else strat


def _import_backend(model_key):
    """Import what a model computes with (GPy takes about 1.6 s, once per process; torch about 1 s)."""
    if model_key.startswith("gp"):
        from ..models.gp import _gpy
        _gpy()
    elif model_key == "enkode":
        from ..models._train import _torch
        _torch()


def run_spec(spec):
    """Run one ``TrialSpec`` and return its result dict (record + spec + key + provenance)."""
    from threadpoolctl import threadpool_limits

    # one thread for BLAS as well as torch: a trial then gives bit-identical results in any process
    # (the main one, a loky worker, a dask worker), whatever thread pools the host process set up
    with threadpool_limits(limits=1):
        flow, model = _flow(spec.flow, dict(spec.flow_params)), make_model(spec.model, **dict(spec.model_params))
        _import_backend(spec.model)     # before the clock starts: the wall time is the trial's, not an import's
        t0 = time.perf_counter()
        rec = run_trial(flow, model, _strategy(spec), n_total=spec.n_total, seed=spec.seed, noise=spec.noise,
                        snapshot_at=spec.snapshot_at)
        out = rec.to_dict()
        out["spec"] = spec.to_dict()
        out["key"] = spec.key
        out["provenance"] = provenance(wall_seconds=time.perf_counter() - t0, seed=spec.seed)
        return out


# --- workers that do not outlive the study ---------------------------------------------------------------
_WATCHING = []


def _watch_parent(parent_pid):
    """In a worker process: exit as soon as the study process ``parent_pid`` is gone."""
    if _WATCHING or os.getpid() == parent_pid:
        return
    _WATCHING.append(parent_pid)
    first_ppid = os.getppid()

    def watch():
        while True:
            time.sleep(0.5)
            try:
                os.kill(parent_pid, 0)
                gone = os.getppid() != first_ppid and first_ppid == parent_pid
            except ProcessLookupError:
                gone = True
            except PermissionError:
                gone = False
            if gone:
                os._exit(1)

    threading.Thread(target=watch, name="enkode-lite-watchdog", daemon=True).start()


def _run_and_store(spec, root, parent_pid, blocking=False):
    """Compute and store one trial under its lock. Returns "ran", "stored" (done meanwhile) or "busy"."""
    _watch_parent(parent_pid)
    store = ResultStore(root)
    with store.lock(spec, blocking=blocking) as got:
        if not got:
            return "busy"
        if store.has(spec):
            return "stored"
        store.write(run_spec(spec))
        return "ran"


def _task(spec, root, parent_pid):
    return spec, _run_and_store(spec, root, parent_pid)


def _client(scheduler, timeout=10):
    try:
        from dask.distributed import Client
    except ImportError as exc:
        raise ImportError("backend='dask' needs dask.distributed: pip install 'dask[distributed]'") from exc
    if not scheduler:
        raise ValueError("backend='dask' needs scheduler='tcp://HOST:PORT' (a running dask scheduler)")
    try:
        return Client(scheduler, timeout=timeout)
    except (OSError, TimeoutError) as exc:
        raise ConnectionError(
            f"no dask scheduler answered at {scheduler} within {timeout} s ({type(exc).__name__}). Start one "
            f"(`dask scheduler` and `dask worker {scheduler}`), check the address, or use --backend loky") from None


def run_study(specs, store, jobs=1, backend="loky", scheduler=None, progress=True):
    """Run the specs the store does not hold yet; return a summary dict.

    Parameters
    ----------
    specs : list of TrialSpec
    store : ResultStore or path
    jobs : int
        Worker processes (``loky`` backend) or dask tasks in flight; >= 1.
    backend : {"loky", "dask", "sequential"}
        ``dask`` sends trials to the Dask cluster at ``scheduler`` through joblib's dask backend.
    scheduler : str, optional
        Address of a dask.distributed scheduler (``tcp://127.0.0.1:8786``), for ``backend="dask"``.
    progress : bool
        A tqdm progress bar over finished trials.

    Returns
    -------
    dict with ``total``, ``already_done``, ``ran`` (by this run), ``by_others`` (finished by another run
    sharing the folder meanwhile) and ``wall_seconds``.
    """
    from joblib import Parallel, delayed, parallel_config
    from tqdm.auto import tqdm

    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs must be an integer >= 1 (worker processes), got {jobs!r}")
    if backend not in ("loky", "dask", "sequential"):
        raise ValueError(f"backend must be 'loky', 'dask' or 'sequential', got {backend!r}")
    check_names(flows={s.flow for s in specs}, models={s.model for s in specs},
                strategies={s.strategy for s in specs})
    store = store if isinstance(store, ResultStore) else ResultStore(store)
    store.check_writable()
    client = _client(scheduler) if backend == "dask" else None
    store.clean()
    todo = store.pending(specs)
    summary = {"total": len(specs), "already_done": len(specs) - len(todo), "ran": 0, "by_others": 0,
               "wall_seconds": 0.0}
    if not todo:
        if client is not None:
            client.close()
        return summary
    t0 = time.perf_counter()
    root, me = str(store.root), os.getpid()
    bar = tqdm(total=len(todo), desc="trials", disable=not progress)
    busy = []

    def tally(spec, status):
        if status == "busy":
            busy.append(spec)
            return
        summary["ran" if status == "ran" else "by_others"] += 1
        bar.update(1)

    try:
        if backend == "sequential" or (backend == "loky" and jobs == 1):
            for spec in todo:
                tally(spec, _run_and_store(spec, root, me))
        else:
            with parallel_config(backend=backend, n_jobs=jobs):
                gen = Parallel(return_as="generator_unordered")(
                    delayed(_task)(spec, root, me) for spec in todo)
                for spec, status in gen:
                    tally(spec, status)
        # trials another run was computing: wait for its lock, then run what it did not finish
        for spec in busy:
            tally(spec, _run_and_store(spec, root, me, blocking=True))
    finally:
        bar.close()
        if client is not None:
            client.close()
    summary["wall_seconds"] = time.perf_counter() - t0
    return summary
