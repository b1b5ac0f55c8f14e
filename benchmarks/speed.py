"""Speed of EnKode's training, measured side by side in one run (this machine is shared and noisy).

    python benchmarks/speed.py [--repeats 7] [--steps 200] [--seeds 3] [--flows bickley cavity ocean]

1. One training step of the batched KoopmanEnsemble (M = 10, nu = 64, N = 36) against a plain Python loop over
   10 separately built single-member models doing the same step, and against the same loop with autograd and
   ``torch.optim.AdamW`` (the way one would first write the paper's model). Timed in alternation, ``--repeats``
   rounds of ``--steps`` steps; the median ratios are printed.
   The arithmetic alone of one batched step (the cosines and sines of the 2 x M x N x nu angles, the three
   N x d x d products per member, the Adam update), timed as bare operations, bounds how far batching can
   beat the loop on this machine: the loop time divided by it is printed as the largest possible ratio.
2. Paper-scale active trials (N_total = 36, M = 10, nu = 64) of EnKode and GP-m32 on each flow, alternating
   model by model over ``--seeds`` seeds, after one short untimed trial of each (imports, caches); the ratio
   of the mean wall times is printed per flow. The last line
   is the Bickley jet's, the flow the speed target was first measured on.

The last two lines have a fixed form that a check reads:
``step ratio loop/batched = X.Xx`` and ``trial time ratio EnKode/GP-m32 = X.XX``.
"""
import argparse
import statistics
import time

import numpy as np
import torch

import enkode_lite
from enkode_lite import BickleyJet, get_flow, make_model, run_trial
from enkode_lite.models._train import Trainer, autograd_grads, initial_Kp
from enkode_lite.models.features import FourierFeatures


def _trainer(M, seed):
    f = FourierFeatures.sample(M, 64, 3.0, seed)
    return Trainer(f.W, f.b, initial_Kp(M, 66, True), lr=1e-2, weight_decay=1e-2, decoupled=True,
                   decay_phases=False, loss="lifted", residual=True)


def _autograd_model(seed, Z):
    f = FourierFeatures.sample(1, 64, 3.0, seed)
    W, b = (torch.tensor(a, dtype=torch.float32, requires_grad=True) for a in (f.W, f.b))
    D = torch.zeros((1, 66, 66), requires_grad=True)
    opt = torch.optim.AdamW([{"params": [W, D], "weight_decay": 1e-2}, {"params": [b], "weight_decay": 0.0}],
                            lr=1e-2)

    def step():
        opt.zero_grad()
        _, gW, gb, gD = autograd_grads(W, b, D, Z, 36)
        W.grad, b.grad, D.grad = gW, gb, gD
        opt.step()
    return step


def step_ratios(repeats, steps):
    flow = BickleyJet()
    rng = np.random.default_rng(0)
    X0, X1 = flow.measure(flow.test_points[rng.choice(len(flow.test_points), 36, replace=False)])
    half = (flow.bounds[:, 1] - flow.bounds[:, 0]) / 2
    centre = flow.bounds.mean(axis=1)
    Z01 = torch.tensor(np.vstack([(X0 - centre) / half, (X1 - centre) / half]), dtype=torch.float32)[None]
    batched = _trainer(10, 0)
    singles = [_trainer(1, s) for s in range(10)]
    Zb = Z01.expand(10, -1, -1).contiguous()
    naive = [_autograd_model(s, Z01) for s in range(10)]
    t_b, t_l, t_a = [], [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        batched.run(Zb, 36, steps)
        t_b.append((time.perf_counter() - t0) / steps)
        t0 = time.perf_counter()
        for s in singles:
            s.run(Z01, 36, steps)
        t_l.append((time.perf_counter() - t0) / steps)
        t0 = time.perf_counter()
        for _ in range(steps):
            for step in naive:
                step()
        t_a.append((time.perf_counter() - t0) / steps)
    return statistics.median(t_b), statistics.median(t_l), statistics.median(t_a)


def arithmetic_floor(repeats, steps, M=10, nu=64, n=36):
    """Median time of the bare arithmetic of one batched step: cos, sin, three bmm, one fused Adam update."""
    d = nu + 2
    g = torch.Generator().manual_seed(0)
    A = torch.rand((M, 2 * n, nu), generator=g) * 6
    C, S = torch.empty_like(A), torch.empty_like(A)
    P, KT = torch.rand((M, n, d), generator=g), torch.rand((M, d, d), generator=g) * 0.01
    R, G = torch.empty((M, n, d)), torch.empty((M, d, d))
    Q = torch.empty((M, n, d))
    theta = torch.zeros(M * (3 * nu + d * d))
    grad, m, v, t = torch.rand_like(theta) * 1e-3, torch.zeros_like(theta), torch.zeros_like(theta), torch.zeros(())
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps):
            torch.cos(A, out=C)
            torch.sin(A, out=S)
            torch.bmm(P, KT, out=R)
            torch.bmm(R.transpose(1, 2), P, out=G)
            torch.bmm(R, KT, out=Q)
            t.add_(1.0)
            torch._fused_adamw_([theta], [grad], [m], [v], [], [t], lr=1e-2, beta1=0.9, beta2=0.999,
                                weight_decay=0.0, eps=1e-8, amsgrad=False, maximize=False)
        times.append((time.perf_counter() - t0) / steps)
    return statistics.median(times)


def trial_times(flows, seeds):
    out = {}
    for name in flows:
        flow = get_flow(name)
        times = {"enkode": [], "gp-m32": []}
        cs = {"enkode": [], "gp-m32": []}
        for key in times:                       # untimed: imports (GPy), caches, first-call costs
            run_trial(flow, make_model(key), "active", 4, seed=10_000)
        for s in range(seeds):
            for key in times:                   # alternate, so that load changes hit both models alike
                t0 = time.perf_counter()
                rec = run_trial(flow, make_model(key), "active", 36, seed=s)
                times[key].append(time.perf_counter() - t0)
                cs[key].append(rec.cs[-1])
        out[name] = (times, cs)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--flows", nargs="+", default=["cavity", "ocean", "bickley"])
    args = ap.parse_args()
    torch.set_num_threads(1)
    tb, tl, ta = step_ratios(args.repeats, args.steps)
    print(f"enkode_lite {enkode_lite.__version__}, torch {torch.__version__}, 1 thread; "
          f"{args.repeats} alternating rounds x {args.steps} steps")
    print(f"one training step, M=10 nu=64 N=36: batched {tb * 1e3:.3f} ms; loop of 10 single-member models "
          f"(same code) {tl * 1e3:.3f} ms; loop of 10 autograd + torch.optim.AdamW models {ta * 1e3:.3f} ms")
    print(f"  ratio loop/batched (same code) = {tl / tb:.1f}x; autograd loop / batched = {ta / tb:.1f}x")
    floor = arithmetic_floor(args.repeats, args.steps)
    print(f"bare arithmetic of one batched step (cos, sin, 3 bmm, Adam): {floor * 1e3:.3f} ms "
          f"({floor / tb:.0%} of the batched step); largest loop/batched ratio it allows here: {tl / floor:.1f}x")
    res = trial_times(args.flows, args.seeds)
    ratio = {}
    for name, (times, cs) in res.items():
        te, tg = np.mean(times["enkode"]), np.mean(times["gp-m32"])
        ratio[name] = te / tg
        print(f"paper-scale active trials on {name} ({args.seeds} seeds): EnKode {te:.2f} s (CS at N=36 "
              f"{np.mean(cs['enkode']):.3f}), GP-m32 {tg:.2f} s (CS {np.mean(cs['gp-m32']):.3f}), ratio {te / tg:.2f}")
    print(f"step ratio loop/batched = {tl / tb:.1f}x")
    last = "bickley" if "bickley" in ratio else args.flows[-1]
    print(f"trial time ratio EnKode/GP-m32 = {ratio[last]:.2f}")


if __name__ == "__main__":
    main()
