"""Models: known answers (linear systems), the batched ensemble, the estimator contract, errors that teach."""
import warnings

import numpy as np
import pytest
import torch

from enkode_lite import NotFittedError, boustrophedon_lattice
from enkode_lite.flows import BickleyJet
from enkode_lite.metrics import score_field
from enkode_lite.models import (
    MODELS,
    FlowModel,
    FourierEDMD,
    FourierFeatures,
    GPBaseline,
    KoopmanEnsemble,
    MeanCurrent,
    clone,
    make_model,
    model_key,
    model_label,
    readout,
)

A = np.array([[0.9, -0.2], [0.1, 0.95]])
BOX = [[-1.0, 1.0], [-1.0, 1.0]]
DT = 1.0


@pytest.fixture
def linear_data():
    X0 = np.random.default_rng(0).uniform(-1, 1, size=(200, 2))
    return X0, X0 @ A.T


def test_dmd_recovers_a_linear_map_exactly(linear_data):
    m = FourierEDMD(n_features=0, alpha=0.0).fit(*linear_data, DT, bounds=BOX)
    np.testing.assert_allclose(m.K_[0], A, atol=1e-10)


def test_edmd_spectrum_contains_the_linear_eigenvalues(linear_data):
    m = FourierEDMD(n_features=12, alpha=0.0, random_state=1).fit(*linear_data, DT, bounds=BOX)
    lam = m.eigenvalues_[0]
    for true in np.linalg.eigvals(A):
        assert np.min(np.abs(lam - true)) < 1e-6
    # the identity block is exact: next states are predicted without error
    np.testing.assert_allclose(m.predict_next_members(linear_data[0])[0], linear_data[1], atol=1e-8)


def test_edmd_eigenfunctions_evolve_by_their_eigenvalue(linear_data):
    m = FourierEDMD(n_features=0, alpha=0.0).fit(*linear_data, DT, bounds=BOX)
    X0, X1 = linear_data
    psi0, psi1 = m.eigenfunctions(X0)[0], m.eigenfunctions(X1)[0]
    np.testing.assert_allclose(psi1, psi0 * m.eigenvalues_[0], atol=1e-10)


def test_one_lift_and_one_readout_serve_both_models():
    f = BickleyJet()
    X0, X1 = f.measure(f.test_points[::40])
    for m in (FourierEDMD(n_features=6, n_members=2, random_state=0).fit(X0, X1, f.dt, f.bounds),
              KoopmanEnsemble(n_members=2, n_features=6, n_steps=5, random_state=0).fit(X0, X1, f.dt, f.bounds)):
        T = f.test_points[:50]
        Z = m.frame_.to_z(T)
        psi = FourierFeatures(m.W_, m.b_)(Z)
        tol = 1e-12 if m.features_.precision == "float64" else 2e-6     # EnKode's weights are float32
        np.testing.assert_allclose(m.lift(T), psi, atol=tol)
        np.testing.assert_allclose(psi[..., :2], np.broadcast_to(Z, psi[..., :2].shape))        # identity first
        np.testing.assert_allclose(psi[..., 2:], np.cos(Z @ m.W_.transpose(0, 2, 1) + m.b_[:, None, :]), atol=tol)
        v = m.frame_.velocity_to_x(readout(m.K_, psi) - Z, f.dt)
        np.testing.assert_allclose(m.predict_members(T), v, atol=tol * np.abs(v).max() * 10)


def test_ensemble_shapes_and_loss_decreases():
    f = BickleyJet()
    X0, X1 = f.measure(f.test_points[::40])
    m = KoopmanEnsemble(n_members=4, n_features=16, n_steps=150, tol=0, random_state=0).fit(X0, X1, f.dt, f.bounds)
    assert m.K_.shape == (4, 18, 18) and m.W_.shape == (4, 16, 2) and m.b_.shape == (4, 16)
    assert m.predict_members(f.test_points).shape == (4, len(f.test_points), 2)
    assert m.predict(f.test_points).shape == (len(f.test_points), 2)
    assert m.loss_history_.shape == (150, 4) and m.n_steps_ == 150 and m.stop_reason_ == "n_steps"
    assert np.all(m.loss_history_[-1] < 0.5 * m.loss_history_[0])
    assert m.n_members_ == 4 and isinstance(m, FlowModel)


def test_early_stop_stops_for_the_right_reason():
    rng = np.random.default_rng(0)
    X0 = rng.uniform(-1, 1, (12, 2))
    X1 = X0 + 0.05 * np.column_stack([-X0[:, 1], X0[:, 0]])
    kw = dict(n_members=3, n_features=8, n_steps=600, tol_window=20, random_state=0)
    full = KoopmanEnsemble(**kw, tol=0).fit(X0, X1, DT, BOX)
    early = KoopmanEnsemble(**kw, tol=0.01).fit(X0, X1, DT, BOX)
    assert full.stop_reason_ == "n_steps" and full.n_steps_ == 600
    assert early.stop_reason_ == "converged" and early.n_steps_ < 600 and early.n_steps_ % 20 == 0
    h = early.loss_history_
    # the rule: the last 20 steps improved on the 20 before by less than tol x the first loss, for every member
    assert np.all(h[-40:-20].mean(0) - h[-20:].mean(0) <= 0.01 * h[0])
    # and one window earlier it had not stopped: some member still improved by more
    assert np.any(h[-60:-40].mean(0) - h[-40:-20].mean(0) > 0.01 * h[0])
    # and the stopped fit is a prefix of the full one (same steps, same numbers)
    np.testing.assert_array_equal(h, full.loss_history_[:early.n_steps_])


@pytest.mark.parametrize("loss", ["lifted", "state"])
@pytest.mark.parametrize("residual", [True, False])
@pytest.mark.parametrize("n", [1, 2, 7])    # 1 and 2: products small enough that torch multiplies them without BLAS
def test_hand_written_gradients_equal_autograd(loss, residual, n):
    from enkode_lite.models._train import Step, Trainer, autograd_grads

    rng = np.random.default_rng(1)
    M, nu = 3, 8
    tr = Trainer(rng.normal(0, 3, (M, nu, 2)), rng.uniform(0, 6, (M, nu)), rng.normal(0, 0.1, (M, nu + 2, nu + 2)),
                 lr=1e-2, weight_decay=0.0, decoupled=True, decay_phases=False, loss=loss, residual=residual)
    Z = torch.tensor(rng.uniform(-1, 1, (M, 2 * n, 2)), dtype=torch.float32)
    step = Step(tr.Wb, tr.Kp, tr.gWb, tr.gKp, Z, n, loss, residual)
    norms = torch.empty(M)
    with torch.no_grad():
        step(norms)
    ref_loss, dW, db, dKp = autograd_grads(tr.W, tr.b, tr.Kp, Z, n, loss, residual)
    for got, want in ((norms ** 2 / step.size, ref_loss), (tr.gWb[..., :2], dW), (tr.gWb[..., 2], db),
                      (tr.gKp, dKp)):
        np.testing.assert_allclose(got.numpy(), want.numpy(), rtol=2e-5, atol=1e-7)


@pytest.mark.parametrize("decoupled", [True, False])
@pytest.mark.parametrize("decay_phases", [True, False])
def test_training_is_torch_adam_exactly(decoupled, decay_phases):
    # the flat-buffer trainer against torch.optim.Adam/AdamW with autograd, 50 steps
    from enkode_lite.models._train import Trainer, autograd_grads, initial_Kp

    rng = np.random.default_rng(2)
    feats = FourierFeatures.sample(2, 6, 3.0, 0)
    Kp0 = initial_Kp(2, 8, True)
    Z = torch.tensor(rng.uniform(-1, 1, (2, 10, 2)), dtype=torch.float32)
    tr = Trainer(feats.W, feats.b, Kp0, lr=1e-2, weight_decay=1e-2, decoupled=decoupled, decay_phases=decay_phases,
                 loss="lifted", residual=True)
    hist, reason = tr.run(Z, 5, 50)
    W, b, Kp = (torch.tensor(a, dtype=torch.float32, requires_grad=True) for a in (feats.W, feats.b, Kp0))
    kind = torch.optim.AdamW if decoupled else torch.optim.Adam
    opt = kind([{"params": [W, Kp], "weight_decay": 1e-2},
                {"params": [b], "weight_decay": 1e-2 if decay_phases else 0.0}], lr=1e-2)
    ref = []
    for _ in range(50):
        loss, gW, gb, gK = autograd_grads(W, b, Kp, Z, 5)
        ref.append(loss.numpy())
        W.grad, b.grad, Kp.grad = gW, gb, gK
        opt.step()
    assert reason == "n_steps"
    np.testing.assert_allclose(hist, np.array(ref), rtol=1e-4)
    for mine, want in ((tr.W, W), (tr.b, b), (tr.Kp, Kp)):
        np.testing.assert_allclose(mine.numpy(), want.detach().numpy(), rtol=1e-4, atol=1e-6)


def test_batched_members_train_exactly_like_separate_models():
    rng = np.random.default_rng(3)
    X0 = rng.uniform(-1, 1, (20, 2))
    X1 = X0 + 0.1 * np.column_stack([-X0[:, 1], X0[:, 0]])
    ens = KoopmanEnsemble(n_members=3, n_features=8, n_steps=60, tol=0, random_state=0).fit(X0, X1, DT, BOX)
    init = ens.initial_features_
    for m in range(3):
        single = KoopmanEnsemble(n_members=1, n_features=8, n_steps=0, tol=0, warm_start=True).fit(X0, X1, DT, BOX)
        single._trainer.W.copy_(torch.tensor(init.W[m:m + 1], dtype=torch.float32))
        single._trainer.b.copy_(torch.tensor(init.b[m:m + 1], dtype=torch.float32))
        single.set_params(n_steps=60).fit(X0, X1, DT, BOX)
        np.testing.assert_allclose(single.K_[0], ens.K_[m], atol=2e-5)
        np.testing.assert_allclose(single.W_[0], ens.W_[m], atol=2e-5)


def test_warm_start_continues_and_cold_start_restarts():
    X0 = np.random.default_rng(1).uniform(-1, 1, (10, 2))
    X1 = X0 * 1.05
    m = KoopmanEnsemble(n_members=2, n_features=4, n_steps=20, warm_start=True, random_state=0)
    m.fit(X0, X1, DT, BOX)
    first = m.loss_history_[-1].copy()
    m.fit(X0, X1, DT, BOX)
    assert m.n_fits_ == 2 and np.all(m.loss_history_[0] <= first * 1.01)
    cold = clone(m, warm_start=False)
    cold.fit(X0, X1, DT, BOX)
    cold.fit(X0, X1, DT, BOX)
    assert cold.n_fits_ == 1


def test_warm_start_without_bounds_refuses_data_outside_its_frame():
    # a one-sample fit has a tiny frame: the next samples would land hundreds of half-widths out and alias
    f = BickleyJet()
    X0, X1 = f.measure(f.test_points[::50])
    m = KoopmanEnsemble(n_members=2, n_features=4, n_steps=2, warm_start=True, random_state=0)
    m.fit(X0[:1], X1[:1], f.dt)
    with pytest.raises(ValueError, match="bounds="):
        m.fit(X0, X1, f.dt)
    with pytest.raises(ValueError, match="bounds changed"):
        KoopmanEnsemble(n_steps=1, warm_start=True).fit(X0, X1, f.dt, f.bounds).fit(X0, X1, f.dt, BOX)


def test_bounds_must_contain_the_samples():
    f = BickleyJet()
    X0, X1 = f.measure(f.test_points[::50])
    with pytest.raises(ValueError, match="outside bounds"):
        KoopmanEnsemble(n_steps=1).fit(X0, X1, f.dt, bounds=[[0, 5], [-3, 3]])


def test_displacements_larger_than_the_domain_warn():
    f = BickleyJet()
    X0, X1 = f.measure(f.test_points[::50])
    with pytest.warns(RuntimeWarning, match="dt"):
        FourierEDMD(n_features=2).fit(X0, X0 + 100 * (X1 - X0), f.dt, f.bounds)


def test_dt_is_required():
    X = np.zeros((2, 2))
    for m in (KoopmanEnsemble(n_steps=1), FourierEDMD(), GPBaseline(), MeanCurrent()):
        with pytest.raises(TypeError, match="dt"):
            m.fit(X, X + 1)


def test_same_seed_same_weights():
    X0 = np.random.default_rng(1).uniform(-1, 1, (10, 2))
    a = KoopmanEnsemble(n_members=2, n_features=4, n_steps=30, random_state=7).fit(X0, X0 * 1.1, DT, BOX)
    b = KoopmanEnsemble(n_members=2, n_features=4, n_steps=30, random_state=7).fit(X0, X0 * 1.1, DT, BOX)
    np.testing.assert_array_equal(a.K_, b.K_)


def test_a_diverged_fit_leaves_the_model_unfitted_or_as_it_was():
    X0 = np.random.default_rng(1).uniform(-1, 1, (10, 2))
    m = KoopmanEnsemble(n_members=2, n_features=4, n_steps=5, lr=1e30, random_state=0)
    with pytest.raises(FloatingPointError, match="diverged"):
        m.fit(X0, X0 * 1.1, DT, BOX)
    with pytest.raises(NotFittedError):
        m.predict(X0)
    assert not hasattr(m, "K_") and not hasattr(m, "frame_")
    ok = KoopmanEnsemble(n_members=2, n_features=4, n_steps=5, warm_start=True, random_state=0).fit(X0, X0 * 1.1,
                                                                                                 DT, BOX)
    K = ok.K_.copy()
    ok.set_params(lr=1e30)
    with pytest.raises(FloatingPointError):
        ok.fit(X0, X0 * 1.1, DT, BOX)
    np.testing.assert_array_equal(ok.K_, K)
    ok.set_params(lr=1e-2).fit(X0, X0 * 1.1, DT, BOX)     # and training can go on from the kept state
    assert np.all(np.isfinite(ok.K_)) and ok.n_fits_ == 2


@pytest.mark.parametrize("model", [KoopmanEnsemble(n_steps=1), FourierEDMD(), GPBaseline(), MeanCurrent()])
def test_predict_before_fit(model):
    with pytest.raises(NotFittedError, match="call fit"):
        model.predict(np.zeros((3, 2)))


@pytest.mark.parametrize("X0,X1,msg", [
    (np.zeros((3, 3)), np.zeros((3, 3)), "3 columns"),
    (np.zeros((3, 2)), np.zeros((4, 2)), "exactly one"),
    (np.zeros((0, 2)), np.zeros((0, 2)), "empty"),
    (np.array([[0.0, np.nan]]), np.zeros((1, 2)), "NaN"),
    (np.array([[0.0, np.inf]]), np.zeros((1, 2)), "NaN or inf"),
    (np.zeros(2), np.zeros(2), "single point"),
    ("abc", np.zeros((1, 2)), "array"),
])
def test_bad_training_data(X0, X1, msg):
    with pytest.raises((ValueError, TypeError), match=msg):
        KoopmanEnsemble(n_steps=1).fit(X0, X1, DT)


def test_torch_tensors_are_data():
    X0 = torch.rand(5, 2, requires_grad=True)
    m = FourierEDMD(n_features=2).fit(X0, X0.detach() * 1.01, DT, BOX)
    assert m.predict(X0).shape == (5, 2)


@pytest.mark.parametrize("params,msg", [({"n_members": 0}, "n_members"), ({"n_features": -1}, "n_features"),
                                         ({"lr": 0.0}, "lr"), ({"n_members": 2.5}, "integer"),
                                         ({"loss": "l1"}, "loss"), ({"parametrization": "x"}, "parametrization"),
                                         ({"scaling": "log"}, "scaling"), ({"tol": -1.0}, "tol")])
def test_bad_hyperparameters(params, msg):
    with pytest.raises((ValueError, TypeError), match=msg):
        KoopmanEnsemble(n_steps=1, **params).fit(np.zeros((2, 2)), np.ones((2, 2)), DT)


def test_bad_predict_points():
    m = FourierEDMD(n_features=2).fit(np.zeros((3, 2)), np.ones((3, 2)), DT)
    with pytest.raises(ValueError, match="columns"):
        m.predict(np.zeros((3, 1)))


# --- scikit-learn's estimator contract ---------------------------------------------------------------------

@pytest.mark.parametrize("key", ["enkode", "edmd", "gp-m32", "mean"])
def test_sklearn_clone_works_and_copies_parameters(key):
    from sklearn.base import clone as sk_clone

    rng = np.random.default_rng(5)
    kw = {"random_state": rng} if "random_state" in MODELS[key].cls.param_names() else {}
    m = make_model(key, **kw)
    c = sk_clone(m)
    assert type(c) is type(m) and c.get_params().keys() == m.get_params().keys()
    if kw:
        assert c.random_state is not m.random_state           # a Generator is copied, never shared
        assert c.random_state.bit_generator.state == m.random_state.bit_generator.state
    ours = clone(m)
    assert not hasattr(ours, "frame_") and ours.get_params(deep=True).keys() == m.get_params().keys()


def test_set_params_and_unknown_names():
    m = KoopmanEnsemble().set_params(n_members=3)
    assert m.n_members == 3
    with pytest.raises(ValueError, match="no parameter"):
        m.set_params(nu=3)


def test_registry_names_labels_and_keys():
    assert make_model("gp-rbf-noopt").optimize == "early"
    assert model_label("gp-rbf-noopt") == "GP-rbf w/o opt" and model_label(make_model("mean")) == "Mean current"
    for key in MODELS:
        assert model_key(make_model(key)) == key
    assert make_model("enkode", n_members=3).n_members == 3
    with pytest.raises(ValueError, match="unknown model"):
        make_model("svm")
    with pytest.raises(ValueError, match="fixes"):
        make_model("gp-m32", kernel="rbf")
    with pytest.raises(ValueError, match="kernel"):
        GPBaseline(kernel="linear").fit(np.zeros((2, 2)), np.ones((2, 2)), DT)


# --- the GP and the mean current ----------------------------------------------------------------------------

def test_gp_learns_a_smooth_field_and_reports_variance():
    rng = np.random.default_rng(0)
    X0 = rng.uniform(-1, 1, (40, 2))
    V = np.column_stack([-X0[:, 1], X0[:, 0]])
    g = GPBaseline(kernel="rbf").fit(X0, X0 + 0.1 * V, dt=0.1, bounds=BOX)
    Xt = rng.uniform(-0.8, 0.8, (50, 2))
    np.testing.assert_allclose(g.predict(Xt), np.column_stack([-Xt[:, 1], Xt[:, 0]]), atol=0.05)
    far, near = g.predict_var(np.array([[5.0, 5.0]])), g.predict_var(X0[:1])
    assert far[0] > 10 * near[0]
    assert g.predict_members(Xt).shape == (1, 50, 2) and g.n_members_ == 1


def test_gp_without_opt_freezes_hyperparameters_after_ten_samples():
    rng = np.random.default_rng(0)
    g = GPBaseline(kernel="m32", optimize="early")
    for n in range(8, 14):
        X0 = rng.uniform(-1, 1, (n, 2))
        g.fit(X0, X0 * 1.1, DT, bounds=BOX)
    assert g.n_optimized_ == 2   # N = 8 and 9 only


def test_gp_lengthscales_cannot_collapse_onto_the_lattice():
    # on a 5 x 5 lattice an unbounded Matern-3/2 length-scale falls to ~1e-4 and the GP predicts exactly zero
    # flow away from the samples (CS ~ 0); the lower bound keeps it a model
    f = BickleyJet(frame="fixed")
    X0, X1 = f.measure(boustrophedon_lattice(f, 5))
    g = GPBaseline("m32").fit(X0, X1, f.dt, f.bounds)
    assert g.hyperparameters_["lengthscale"].min() >= 0.05 - 1e-9
    assert score_field(f.velocity(f.test_points), g.predict(f.test_points))["cs"] > 0.5


def test_gp_restarts_never_end_at_a_worse_likelihood():
    f = BickleyJet()
    X0, X1 = f.measure(f.test_points[::60])
    one = GPBaseline("m32").fit(X0, X1, f.dt, f.bounds)
    more = GPBaseline("m32", n_restarts=4, random_state=0).fit(X0, X1, f.dt, f.bounds)
    assert more.log_likelihood_ >= one.log_likelihood_ - 1e-6
    again = GPBaseline("m32", n_restarts=4, random_state=0).fit(X0, X1, f.dt, f.bounds)
    assert again.log_likelihood_ == more.log_likelihood_          # seeded: the same restarts


def test_gp_position_target_reverts_to_the_frame_centre():
    # the literal reading: a zero-mean GP on next positions predicts x_{k+1} -> centre far from the data
    X0 = np.array([[0.5, 0.5], [0.6, 0.5], [0.5, 0.6]])
    g = GPBaseline("rbf", target="position", optimize="early", early_until=1).fit(X0, X0 + 0.01, DT, BOX)
    far = np.array([[-0.95, -0.95]])
    v = g.predict(far)[0]
    assert np.dot(v, -far[0]) > 0                                  # pointing back toward the origin


def test_mean_current_predicts_the_mean_measured_velocity():
    X0 = np.random.default_rng(0).uniform(-1, 1, (6, 2))
    V = np.random.default_rng(1).normal(size=(6, 2))
    m = MeanCurrent().fit(X0, X0 + 0.1 * V, 0.1, BOX)
    np.testing.assert_allclose(m.predict(np.zeros((3, 2))), np.tile(V.mean(0), (3, 1)))


def test_coupled_adam_decay_collapses_frequencies_decoupled_does_not():
    # once the data are fitted, Adam normalises the coupled decay term: w shrinks at ~lr per step
    rng = np.random.default_rng(0)
    X0 = rng.uniform(-1, 1, (12, 2))
    X1 = X0 + 0.05 * np.column_stack([-X0[:, 1], X0[:, 0]])
    kw = dict(n_members=2, n_features=8, n_steps=1500, tol=0, random_state=0)
    start = np.linalg.norm(KoopmanEnsemble(**kw).fit(X0, X1, DT, BOX).initial_features_.W, axis=-1).mean()
    coupled = KoopmanEnsemble(**kw, weight_decay=1e-4, decoupled=False).fit(X0, X1, DT, BOX)
    decoupled = KoopmanEnsemble(**kw, weight_decay=1e-2).fit(X0, X1, DT, BOX)
    w = {name: np.linalg.norm(m.W_, axis=-1).mean() for name, m in [("c", coupled), ("d", decoupled)]}
    assert w["d"] > 0.7 * start and w["c"] < 0.5 * w["d"], (start, w)


def test_plain_K_and_state_loss_train():
    rng = np.random.default_rng(0)
    X0 = rng.uniform(-1, 1, (12, 2))
    X1 = X0 + 0.05 * np.column_stack([-X0[:, 1], X0[:, 0]])
    for kw in ({"parametrization": "plain"}, {"loss": "state"}, {"loss": "state", "parametrization": "plain"}):
        m = KoopmanEnsemble(n_members=2, n_features=8, n_steps=200, random_state=0, **kw).fit(X0, X1, DT, BOX)
        assert m.loss_history_[-1].max() < m.loss_history_[0].min()
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            assert np.isfinite(m.predict(X0)).all()
