"""Shared by the benchmark scripts: run trials in parallel and print mean CS / ME at the table's N."""
from __future__ import annotations

import numpy as np
from joblib import Parallel, delayed

TABLE_N = (9, 16, 25, 36)


def _one(flow_name, flow_kwargs, model_key, params, strategy, seed, n_total, acquisition):
    from threadpoolctl import threadpool_limits

    from enkode_lite import get_flow, make_model, run_trial
    from enkode_lite.models._train import _torch
    from enkode_lite.models.gp import _gpy

    _gpy(), _torch()     # imported before the clock starts: a worker's first GP trial would otherwise pay GPy's import
    with threadpool_limits(limits=1):
        flow = get_flow(flow_name, **flow_kwargs)
        rec = run_trial(flow, make_model(model_key, **params), strategy, n_total=n_total, seed=seed,
                        acquisition=acquisition)
    return {"cs": rec.cs, "me": rec.me, "n": rec.n_samples, "wall": rec.wall_seconds,
            "steps": [s for s in rec.fit_steps if s is not None]}


def run_grid(configs, seeds, jobs=2, n_total=36, strategy="active"):
    """``configs``: {name: (flow, flow_kwargs, model_key, params[, acquisition])}; returns {name: [results]}."""
    tasks = []
    for name, cfg in configs.items():
        flow, fkw, key, params = cfg[:4]
        acq = cfg[4] if len(cfg) > 4 else None
        for s in seeds:
            tasks.append((name, (flow, fkw, key, params, strategy, s, n_total, acq)))
    out = Parallel(n_jobs=jobs)(delayed(_one)(*args) for _, args in tasks)
    res = {name: [] for name in configs}
    for (name, _), r in zip(tasks, out):
        res[name].append(r)
    return res


def summary(results, metric, Ns=TABLE_N):
    """Mean and sd over trials of ``metric`` at each N."""
    vals = np.array([[r[metric][r["n"].index(N)] for N in Ns] for r in results])
    return vals.mean(axis=0), vals.std(axis=0, ddof=1) if len(vals) > 1 else np.zeros(len(Ns))


def print_table(res, Ns=TABLE_N):
    head = "| config | " + " | ".join(f"CS N={N}" for N in Ns) + " | " + " | ".join(f"ME N={N}" for N in Ns) \
        + " | wall s/trial |"
    print(head)
    print("|" + "---|" * (2 + 2 * len(Ns)))
    for name, rs in res.items():
        cs, cs_sd = summary(rs, "cs", Ns)
        me, me_sd = summary(rs, "me", Ns)
        wall = np.mean([r["wall"] for r in rs])
        print(f"| {name} | " + " | ".join(f"{m:.3f} ± {s:.3f}" for m, s in zip(cs, cs_sd)) + " | "
              + " | ".join(f"{m:.3f} ± {s:.3f}" for m, s in zip(me, me_sd)) + f" | {wall:.2f} |")
