"""The Python module against the CLI's JSON for the same arguments, against
numpy.roots, against the paper's printed numbers, and on bad input."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import sailstab

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("SAILSTAB_BIN", str(ROOT / "target" / "release" / "sailstab"))


def cli(*args):
    out = subprocess.run([BIN, *args, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


@pytest.mark.parametrize(
    "kwargs,flags",
    [
        ({}, []),
        ({"preset": "fig3b"}, ["--preset", "fig3b"]),
        ({"model": "ma", "gamma": 0.2}, ["--model", "ma", "--gamma", "0.2"]),
        ({"model": "simple", "phi_ratio": 1.2}, ["--model", "simple", "--phi-ratio", "1.2"]),
        (
            {"design": str(ROOT / "data/designs/pendulum.toml"), "ell": 0.5},
            ["--design", str(ROOT / "data/designs/pendulum.toml"), "--set", "ell=0.5"],
        ),
    ],
)
def test_eig_equals_the_cli(kwargs, flags):
    ours = sailstab.eig(**kwargs)
    theirs = cli("eig", *flags)
    assert ours["model"] == theirs["model"]
    for k, v in theirs["params"].items():
        assert ours["params"][k] == v, k
    assert list(ours["equilibrium"]) == theirs["equilibrium"]["state"]
    assert ours["jacobian"].tolist() == theirs["jacobian"]
    assert list(ours["char_poly"]) == theirs[theirs["eigenvalues_of"]]
    got = [(z.real, z.imag, r) for z, r in zip(ours["eigenvalues"], ours["radii"])]
    want = []
    for e in theirs["eigenvalues"]:
        want += [(e["re"], e["im"], e["radius"])] * e["multiplicity"]
    assert got == want
    assert ours["stability"] == theirs["stability"]
    rh = theirs["routh_hurwitz"]
    assert ours["routh_hurwitz"] == {k: rh[k] for k in ("rhp", "imag_axis", "lhp")}


def test_the_paper_numbers():
    p = sailstab.eig()["params"]
    assert abs(p["phi_min"] - 0.769) <= 5e-4
    assert abs(p["k_min"] - 3.45e-3) <= 5e-6


def test_roots_contain_numpy_roots():
    rng = np.random.default_rng(20261217)
    a = rng.standard_normal((500, 7))
    z, r, m, verdicts = sailstab.roots(a)
    assert z.shape == (500, 6) and r.shape == (500, 6) and m.shape == (500, 6)
    assert len(verdicts) == 500
    for row, zs, rs in zip(a, z, r):
        for w in np.roots(row):
            # Every numpy root in one of our discs (numpy's own error added).
            d = np.abs(zs - w) - rs
            assert d.min() <= 1e-9 * max(1.0, abs(w)), (row, w)
    one = sailstab.roots(a[0])
    assert np.array_equal(one[0], z[0]) and one[3] == verdicts[0]
    assert np.array_equal(one[1], r[0])


def test_roots_equal_the_cli():
    ours = sailstab.roots([1.0, 0.0, -2.0])
    theirs = cli("roots", "1", "0", "-2")
    assert ours[3] == theirs["stability"]
    assert sorted(ours[0].real) == sorted(e["re"] for e in theirs["roots"])


def test_simulate_equals_the_cli():
    init = {"x": 0.5, "theta": 0.35, "vx": 0.15, "vtheta": 0.15}
    ours = sailstab.simulate(init=init, t_end=200.0, samples=201, preset="fig4")
    flags = ["--preset", "fig4", "--t-end", "200", "--samples", "201"]
    for n, v in init.items():
        flags += ["--init", f"{n}={v}"]
    theirs = cli("simulate", *flags)
    assert ours["outcome"] == theirs["outcome"] == "completed"
    assert ours["steps"] == theirs["steps"]
    for n, (t, v) in ours["peaks"].items():
        assert theirs["peaks"][n] == {"t": t, "value": v}
        for k, x in ours["damping_time"][n].items():
            assert theirs["damping_time"][n][k] == x, (n, k)
    assert ours["W_gamma"][-1] == theirs["heat"]["W_gamma"]
    assert ours["states"]["x"][0] == 0.5 and len(ours["t"]) == 201


def test_bad_input_raises_value_error():
    with pytest.raises(ValueError, match="epsilon"):
        sailstab.eig(epsilon=1.5)
    with pytest.raises(ValueError, match="gammma"):
        sailstab.eig(gammma=0.1)
    with pytest.raises(ValueError, match="nope"):
        sailstab.eig(preset="nope")
    with pytest.raises(ValueError):
        sailstab.roots([])
    with pytest.raises(ValueError):
        sailstab.roots([[1.0, 2.0], [0.0, 1.0]])
    with pytest.raises(ValueError, match="init"):
        sailstab.simulate(init={"q": 1.0})
    with pytest.raises(ValueError):
        sailstab.simulate(rtol=-1.0)
    with pytest.raises(ValueError, match="no_such.toml"):
        sailstab.eig(design="no_such.toml")
    with pytest.raises(ValueError, match="kappa"):
        sailstab.eig(design=str(ROOT / "data/designs/pendulum.toml"), kappa=1.0)


def test_numerical_error_is_a_runtime_error():
    assert issubclass(sailstab.NumericalError, RuntimeError)
    with pytest.raises(sailstab.NumericalError):
        sailstab.simulate(init={"x": 0.5}, t_end=1000.0, max_steps=10, preset="fig4")


def test_the_help_shows_the_docstrings():
    assert "inclusion radii" in sailstab.roots.__doc__
    assert "DOP853" in sailstab.simulate.__doc__


def test_the_tutorial_runs(tmp_path, monkeypatch):
    """Every python block of docs/python.md, in order, in one namespace."""
    text = (ROOT / "docs" / "python.md").read_text()
    blocks = [b.split("```", 1)[0] for b in text.split("```python\n")[1:]]
    assert len(blocks) >= 4
    monkeypatch.chdir(tmp_path)
    scope = {}
    for b in blocks:
        exec(compile(b, "docs/python.md", "exec"), scope)
    assert (tmp_path / "fig3a.png").stat().st_size > 10_000


def test_table_equals_the_cli():
    ours = sailstab.table("gamma", 1e-4, 1.0, points=50, log=True, preset="fig3a")
    theirs = cli("table", "--preset", "fig3a", "--x", "gamma", "--x-from", "1e-4", "--x-to", "1",
                 "--x-points", "50", "--x-log")
    assert list(ours["values"]) == [p[0] for p in theirs["branches"][0]["points"]]
    for b in theirs["branches"]:
        z = ours["branches"][b["label"]]
        assert [[x.real, x.imag] for x in z] == [p[1:] for p in b["points"]]
    assert ours["spectral_abscissa"].max() < 0.0


def test_trace_locate_check_and_ensemble_equal_the_cli():
    sweep = ["--x", "gamma", "--x-from", "1e-4", "--x-to", "1", "--x-points", "100", "--x-log"]
    assert sailstab.trace("gamma", 1e-4, 1.0, points=100, log=True, preset="fig3b") == cli(
        "trace", "--preset", "fig3b", *sweep)
    assert sailstab.locate_ep(preset="fig3b") == cli("locate", "ep", "--preset", "fig3b")
    c = sailstab.locate_coalescence(preset="fig3b", near_k_ratio=4.69)
    assert c == cli("locate", "coalescence", "--preset", "fig3b", "--near-k-ratio", "4.69")
    assert abs(c["k_ratio"] - 4.6869) <= 5e-5          # Fig. 3's printed k/k_min
    assert sailstab.check(samples=3) == cli("check", "--samples", "3")
    e = sailstab.ensemble(vary=["gamma"], values=2, ic_points=2, t_end=300.0)
    assert e == cli("ensemble", "--vary", "gamma", "--values", "2", "--ic-points", "2",
                    "--t-end", "300")
    with pytest.raises(ValueError, match="inverted"):
        sailstab.ensemble(vary=["gamma"], ranges={"gamma": (0.1, 0.01)})


def test_ctrl_c_interrupts_a_long_call():
    """SIGINT during the paper's full ensemble (minutes of work) raises
    KeyboardInterrupt within a second, and the process ends."""
    import signal
    import sys
    import time

    code = (
        "import sailstab\n"
        "try:\n"
        "    sailstab.ensemble()\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    time.sleep(1.5)
    start = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=30)
    assert "interrupted" in out
    assert time.perf_counter() - start < 5.0
