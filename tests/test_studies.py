"""Studies: resumable after a kill, safe to share, committed results reproducible, tables with intervals."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from enkode_lite.studies import (
    ResultStore,
    StoreError,
    TrialSpec,
    compare_with_paper,
    format_paired,
    format_sensitivity,
    format_table,
    run_spec,
    run_study,
    sensitivity_specs,
    table_specs,
)
from enkode_lite.studies.specs import config_params

REPO = Path(__file__).resolve().parents[1]
CMD = [sys.executable, "-m", "enkode_lite", "study", "--preset", "quick", "--flows", "bickley",
       "--models", "gp-rbf", "enkode", "--strategies", "active", "--trials", "4", "--jobs", "2", "--no-progress"]
SAME = ("cs", "me", "epe", "X0", "X1", "n_samples", "model_params", "seed", "chosen")


def _by_key(root):
    return {r["key"]: r for r in ResultStore(root).results()}


def _quick_specs(models=("gp-rbf",), strategies=("active",), trials=1, **kw):
    return [s for s in table_specs("quick", flows=["bickley"], models=list(models), strategies=list(strategies), **kw)
            if s.trial < trials]


@pytest.mark.slow
def test_a_killed_study_resumes_without_loss_or_duplicates(tmp_path):
    killed, clean = tmp_path / "killed", tmp_path / "clean"
    proc = subprocess.Popen(CMD + ["--results", str(killed)], cwd=REPO, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 240
    while time.time() < deadline and len(list(killed.glob("*.json"))) < 2:
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)           # the process and its workers, mid-study
    proc.wait()
    n_before = len(list(killed.glob("*.json")))
    assert 2 <= n_before < 8, n_before
    subprocess.run(CMD + ["--results", str(killed)], cwd=REPO, check=True, capture_output=True)
    subprocess.run(CMD + ["--results", str(clean)], cwd=REPO, check=True, capture_output=True)
    a, b = _by_key(killed), _by_key(clean)
    assert len(list(killed.glob("*.json"))) == 8 and sorted(a) == sorted(b)
    assert not list(killed.glob(".tmp-*"))
    for k in a:
        for field in SAME:
            assert a[k][field] == b[k][field], (k, field)


def _workers_of(pid):
    out = subprocess.run(["ps", "-eo", "pid,ppid,pgid,args"], capture_output=True, text=True).stdout
    return [line for line in out.splitlines()[1:] if "loky" in line or "joblib" in line]


@pytest.mark.slow
def test_workers_do_not_outlive_a_killed_study(tmp_path):
    # kill -9 of the study process alone (not its group): its loky workers must exit on their own
    root = tmp_path / "r"
    proc = subprocess.Popen(CMD + ["--results", str(root)], cwd=REPO, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.time() + 240
    while time.time() < deadline and not list(root.glob("*.json")):
        time.sleep(0.2)
    children = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
    assert children, "the study should have started worker processes"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.time() + 20
    alive = children
    while time.time() < deadline and alive:
        time.sleep(0.5)
        alive = [c for c in children if Path(f"/proc/{c}").exists()
                 and "Z" not in Path(f"/proc/{c}/stat").read_text().split()[2]]
    assert not alive, f"workers {alive} outlived the study"
    n = len(list(root.glob("*.json")))
    time.sleep(2)
    assert len(list(root.glob("*.json"))) == n                 # and nobody writes any more


@pytest.mark.slow
def test_ctrl_c_prints_one_line_and_exits_130(tmp_path):
    root = tmp_path / "r"
    # a process started in the background by a non-interactive shell (as CI may start this suite) inherits
    # SIGINT ignored, and Python then installs no KeyboardInterrupt handler: give the study the default, as a
    # terminal's Ctrl-C would find it
    proc = subprocess.Popen(CMD + ["--results", str(root)], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 240
    while time.time() < deadline and not list(root.glob("*.json")):
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert len(lines) == 1 and "trials are stored" in lines[0] and "run the same command again" in lines[0], err
    assert "Traceback" not in err


def test_specs_are_stable_and_paired():
    specs = table_specs("quick", flows=["bickley"], models=["enkode", "gp-m32"], strategies=["active"])
    assert len({s.key for s in specs}) == len(specs)
    # trial t of every model starts from the same seed, so models are compared on paired trials
    seeds = {(s.model, s.trial): s.seed for s in specs}
    assert seeds[("enkode", 1)] == seeds[("gp-m32", 1)] != seeds[("enkode", 0)]
    assert TrialSpec.from_dict(specs[0].to_dict()) == specs[0]
    sens = sensitivity_specs("quick", sweeps=["beta"], values={"beta": (0.1, 10.0)})
    assert {dict(s.acquisition_params)["beta"] for s in sens} == {0.1, 10.0}
    base = table_specs("quick", flows=["bickley"], models=["enkode"], strategies=["active"], baselines=True)
    assert {(s.model, s.strategy, s.acquisition) for s in base} >= {("mean", "active", "distance"),
                                                                    ("enkode", "random", ""),
                                                                    ("enkode", "active", "distance")}


def test_literal_configuration_sets_the_papers_reading():
    assert config_params("literal", "gp-m32")["target"] == "position"
    e = config_params("literal", "enkode")
    assert e["parametrization"] == "plain" and e["decoupled"] is False and e["loss"] == "lifted"
    spec = table_specs("quick", flows=["bickley"], models=["enkode"], strategies=["active"], config="literal")[0]
    assert spec.config == "literal" and dict(spec.model_params)["parametrization"] == "plain"
    with pytest.raises(ValueError, match="configuration"):
        config_params("fancy", "enkode")


def test_store_is_atomic_and_ignores_leftovers(tmp_path):
    from enkode_lite._io import host_tag

    store = ResultStore(tmp_path)
    (tmp_path / f".tmp-abc.json.{host_tag()}.999999.xyz.part").write_text("{half a file")
    assert len(store) == 0 and store.results() == []
    spec = _quick_specs()[0]
    store.write(run_spec(spec))
    assert store.clean() == 1                         # its writer (pid 999999) is not running
    assert store.has(spec) and len(store) == 1 and not list(tmp_path.glob(".tmp-*"))
    assert store.load(spec)["provenance"]["package_version"]


def test_the_claims_file_beside_the_trials_is_not_read_as_a_broken_trial(tmp_path):
    import warnings

    spec = _quick_specs()[0]
    ResultStore(tmp_path).write(run_spec(spec))
    (tmp_path / "claims.json").write_text('{"rule": "...", "claims": []}')   # what `claims` writes there
    with warnings.catch_warnings():
        warnings.simplefilter("error")                 # no "skipping claims.json: not a complete trial"
        assert len(ResultStore(tmp_path).results()) == 1
    assert len(ResultStore(tmp_path)) == 1
    (tmp_path / "other.json").write_text("{}")         # any other stray file is still named
    with pytest.warns(RuntimeWarning, match="other.json"):
        assert len(ResultStore(tmp_path).results()) == 1


def test_a_truncated_result_is_named_skipped_and_recomputed(tmp_path):
    specs = _quick_specs(trials=2)
    run_study(specs, tmp_path, progress=False)
    bad = ResultStore(tmp_path).path(specs[0])
    bad.write_text(bad.read_text()[:200])              # a disk that filled up mid-write, or a bad edit
    with pytest.warns(RuntimeWarning, match=bad.name):
        assert len(ResultStore(tmp_path).results()) == 1
    with pytest.warns(RuntimeWarning, match="moved it to"):
        summary = run_study(specs, tmp_path, progress=False)
    assert summary["ran"] == 1 and ResultStore(tmp_path).has(specs[0])
    assert list(tmp_path.glob(f"{bad.name}.corrupt-*"))                  # moved aside, not deleted
    # the command line names the file too, and does not fail
    out = subprocess.run([sys.executable, "-m", "enkode_lite", "table", "--results", str(tmp_path)], cwd=REPO,
                         capture_output=True, text=True)
    assert out.returncode == 0


def test_two_studies_in_one_folder_both_finish_and_lose_nothing(tmp_path):
    script = ("import sys; from enkode_lite.studies import run_study, table_specs\n"
              "s=[x for x in table_specs('quick', flows=['bickley'], models=['gp-rbf', 'mean'],"
              " strategies=['active']) if x.trial < 2]\n"
              "r=run_study(s, sys.argv[1], jobs=1, progress=False); print(r['ran'], r['by_others'])")
    procs = [subprocess.Popen([sys.executable, "-c", script, str(tmp_path)], cwd=REPO, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), outs
    ran = [tuple(map(int, o[0].split())) for o in outs]
    assert sum(r[0] for r in ran) == 4                                  # each trial computed exactly once
    assert len(ResultStore(tmp_path).results()) == 4 and not list(tmp_path.glob(".tmp-*"))


def test_clean_leaves_a_live_writers_temporary_file(tmp_path):
    from enkode_lite._io import host_tag

    live = tmp_path / f".tmp-x.json.{host_tag()}.{os.getpid()}.abc.part"
    live.write_text("being written")
    assert ResultStore(tmp_path).clean() == 0 and live.exists()


def test_tables_render_with_intervals_and_keep_configurations_apart(tmp_path):
    specs = _quick_specs(models=("gp-rbf", "gp-rbf-noopt"), strategies=("active", "uniform"), trials=2)
    run_study(specs, tmp_path, progress=False)
    res = ResultStore(tmp_path).results()
    text = format_table(res, "active")
    assert "Table I" in text and "GP-rbf w/o opt" in text and "GP-rbf" in text and "[" in text
    assert "Table II" in format_table(res, "uniform")
    rows = compare_with_paper(res)
    assert rows and all(r["difference"] == pytest.approx(r["ours"] - r["paper"], abs=1e-3) for r in rows)
    assert all(r["lo"] <= r["ours"] <= r["hi"] for r in rows)
    # a second configuration of one model in the same folder: its own row, and a warning
    other = [TrialSpec.from_dict({**s.to_dict(), "model_params": {"max_iters": 5}}) for s in specs
             if s.model == "gp-rbf" and s.strategy == "active"]
    run_study(other, tmp_path, progress=False)
    with pytest.warns(RuntimeWarning, match="2 configurations of gp-rbf"):
        text = format_table(ResultStore(tmp_path).results(), "active")
    assert "max_iters=5" in text


def test_paired_comparisons_over_the_same_seeds(tmp_path):
    specs = _quick_specs(models=("gp-rbf", "gp-m32"), strategies=("active", "uniform"), trials=3)
    run_study(specs, tmp_path, progress=False)
    text = format_paired(ResultStore(tmp_path).results(), N=9)
    assert "GP-m32 active vs uniform" in text and "/2 |" in text


def test_sensitivity_table(tmp_path):
    specs = [s for s in sensitivity_specs("quick", flow="bickley", sweeps=["n_features"], values={"n_features": (4,)})
             if s.trial == 0]
    specs = [TrialSpec.from_dict({**s.to_dict(), "strategy_params": {"n": 3, "n_steps": 20}}) for s in specs]
    run_study(specs, tmp_path, progress=False)
    assert "n_features" in format_sensitivity(ResultStore(tmp_path).results())


@pytest.mark.slow
def test_dask_backend_on_a_local_cluster(tmp_path):
    from dask.distributed import LocalCluster

    specs = _quick_specs(trials=2)
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None,
                      processes=True) as cluster:
        summary = run_study(specs, tmp_path / "dask", jobs=2, backend="dask", scheduler=cluster.scheduler_address,
                            progress=False)
    assert summary["ran"] == len(specs)
    run_study(specs, tmp_path / "seq", backend="sequential", progress=False)
    a, b = _by_key(tmp_path / "dask"), _by_key(tmp_path / "seq")
    assert sorted(a) == sorted(b)
    for k in a:
        assert a[k]["cs"] == b[k]["cs"] and a[k]["X0"] == b[k]["X0"]


def test_an_unreachable_scheduler_is_a_clear_error_at_once(tmp_path):
    t0 = time.perf_counter()
    with pytest.raises(ConnectionError, match="no dask scheduler answered"):
        run_study(_quick_specs(), tmp_path, backend="dask", scheduler="tcp://127.0.0.1:9", progress=False)
    assert time.perf_counter() - t0 < 25


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "enkode_lite", *args], cwd=REPO, capture_output=True, text=True,
                          timeout=120)


def test_cli_help_and_errors(tmp_path):
    out = _cli("--help")
    assert out.returncode == 0 and "study" in out.stdout and "resumes" in out.stdout
    bad = _cli("table", "--results", str(tmp_path / "nope"))
    assert bad.returncode == 2 and "run `python -m enkode_lite study" in bad.stderr


def test_cli_refuses_bad_studies_before_any_work(tmp_path):
    afile = tmp_path / "file"
    afile.write_text("x")
    for args, msg in ((["--jobs", "0"], "--jobs must be >= 1"), (["--results", str(afile)], "is a file"),
                      (["--models", "enkode", "svm"], "unknown model"), (["--trials", "0"], "--trials")):
        out = _cli("study", "--preset", "quick", "--flows", "bickley", "--no-progress", *args)
        assert out.returncode == 2 and msg in out.stderr and "Traceback" not in out.stderr, (args, out.stderr)
    assert not list(tmp_path.glob("results*"))


def test_table_into_a_closed_pipe_is_quiet(tmp_path):
    run_study(_quick_specs(trials=2), tmp_path, progress=False)
    p = subprocess.run(f"{sys.executable} -m enkode_lite table --results {tmp_path} | head -n 1", shell=True,
                       cwd=REPO, capture_output=True, text=True)
    assert p.returncode == 0 and "Traceback" not in p.stderr and "BrokenPipe" not in p.stderr


def test_a_folder_that_is_a_file_is_refused():
    with pytest.raises(StoreError, match="is a file"):
        ResultStore(__file__)


COMMITTED = REPO / "results" / "paper"


def _committed_sample(root):
    """Trial 0 of EnKode, active, Bickley, and one trial of every model: the one whose key sorts first, a
    sample nobody picked by hand (every flow, strategy and trial index can come up)."""
    results = sorted(ResultStore(root).results(), key=lambda r: r["key"])
    sample = {r["key"]: r for r in results if (r["spec"]["flow"], r["spec"]["model"], r["spec"]["strategy"],
                                               r["spec"]["trial"], r["spec"]["acquisition"]) ==
              ("bickley", "enkode", "active", 0, "")}
    for r in results:
        if r["spec"]["model"] not in {x["spec"]["model"] for x in sample.values()}:
            sample[r["key"]] = r
    return list(sample.values())


@pytest.mark.slow
@pytest.mark.parametrize("folder", ["paper", "paper/sensitivity", "paper-literal"])
def test_committed_paper_trials_are_what_the_code_produces(folder):
    """Regenerate a sample of the committed trials of the paper preset (default configuration, its Table III
    sweeps, the literal configuration) and compare: the same samples chosen, the same scores."""
    committed = COMMITTED.parent / folder
    if not committed.exists():
        pytest.fail(f"results/{folder}/ is missing: see results/paper/README.md for the command")
    sample = _committed_sample(committed)
    assert len(sample) >= (1 if folder == "paper/sensitivity" else 3)
    for ref in sample:
        again = run_spec(TrialSpec.from_dict(ref["spec"]))
        what = f"{ref['spec']['flow']} {ref['spec']['model']} {ref['spec']['strategy']} trial {ref['spec']['trial']}"
        assert again["X0"] == ref["X0"] and again["chosen"] == ref["chosen"], what    # the same samples chosen
        np.testing.assert_allclose(again["cs"], ref["cs"], atol=1e-5, err_msg=what)
        np.testing.assert_allclose(again["me"], ref["me"], atol=1e-5, err_msg=what)
        assert ref["provenance"]["git_commit"] and "study --preset paper" in ref["provenance"]["command"]
        if ref["flow"] == "bickley":
            assert ref["flow_params"]["frame"] == "co-moving"
        json.dumps(again)
