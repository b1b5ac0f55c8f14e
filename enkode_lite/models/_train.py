"""Training of the EnKode members: the loss of paper eq. (7) (or Algorithm 1's state loss) and its gradient.

The model is tiny (a d x d matrix and 3 nu feature weights per member), so a step of autograd is mostly
per-operation overhead. ``Step`` writes the gradient out by hand as a dozen batched tensor operations into
buffers allocated once per fit, and ``Trainer`` applies PyTorch's fused Adam kernel (the one behind
``torch.optim.Adam/AdamW(fused=True)``), so the update (moments, bias correction, weight decay) is exactly
the optimiser's. ``autograd_grads`` computes the same gradients with autograd; the tests check that the two
agree, and that training matches ``torch.optim`` step for step.

Shapes: ``Z01`` stacks the scaled X_k (first ``n`` rows) and X_{k+1}: (M, 2n, 2). The features of member m are
``Wb[m]`` (nu, 3): frequencies w (columns 0, 1) and phase b (column 2), so that A = [z, 1] Wb^T = w . z + b is one
product (``Trainer`` stores Wb^T, (M, 3, nu), and hands out ``Wb`` as its transposed view). ``Kp`` (M, d, d) is
K itself (``residual=False``) or D with K = I + D (``residual=True``).

Loss per member, with Psi0 = Psi(X_k), Psi1 = Psi(X_{k+1}) and R the residual:

- ``"lifted"`` (eq. 7): R = Psi1 - Psi0 K^T, L = mean(R^2) over n x d entries;
- ``"state"`` (Algorithm 1, MSE(x_hat_{k+1}, x_{k+1})): R = Z1 - Psi0 K[:2]^T, L = mean(R^2) over n x 2.

Gradient (dL/dR = c R, c = 2 / size): dL/dK_used = -c R^T Psi0; dL/dPsi0 = -c R K_used; dL/dPsi1 = c R (lifted
only). Only the cosine columns of Psi depend on (w, b): with A = [z, 1] Wb^T, dL/dA = -sin(A) dL/dcos, so
dL/dWb = (dL/dA)^T [z, 1], summed over both ends of the pairs.
"""
from __future__ import annotations

import numpy as np


def _torch():
    import torch  # the package's one torch dependency lives in the model layer
    return torch


def lift_t(W, b, Z):
    """Psi(z) of every member, torch: Z (M, n, 2) -> (M, n, d); also returns A = Z W^T + b."""
    torch = _torch()
    A = torch.baddbmm(b[:, None, :], Z, W.transpose(1, 2))
    return torch.cat([Z, torch.cos(A)], dim=-1), A


class Step:
    """One fit's gradient computation: buffers and views made once, then ``__call__`` per step.

    Layout, chosen by timing each operation (``python benchmarks/speed.py`` prints the step time): the angles,
    cosines and sines are member-major (M, ends x n, nu) contiguous arrays, so each transcendental function is
    one pass over contiguous memory (a cosine written straight into the strided columns of Psi is about a
    third slower than one computed contiguously and copied); Psi and -dL/dPsi are end-major (ends, M, n, d),
    so Psi0 and Psi1 are contiguous operands of the three d x d products. The small products (w . z + b and the
    gradient of Wb) run as one ``bmm`` over (member, end) blocks with the 3-row operand on the left. Every
    product has the same shape per block as in a plain per-end formulation, so a trial's numbers do not depend
    on this layout (torch picks a product's kernel by its size, and a different kernel rounds differently).

    Parameters
    ----------
    Wb, Kp : torch tensors (views of the trainer's flat parameters)
    gWb, gKp : torch tensors (views of the flat gradient) written by each call
    Z01 : torch tensor of shape (M, 2n, 2)
    n : int
    loss : {"lifted", "state"}
    residual : bool
    """

    def __init__(self, Wb, Kp, gWb, gKp, Z01, n, loss, residual):
        torch = _torch()
        M, nu, _ = Wb.shape
        d = nu + 2
        self.n, self.loss, self.residual = n, loss, residual
        self.size = n * (d if loss == "lifted" else 2)
        self.c = 2.0 / self.size
        ends = 2 if loss == "lifted" else 1        # the state loss does not lift X_{k+1}
        rows = ends * n
        # member-major [z, 1] of the lifted ends, (M, rows, 3), and the angles A and sines S in that layout
        self.Z1 = torch.cat([Z01[:, :rows], torch.ones(M, rows, 1)], dim=-1)
        self.A = torch.empty((M, rows, nu))
        self.C = torch.empty_like(self.A)
        self.S = torch.empty_like(self.A)
        # end-major Psi and -dL/dPsi, (ends, M, n, d): Psi0 = P[0] and Psi1 = P[1] are contiguous blocks
        Z = torch.stack([Z01[:, :n], Z01[:, n:]])                        # (2, M, n, 2)
        self.P = torch.empty((ends, M, n, d))
        self.P[..., :2] = Z[:ends]                                       # the identity observable, once
        self.Q = torch.empty((ends, M, n, d))
        self.R = torch.empty((M, n, d if loss == "lifted" else 2))
        self.base = Z[1] if not residual else Z[1] - Z[0]                # state loss: the target of R
        # views, made once (parameters are updated in place, so they stay valid)
        self.WbT, self.Kp, self.KpT = Wb.transpose(1, 2), Kp, Kp.transpose(1, 2)
        self.Ku, self.KuT = Kp[:, :2, :], Kp[:, :2, :].transpose(1, 2)
        self.P0, self.Q0 = self.P[0], self.Q[0]
        self.P1 = self.P[1] if ends == 2 else None
        self.Q1 = self.Q[1] if ends == 2 else None
        # the cosine columns of P and Q seen in the member-major layout of A and S
        self.Pc_m = self.P[..., 2:].permute(1, 0, 2, 3)                  # (M, ends, n, nu) view
        self.Qc_m = self.Q[..., 2:].permute(1, 0, 2, 3)
        self.C_m, self.S_m = self.C.view(M, ends, n, nu), self.S.view(M, ends, n, nu)
        self.RT = self.R.transpose(1, 2)
        # dL/dWb = sum over the ends of ([z, 1]^T S)^T: one block per (member, end); [z, 1]^T (3 x n) on the
        # left makes a 3 x nu product, about 4x faster than S^T [z, 1] (nu x 3), with the same numbers
        self.Se = self.S.view(M * ends, n, nu)
        self.Z1e = self.Z1.view(M * ends, n, 3)
        self.Z1T = self.Z1e.transpose(1, 2).contiguous()
        # A is computed per (member, end) block too: torch multiplies small products without BLAS, so one
        # (2n x 3) block per member would round differently from two (n x 3) ones for n <= 2
        self.Ae = self.A.view(M * ends, n, nu)
        self.WbTe = torch.empty((M, ends, 3, nu))
        self.G2 = torch.empty((M, ends, 3, nu))
        self.G2e = self.G2.view(M * ends, 3, nu)
        self.gWb, self.gWbT, self.gKp, self.gKu = gWb, gWb.transpose(1, 2), gKp, gKp[:, :2, :]
        if not (self.WbT.is_contiguous() and self.gWbT.is_contiguous()):
            raise ValueError("Step expects Wb and gWb as transposed views of (M, 3, nu) tensors (see Trainer)")

    def __call__(self, norms_out):
        """Write the gradients, and ||R|| of each member (before the step) into ``norms_out`` (M,)."""
        torch = _torch()
        c, R = self.c, self.R
        self.WbTe.copy_(self.WbT[:, None])                               # w . z + b, one block per end
        torch.bmm(self.Z1e, self.WbTe.view(-1, 3, self.WbT.shape[-1]), out=self.Ae)
        torch.cos(self.A, out=self.C)                                    # contiguous, then copied into Psi:
        self.Pc_m.copy_(self.C_m)                                        # faster than a strided cos
        if self.loss == "lifted":
            if self.residual:                                            # R = Psi1 - Psi0 - Psi0 D^T
                torch.sub(self.P1, self.P0, out=R)
                R.baddbmm_(self.P0, self.KpT, alpha=-1.0)
            else:
                torch.baddbmm(self.P1, self.P0, self.KpT, alpha=-1.0, out=R)
            torch.baddbmm(self.gKp, self.RT, self.P0, beta=0.0, alpha=-c, out=self.gKp)   # dL/dK = -c R^T Psi0
            # Q0 = -dL/dPsi0 = c R K (= c (R + R D) when K = I + D); Q1 = -dL/dPsi1 = -c R
            if self.residual:
                torch.baddbmm(R, R, self.Kp, beta=c, alpha=c, out=self.Q0)
            else:
                torch.bmm(R, self.Kp, out=self.Q0).mul_(c)
            torch.mul(R, -c, out=self.Q1)
        else:
            # K[:2] = I[:2] + D[:2] (residual) or K[:2]; the identity part maps z0 to z0 and contributes nothing
            # to the cosine columns of Q0 below
            torch.baddbmm(self.base, self.P0, self.KuT, alpha=-1.0, out=R)
            self.gKp.zero_()
            torch.baddbmm(self.gKu, self.RT, self.P0, beta=0.0, alpha=-c, out=self.gKu)
            torch.bmm(R, self.Ku, out=self.Q0).mul_(c)
        torch.linalg.vector_norm(R, dim=(1, 2), out=norms_out)
        torch.sin(self.A, out=self.S)
        self.S_m.mul_(self.Qc_m)                                         # dL/dA = -sin(A) dL/dcos = sin(A) Q
        torch.bmm(self.Z1T, self.Se, out=self.G2e)
        torch.sum(self.G2, dim=1, out=self.gWbT)


def autograd_grads(W, b, Kp, Z01, n, loss="lifted", residual=True):
    """Losses (M,) and gradients (dW, db, dKp) through autograd: the reference the tests compare against."""
    torch = _torch()
    with torch.enable_grad():
        W, b, Kp = (t.detach().clone().requires_grad_(True) for t in (W, b, Kp))
        P, _ = lift_t(W, b, Z01)
        K = Kp + torch.eye(Kp.shape[-1], dtype=Kp.dtype) if residual else Kp
        if loss == "lifted":
            R = P[:, n:] - P[:, :n] @ K.transpose(1, 2)
        else:
            R = Z01[:, n:] - P[:, :n] @ K[:, :2, :].transpose(1, 2)
        losses = R.pow(2).mean(dim=(1, 2))
        losses.sum().backward()   # sum: member m's gradient is that of its own loss alone
    return losses.detach(), W.grad, b.grad, Kp.grad


class Trainer:
    """Full-batch Adam/AdamW on the members' (Wb, Kp), with an optional stop once the loss has settled.

    The parameters live in one flat float32 vector (Wb and Kp are views of it), and so do their gradients and
    Adam's moments, so an update is one fused kernel for the whole ensemble. Decoupled decay multiplies each
    decayed parameter by 1 - lr * weight_decay before the step (as AdamW does), coupled decay adds
    weight_decay * p to its gradient (as Adam's weight_decay does); the phases b are decayed only with
    ``decay_phases``. ``state()``/``load()`` copy weights and moments, so a warm start continues exactly.
    """

    betas = (0.9, 0.999)
    eps = 1e-8

    def __init__(self, W, b, Kp, *, lr, weight_decay, decoupled, decay_phases, loss, residual, engine="manual"):
        torch = _torch()
        M, nu, _ = np.shape(W)
        d = nu + 2
        # Wb is stored transposed, (M, 3, nu): A = [z, 1] Wb^T then reads a contiguous operand, and so does
        # the gradient's product (Adam is elementwise: the order of the flat vector changes nothing else)
        WbT0 = np.concatenate([np.asarray(W), np.asarray(b)[..., None]], axis=-1).transpose(0, 2, 1)
        self._n_wb = WbT0.size
        self.theta = torch.tensor(np.concatenate([WbT0.ravel(), np.ravel(Kp)]), dtype=torch.float32)
        self.grad = torch.zeros_like(self.theta)
        self.Wb = self.theta[:self._n_wb].view(M, 3, nu).transpose(1, 2)
        self.Kp = self.theta[self._n_wb:].view(M, d, d)
        self.gWb = self.grad[:self._n_wb].view(M, 3, nu).transpose(1, 2)
        self.gKp = self.grad[self._n_wb:].view(M, d, d)
        self.W, self.b = self.Wb[..., :2], self.Wb[..., 2]
        self.m = torch.zeros_like(self.theta)
        self.v = torch.zeros_like(self.theta)
        self.step_t = torch.zeros(())
        self.configure(lr, weight_decay, decoupled, decay_phases)
        self.loss, self.residual, self.engine = loss, residual, engine

    def configure(self, lr, weight_decay, decoupled, decay_phases):
        """Set the optimiser's hyperparameters (a warm start may change them between fits)."""
        torch = _torch()
        self.lr, self.wd, self.decoupled = float(lr), float(weight_decay), bool(decoupled)
        mask = torch.ones_like(self.theta)
        if not decay_phases:
            mask[:self._n_wb].view(self.Wb.transpose(1, 2).shape)[:, 2] = 0.0   # a phase has no natural zero
        self._uniform = bool(decay_phases)
        self._decay = (1.0 - self.lr * self.wd * mask) if self.decoupled else self.wd * mask

    def _adam(self):
        torch = _torch()
        if self.wd and not self._uniform:      # per-parameter decay, then the plain fused Adam step
            if self.decoupled:
                self.theta.mul_(self._decay)
            else:
                self.grad.addcmul_(self.theta, self._decay)
            wd = 0.0
        else:
            wd = self.wd
        self.step_t.add_(1.0)
        fused = torch._fused_adamw_ if self.decoupled else torch._fused_adam_
        fused([self.theta], [self.grad], [self.m], [self.v], [], [self.step_t], lr=self.lr, beta1=self.betas[0],
              beta2=self.betas[1], weight_decay=wd, eps=self.eps, amsgrad=False, maximize=False)

    def run(self, Z01, n, n_steps, tol=0.0, window=20):
        """Up to ``n_steps`` steps; returns (loss history (steps, M), reason).

        With ``tol > 0`` training stops once, for every member, the mean loss over the last ``window`` steps
        improved on the window before it by less than ``tol`` times the member's loss at the first step of
        this fit (reason ``"converged"``): a fit that has settled, or that has driven its loss to a negligible
        fraction of where it started, stops. Otherwise all steps run (reason ``"n_steps"``). A non-finite
        loss stops the fit at the end of its window (``"diverged"``).
        """
        torch = _torch()
        M = self.Kp.shape[0]
        norms = torch.empty((n_steps, M))
        hist = norms.numpy()                      # shares memory: read the norms without copying
        step = Step(self.Wb, self.Kp, self.gWb, self.gKp, Z01, n, self.loss, self.residual)
        reason, done = "n_steps", n_steps
        with torch.no_grad():
            for i in range(n_steps):
                if self.engine == "manual":
                    step(norms[i])
                else:
                    losses, dW, db, dKp = autograd_grads(self.W, self.b, self.Kp, Z01, n, self.loss, self.residual)
                    norms[i] = (losses * step.size).sqrt()
                    self.gWb[..., :2], self.gWb[..., 2], self.gKp[...] = dW, db, dKp
                self._adam()
                k = i + 1
                if k % window and k != n_steps:
                    continue
                if not np.isfinite(hist[max(0, k - window):k]).all():        # checked once per window
                    reason, done = "diverged", k
                    break
                if tol > 0 and k % window == 0 and k >= 2 * window:
                    last = np.square(hist[k - window:k]).mean(axis=0)
                    prev = np.square(hist[k - 2 * window:k - window]).mean(axis=0)
                    if np.all(prev - last <= tol * np.square(hist[0])):
                        reason, done = "converged", k
                        break
        return np.square(hist[:done]) / step.size, reason

    def state(self):
        return tuple(t.clone() for t in (self.theta, self.m, self.v, self.step_t))

    def load(self, state):
        for t, s in zip(state, (self.theta, self.m, self.v, self.step_t)):
            s.copy_(t)

    def numpy(self):
        """(W, b, K) as float64 arrays (K = I + D for the residual parametrisation)."""
        K = self.Kp.numpy().astype(float)
        if self.residual:
            K = K + np.eye(K.shape[-1])
        return self.W.numpy().astype(float), self.b.numpy().astype(float), K


def initial_Kp(n_members, d, residual):
    """K starts at the identity: D = 0 (residual) or K = I (plain); the prediction starts at "no flow"."""
    if residual:
        return np.zeros((n_members, d, d))
    return np.broadcast_to(np.eye(d), (n_members, d, d)).copy()
