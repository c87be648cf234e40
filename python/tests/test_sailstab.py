"""The Python module against the CLI's JSON for the same request (the same
keys, the same values), against numpy.roots, against the paper's printed
numbers, and on bad input (the CLI's rules and messages, Python's
exception types)."""

import contextlib
import io
import json
import os
import pathlib
import re
import subprocess
import sys
import warnings

import numpy as np
import pytest

import sailstab

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("SAILSTAB_BIN", str(ROOT / "target" / "release" / "sailstab"))
PENDULUM = ROOT / "data" / "designs" / "pendulum.toml"


def need_cli():
    """Skips a test that compares with the CLI when it is not built."""
    if not pathlib.Path(BIN).is_file():
        pytest.skip(f"no sailstab CLI at {BIN}: `cargo build --release` first, or set SAILSTAB_BIN")


def cli(*args):
    need_cli()
    out = subprocess.run([BIN, *args, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def cli_refusal(*args):
    """The CLI's one-line message for a refused request (exit status 2)."""
    need_cli()
    out = subprocess.run([BIN, *args], capture_output=True, text=True)
    assert out.returncode == 2, out
    return out.stderr.strip().removeprefix("sailstab: ")


def plain(x):
    """A result as JSON would hold it: arrays as lists, complex numbers as
    {"re", "im"}."""
    if isinstance(x, dict):
        return {k: plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return plain(x.tolist())
    if isinstance(x, (complex, np.complexfloating)):
        return {"im": float(x.imag), "re": float(x.real)}
    if isinstance(x, np.generic):
        return x.item()
    return x


SWEEP = ["--x", "gamma", "--x-from", "1e-4", "--x-to", "1", "--x-points", "60", "--x-log"]

# Each function with a request, and the CLI's flags for the same request.
SAME = [
    ("eig", lambda: sailstab.eig(preset="fig3b"), ["eig", "--preset", "fig3b"]),
    ("eig design", lambda: sailstab.eig(design=PENDULUM, ell=0.5),
     ["eig", "--design", str(PENDULUM), "--set", "ell=0.5"]),
    ("table", lambda: sailstab.table("gamma", 1e-4, 1.0, points=60, log=True, preset="fig3a"),
     ["table", "--preset", "fig3a", *SWEEP]),
    ("trace", lambda: sailstab.trace("gamma", 1e-4, 1.0, points=60, log=True, preset="fig3b"),
     ["trace", "--preset", "fig3b", *SWEEP]),
    ("map", lambda: sailstab.map("phi_ratio", 0.9, 1.3, "k_ratio", 0.5, 5.0, x_points=5, y_points=4),
     ["map", "--x", "phi_ratio", "--x-from", "0.9", "--x-to", "1.3", "--x-points", "5",
      "--y", "k_ratio", "--y-from", "0.5", "--y-to", "5", "--y-points", "4"]),
    ("locate_ep", lambda: sailstab.locate_ep(preset="fig3b"), ["locate", "ep", "--preset", "fig3b"]),
    ("locate_ep_curve", lambda: sailstab.locate_ep_curve(x_from=5.0, x_to=40.0, points=4),
     ["locate", "ep-curve", "--x-from", "5", "--x-to", "40", "--x-points", "4"]),
    ("locate_coalescence", lambda: sailstab.locate_coalescence(preset="fig3b", near_k_ratio=4.69),
     ["locate", "coalescence", "--preset", "fig3b", "--near-k-ratio", "4.69"]),
    ("check", lambda: sailstab.check(samples=3), ["check", "--samples", "3"]),
    ("design_check", lambda: sailstab.design_check(PENDULUM, ell=0.4),
     ["design", "check", str(PENDULUM), "--set", "ell=0.4"]),
    ("simulate", lambda: sailstab.simulate(init={"x": 0.5, "theta": 0.35}, t_end=200.0,
                                           samples=2001, preset="fig4"),
     ["simulate", "--preset", "fig4", "--init", "x=0.5", "--init", "theta=0.35", "--t-end", "200",
      "--samples", "2001"]),
    ("ensemble", lambda: sailstab.ensemble(vary="gamma", values=2, ic_points=2, t_end=300.0),
     ["ensemble", "--vary", "gamma", "--values", "2", "--ic-points", "2", "--t-end", "300"]),
    ("optimize", lambda: sailstab.optimize(vary={"k_ratio": (1.01, 40, "log"),
                                                 "gamma": (1e-3, 1, "log")}, preset="fig3b"),
     ["optimize", "--preset", "fig3b", "--vary", "k_ratio=1.01:40:log",
      "--vary", "gamma=1e-3:1:log"]),
]


@pytest.mark.parametrize("name,ours,flags", SAME, ids=[s[0] for s in SAME])
def test_every_key_of_the_cli_json(name, ours, flags):
    """The result has every key the CLI's --json has, for the same request."""
    mine, theirs = ours(), cli(*flags)
    missing = set(theirs) - set(mine)
    assert not missing, f"{name}: keys of --json missing: {missing}"


WHOLE = [s for s in SAME if s[0] in
         ("trace", "locate_ep", "locate_ep_curve", "locate_coalescence", "check", "design_check")]


@pytest.mark.parametrize("name,ours,flags", WHOLE, ids=[s[0] for s in WHOLE])
def test_documents_equal_the_cli_json(name, ours, flags):
    """Converted straight from the same document: equal to the CLI's JSON,
    value for value (complex numbers as complex128)."""
    assert plain(ours()) == cli(*flags)


def test_eig_values_equal_the_cli():
    for kwargs, flags in [
        ({}, []),
        ({"model": "ma", "gamma": 0.2}, ["--model", "ma", "--gamma", "0.2"]),
        ({"model": "simple", "phi_ratio": 1.2}, ["--model", "simple", "--phi-ratio", "1.2"]),
        ({"design": str(PENDULUM), "ell": 0.5}, ["--design", str(PENDULUM), "--set", "ell=0.5"]),
    ]:
        ours, theirs = sailstab.eig(**kwargs), cli("eig", *flags)
        assert ours["params"] == theirs["params"]
        assert ours["equilibrium"]["state"].tolist() == theirs["equilibrium"]["state"]
        assert ours["jacobian"].tolist() == theirs["jacobian"]
        assert ours[theirs["eigenvalues_of"]].tolist() == theirs[theirs["eigenvalues_of"]]
        got = [(z.real, z.imag, r) for z, r in zip(ours["eigenvalues"], ours["radii"])]
        want = []
        for e in theirs["eigenvalues"]:
            want += [(e["re"], e["im"], e["radius"])] * e["multiplicity"]
        assert got == want
        for k in ("stability", "verdict_basis", "routh_hurwitz", "spectral_abscissa",
                  "routes_max_rel_diff", "trivial_zero_roots"):
            assert ours[k] == theirs[k], k
        assert ours["coefficient_errors"].tolist() == theirs["coefficient_errors"]
        assert ours["eigenvalues"].dtype == np.complex128


def test_a_root_on_the_axis_of_a_damped_design_is_undecided():
    # cross-mass.toml: its x-theta mode meets no damper, the rounding of the
    # coefficients cannot place it (docs/designs.md).
    doc = sailstab.eig(design=str(ROOT / "data" / "designs" / "cross-mass.toml"))
    assert doc["stability"] == "undecided"
    assert "imaginary axis" in doc["verdict_note"]
    assert doc["coefficient_errors"].shape == doc["char_poly"].shape
    assert "verdict_note" not in sailstab.eig()


def test_the_paper_numbers():
    p = sailstab.eig()["params"]
    assert abs(p["phi_min"] - 0.769) <= 5e-4
    assert abs(p["k_min"] - 3.45e-3) <= 5e-6


def test_roots_contain_numpy_roots():
    rng = np.random.default_rng(20261217)
    a = rng.standard_normal((500, 7))
    doc = sailstab.roots(a)
    z, r, m, verdicts = doc["roots"], doc["radii"], doc["multiplicities"], doc["stability"]
    assert z.shape == (500, 6) and r.shape == (500, 6) and m.shape == (500, 6)
    assert isinstance(verdicts, np.ndarray) and verdicts.shape == (500,)
    for row, zs, rs in zip(a, z, r):
        for w in np.roots(row):
            # Every numpy root in one of our discs (numpy's own error added).
            d = np.abs(zs - w) - rs
            assert d.min() <= 1e-9 * max(1.0, abs(w)), (row, w)
    one = sailstab.roots(a[0])
    assert np.array_equal(one["roots"], z[0]) and one["stability"] == verdicts[0]
    assert np.array_equal(one["radii"], r[0])
    # The batch's every other key, row by row, is the single call's.
    assert doc["verdict_basis"][0] == one["verdict_basis"]
    assert doc["spectral_abscissa"]["value"][0] == one["spectral_abscissa"]["value"]
    assert doc["routh_hurwitz"]["rhp"][0] == one["routh_hurwitz"]["rhp"]
    assert list(doc["routh_hurwitz"]["hurwitz"][0]) == list(one["routh_hurwitz"]["hurwitz"])


def test_roots_equal_the_cli():
    """The CLI's document, every key (less its line number), the roots as
    a complex128 array beside their radii and multiplicities."""
    ours = sailstab.roots([1.0, 0.0, -2.0])
    theirs = cli("roots", "1", "0", "-2")
    for key in ("degree", "stability", "verdict_basis", "routh_hurwitz", "spectral_abscissa"):
        assert plain(ours[key]) == theirs[key], key
    assert sorted(ours["roots"].real) == sorted(e["re"] for e in theirs["roots"])
    assert ours["roots"].dtype == np.complex128
    assert "line" not in ours


def test_a_column_of_coefficients_is_not_a_batch_of_constants():
    """(x − 1)(x − 2) as a column (a DataFrame's df[["c"]]) is refused, not
    read as three constant polynomials each "asymptotically_stable"."""
    with pytest.raises(ValueError, match=r"shape \(3, 1\)"):
        sailstab.roots(np.array([[1.0], [-3.0], [2.0]]))
    assert sailstab.roots(np.array([1.0, -3.0, 2.0]))["stability"] == "unstable"


def test_simulate_equals_the_cli():
    init = {"x": 0.5, "theta": 0.35, "vx": 0.15, "vtheta": 0.15}
    with pytest.warns(UserWarning, match="samples per period"):
        ours = sailstab.simulate(init=init, t_end=200.0, samples=201, preset="fig4")
    flags = ["--preset", "fig4", "--t-end", "200", "--samples", "201"]
    for n, v in init.items():
        flags += ["--init", f"{n}={v}"]
    theirs = cli("simulate", *flags)
    for k in theirs:
        assert plain(ours[k]) == theirs[k], k
    assert ours["W_gamma"][-1] == theirs["heat"]["W_gamma"]
    assert ours["states"]["x"][0] == 0.5 and len(ours["t"]) == 201


def test_simulate_warns_when_its_arrays_alias_the_fastest_mode():
    with pytest.warns(UserWarning, match="samples="):
        d = sailstab.simulate(init={"x": 0.5}, t_end=100.0, samples=50, preset="fig4")
    assert d["sampling"]["per_period"] < 10
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        d = sailstab.simulate(init={"x": 0.5}, t_end=100.0, preset="fig4")
    assert d["sampling"]["per_period"] >= 10


def test_table_equals_the_cli_and_makes_a_dataframe():
    ours = sailstab.table("gamma", 1e-4, 1.0, points=50, log=True, preset="fig3a")
    theirs = cli("table", "--preset", "fig3a", "--x", "gamma", "--x-from", "1e-4", "--x-to", "1",
                 "--x-points", "50", "--x-log")
    assert ours["values"].tolist() == theirs["values"]
    assert ours["branches"].shape == (50, 6) and ours["branches"].dtype == np.complex128
    for b, branch in enumerate(theirs["branches"]):
        assert ours["labels"][b] == branch["label"]
        z = ours["branches"][:, b]
        assert [[x.real, x.imag] for x in z] == [p[1:] for p in branch["points"]]
    assert ours["spectral_abscissa"].tolist() == [s[1] for s in theirs["spectral_abscissa"]]
    assert ours["spacing"] == theirs["spacing"] == "log"
    pd = pytest.importorskip("pandas")
    frame = pd.DataFrame(ours["branches"], index=ours["values"], columns=ours["labels"])
    assert frame.shape == (50, 6)


def test_ensemble_equals_the_cli_with_arrays():
    e = sailstab.ensemble(vary="gamma", values=2, ic_points=2, t_end=300.0)
    theirs = cli("ensemble", "--vary", "gamma", "--values", "2", "--ic-points", "2",
                 "--t-end", "300")
    for k in theirs:
        assert plain(e[k]) == theirs[k], k
    st = e["statistics"]
    assert st["value"].tolist() == [g["value"] for g in theirs["groups"]]
    p50 = [g["stats"]["dt_x"]["p50"] for g in theirs["groups"]]
    assert [None if np.isnan(v) else v for v in st["dt_x"]["p50"]] == p50


def test_the_cli_s_conflicts_are_refused_with_its_message():
    cases = [
        (dict(phi=0.8, phi_ratio=1.1), ["eig", "--phi", "0.8", "--phi-ratio", "1.1"]),
        (dict(k=0.004, k_ratio=2.0), ["eig", "--k", "0.004", "--k-ratio", "2"]),
        (dict(model="simple", design=str(PENDULUM)),
         ["eig", "--model", "simple", "--design", str(PENDULUM)]),
        (dict(model="ma", preset="fig3a"), ["eig", "--model", "ma", "--preset", "fig3a"]),
    ]
    for kwargs, flags in cases:
        with pytest.raises(ValueError) as e:
            sailstab.eig(**kwargs)
        # The same message, each flag spelled as its keyword argument.
        python = re.sub(r"--([a-z][a-z0-9-]*)", lambda m: m[1].replace("-", "_"),
                        cli_refusal(*flags))
        assert str(e.value) == python, kwargs


def test_messages_name_the_keyword_arguments_not_the_flags():
    cases = [
        (lambda: sailstab.ensemble(ic_points=1), "ic_points=1: at least 2",
         ["ensemble", "--ic-points", "1"], "--ic-points 1: at least 2"),
        (lambda: sailstab.ensemble(ic_max=-1.0), "ic_max=-1 must be finite",
         ["ensemble", "--ic-max", "-1"], "--ic-max -1 must be finite"),
        (lambda: sailstab.ensemble(vary="gamma", gamma=0.2),
         "gamma conflicts with vary='gamma'",
         ["ensemble", "--vary", "gamma", "--gamma", "0.2"], "--gamma conflicts with --vary gamma"),
        (lambda: sailstab.ensemble(vary="k", ranges={"gamma": (0.1, 0.2)}),
         "ranges['gamma']: 'gamma' is not among vary",
         ["ensemble", "--vary", "k", "--range", "gamma=0.1:0.2"],
         "--range gamma=0.1:0.2: 'gamma' is not among --vary"),
        (lambda: sailstab.table("gamma", 0.0, 1.0, points=1),
         "points=1 is one point, but start=0 stop=1 is a range",
         ["table", "--x", "gamma", "--x-from", "0", "--x-to", "1", "--x-points", "1"],
         "--x-points 1 is one point, but --x-from 0 --x-to 1 is a range"),
        (lambda: sailstab.simulate(t_end=0.0), "t_end=0 must be finite",
         ["simulate", "--t-end", "0"], "--t-end 0 must be finite"),
        (lambda: sailstab.optimize(vary={"gamma": (1.0, 0.1)}), "vary['gamma']: LO must be below HI",
         ["optimize", "--vary", "gamma=1:0.1"], "--vary gamma=1:0.1: LO must be below HI"),
        (lambda: sailstab.locate_coalescence(near_k=1.0, near_k_ratio=2.0),
         "near_k conflicts with near_k_ratio",
         ["locate", "coalescence", "--near-k", "1", "--near-k-ratio", "2"],
         "--near-k conflicts with --near-k-ratio"),
        (lambda: sailstab.eig(design=str(PENDULUM), design_route="reference", model="mm"),
         "design conflicts with model", ["eig", "--design", str(PENDULUM), "--model", "mm"],
         "--design conflicts with --model"),
    ]
    for call, python, flags, cli in cases:
        with pytest.raises(ValueError) as e:
            call()
        assert python in str(e.value), (str(e.value), python)
        assert "--" not in str(e.value), str(e.value)
        assert cli in cli_refusal(*flags), (cli_refusal(*flags), cli)


def test_unknown_keywords_and_wrong_types_are_type_errors():
    with pytest.raises(TypeError, match="unexpected keyword argument 't_eval'"):
        sailstab.simulate(t_eval=[0, 1, 2])
    with pytest.raises(TypeError, match="unexpected keyword argument 'num'"):
        sailstab.table("gamma", 1e-3, 1.0, num=5)
    with pytest.raises(TypeError, match="gammma"):
        sailstab.eig(gammma=0.1)
    with pytest.raises(TypeError, match="kappa"):
        sailstab.eig(design=str(PENDULUM), kappa=1.0)
    with pytest.raises(TypeError, match="gamma: expected a number"):
        sailstab.eig(gamma="0.1")
    with pytest.raises(TypeError, match="design"):
        sailstab.eig(design=3)


def test_sizes_are_whole_numbers_named_in_the_error():
    for f, kw in [
        (lambda **k: sailstab.table("gamma", 1e-3, 1.0, **k), "points"),
        (lambda **k: sailstab.simulate(**k), "samples"),
        (lambda **k: sailstab.check(**k), "samples"),
        (lambda **k: sailstab.ensemble(vary="gamma", **k), "values"),
        (lambda **k: sailstab.ensemble(vary="gamma", **k), "ic_points"),
    ]:
        for bad in (-5, 2.5, True):
            with pytest.raises(ValueError, match=kw):
                f(**{kw: bad})


def test_counts_are_checked_before_anything_is_allocated():
    for call in (lambda: sailstab.table("gamma", 1e-4, 1.0, points=10**12),
                 lambda: sailstab.ensemble(values=10**12, vary=["gamma"], ic_points=2),
                 lambda: sailstab.ensemble(ic_points=10**7, vary=["gamma"], values=1),
                 lambda: sailstab.simulate(samples=10**12)):
        with pytest.raises(ValueError, match="GB"):
            call()


def test_ranges_and_vary_as_documented():
    with pytest.raises(ValueError, match="log"):
        sailstab.ensemble(vary=["gamma"], values=3, ranges={"gamma": (1e-3, 1.0, "lg")})
    with pytest.raises(ValueError, match="from, to"):
        sailstab.ensemble(vary=["gamma"], values=3, ranges={"gamma": (1.0, 2.0, "log", 4)})
    with pytest.raises(ValueError, match="inverted"):
        sailstab.ensemble(vary=["gamma"], ranges={"gamma": (0.1, 0.01)})
    with pytest.raises(ValueError, match="conflicts with vary='gamma'"):
        sailstab.ensemble(vary=["gamma"], values=2, ic_points=2, gamma=0.05)


def test_optimize_equals_the_cli():
    """The same optimum as the CLI's, every start's end included; the
    eigenvalues as complex128, the active modes too."""
    mine = sailstab.optimize(vary={"gamma": (1e-3, 1.0, "log")}, k_ratio=3.0, starts=5)
    theirs = cli("optimize", "--k-ratio", "3", "--vary", "gamma=1e-3:1:log", "--starts", "5")
    for key in ("optimum", "starts", "scan", "event", "verdict", "termination", "evaluations",
                "vary", "params"):
        assert plain(mine[key]) == theirs[key], key
    assert mine["eigenvalues"].dtype == np.complex128
    assert [plain(z) for z in mine["active_modes"]] == theirs["active_modes"]
    assert isinstance(mine["active_modes"][0], np.complex128)
    with pytest.raises(ValueError) as e:
        sailstab.optimize(vary={"gamma": (0.1, 1.0)}, gamma=0.2)
    assert str(e.value) == (
        "gamma conflicts with vary['gamma']: the varied parameter takes the search's values")
    assert cli_refusal("optimize", "--vary", "gamma=0.1:1", "--gamma", "0.2") == (
        "--gamma conflicts with --vary gamma=0.1:1: the varied parameter takes the search's values")
    with pytest.raises(ValueError, match="log"):
        sailstab.optimize(vary={"gamma": (1e-3, 1.0, "lg")})
    with pytest.raises(ValueError, match="starts"):
        sailstab.optimize(vary={"gamma": (1e-3, 1.0)}, starts=0)
    with pytest.raises(TypeError, match="vary"):
        sailstab.optimize(vary="gamma")
    with pytest.raises(TypeError, match="unexpected keyword argument 'start'"):
        sailstab.optimize(vary={"gamma": (1e-3, 1.0)}, start=3)
    with pytest.raises(ValueError, match="objective"):
        sailstab.optimize(vary={"gamma": (1e-3, 1.0)}, objective="damping")


def test_paths_may_be_path_like():
    a = sailstab.eig(design=PENDULUM)
    b = sailstab.eig(design=str(PENDULUM))
    assert a["params"] == b["params"]
    assert sailstab.design_check(PENDULUM)["name"] == "pendulum"


def test_a_design_edited_between_calls_is_read_anew(tmp_path):
    f = tmp_path / "p.toml"
    text = PENDULUM.read_text()
    f.write_text(text)
    before = sailstab.eig(design=f)["params"]["ell"]
    f.write_text(text.replace(f"default = {before}", "default = 0.37", 1))
    assert "0.37" in f.read_text()
    assert sailstab.eig(design=f)["params"]["ell"] == 0.37


def test_the_design_route_is_chosen_by_keyword():
    fast = sailstab.eig(design=PENDULUM)
    slow = sailstab.eig(design=PENDULUM, design_route="reference")
    np.testing.assert_allclose(slow["char_poly"], fast["char_poly"], rtol=1e-12)
    with pytest.raises(ValueError, match="compiled or reference"):
        sailstab.eig(design=PENDULUM, design_route="fast")
    with pytest.raises(ValueError, match="design files"):
        sailstab.eig(design_route="reference")


def test_a_design_on_response_tables_works_like_any_other(tmp_path):
    designs = ROOT / "data" / "designs"
    table = sailstab.eig(design=designs / "grating-table.toml")
    twin = sailstab.eig(design=designs / "grating.toml")
    np.testing.assert_allclose(table["char_poly"], twin["char_poly"], rtol=1e-5)
    check = sailstab.design_check(designs / "grating-table.toml")
    assert [t["file"] for t in check["tables"]] == ["tables/grating.csv"]
    assert [r["mirror"] for r in check["tables"][0]["reads"]] == [1, 2]
    run = sailstab.simulate(
        design=designs / "grating-table.toml", init={"theta": 0.05}, t_end=50
    )
    assert run["outcome"] == "completed"
    # A table that is not there, or malformed: ValueError naming it.
    (tmp_path / "tables").mkdir()
    f = tmp_path / "g.toml"
    f.write_text((designs / "grating-table.toml").read_text())
    with pytest.raises(ValueError, match="tables/grating.csv"):
        sailstab.eig(design=f)
    (tmp_path / "tables" / "grating.csv").write_text("angle,fx,fy\n0,0,1\n")
    with pytest.raises(ValueError, match="at least 4 angles"):
        sailstab.eig(design=f)


def test_a_point_that_cannot_be_computed_does_not_lose_the_sweep():
    t = sailstab.table("ell", -0.2, 0.2, points=5, design=PENDULUM)
    assert [f["index"] for f in t["failed"]] == [2]
    assert "singular" in t["failed"][0]["reason"]
    assert np.isnan(t["branches"][2]).all() and np.isfinite(t["branches"][3]).all()
    assert np.isnan(t["spectral_abscissa"][2])
    m = sailstab.map("ell", -1, 1, "phi", 0.9, 1.1, x_points=5, y_points=2, design=PENDULUM)
    assert [(f["x_index"], f["y_index"]) for f in m["failed"]] == [(2, 0), (2, 1)]
    assert np.isnan(m["spectral_abscissa"][:, 2]).all()
    # A failed cell has no counts; the others have them unless counts=False.
    assert np.isnan(m["unstable_roots"][:, 2]).all() and np.isnan(m["axis_roots"][:, 2]).all()
    assert np.isfinite(m["unstable_roots"][:, 3]).all()
    q = sailstab.map("ell", -1, 1, "phi", 0.9, 1.1, x_points=5, y_points=2, design=PENDULUM, counts=False)
    assert np.isnan(q["unstable_roots"]).all() and np.isnan(q["axis_roots"]).all()
    assert np.array_equal(q["spectral_abscissa"], m["spectral_abscissa"], equal_nan=True)
    with pytest.raises(sailstab.NumericalError, match="no point could be computed"):
        sailstab.table("ell", 0, 0, points=1, design=PENDULUM)


def test_the_cli_s_absence_skips_with_a_reason(monkeypatch):
    monkeypatch.setattr(sys.modules[__name__], "BIN", "/nonexistent/sailstab")
    with pytest.raises(pytest.skip.Exception, match="cargo build --release"):
        cli("eig")


def test_complex_coefficients_are_refused():
    with pytest.raises(TypeError, match="complex"):
        sailstab.roots(np.array([1, 1j, 2]))
    with pytest.raises(TypeError, match="complex"):
        sailstab.roots([1.0, 2.0 + 0j])
    assert sailstab.roots(np.array([1.0, 0.0, -2.0]))["stability"] == "unstable"


def test_bad_input_raises_value_error():
    with pytest.raises(ValueError, match="epsilon"):
        sailstab.eig(epsilon=1.5)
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


def test_numerical_error_is_a_runtime_error():
    assert issubclass(sailstab.NumericalError, RuntimeError)
    # A sweep where no point can be computed (ℓ = 0: a singular mass
    # matrix); reaching max_steps is a partial run, not an error.
    with pytest.raises(sailstab.NumericalError):
        sailstab.table("ell", 0, 0, points=1, design=PENDULUM)


def test_the_module_says_its_version_and_names():
    assert sailstab.__version__ == "0.1.0"
    for name in sailstab.__all__:
        assert hasattr(sailstab, name), name


def test_the_help_shows_the_docstrings():
    assert "inclusion radii" in sailstab.roots.__doc__
    assert "DOP853" in sailstab.simulate.__doc__
    for name in sailstab.__all__:
        f = getattr(sailstab, name)
        if callable(f) and name != "NumericalError":
            assert "Keys:" in f.__doc__ or name == "roots", name


def test_the_docstrings_defaults_are_the_requests():
    """The defaults a docstring states are the ones the request applies."""
    def doc(f):
        return " ".join(f.__doc__.split())

    s = sailstab.simulate(init={"x": 0.1}, t_end=1.0)
    assert "t_end 1000, rtol 1e-10, atol 1e-12, samples 10001, max_steps 1000000" in \
        doc(sailstab.simulate)
    st = s["settings"]
    assert (st["rtol"], st["atol"], st["samples"], st["max_steps"]) == (1e-10, 1e-12, 10001, 1000000)
    assert sailstab.simulate(init={"x": 0.1})["settings"]["t_end"] == 1000.0
    assert "(101 points by default)" in doc(sailstab.table)
    assert len(sailstab.table("gamma", 0.01, 0.1)["values"]) == 101
    assert "(12 samples, seed 20261213 by default)" in doc(sailstab.check)
    assert "Defaults: 16 starts per varied parameter, seed 1, tol 1e-10" in doc(sailstab.optimize)
    o = sailstab.optimize(vary={"gamma": (1e-3, 1.0, "log")})
    assert (len(o["starts"]), o["seed"], o["tol"]) == (16 + 1, 1, 1e-10)
    c, d = sailstab.check(), sailstab.check(samples=12, seed=20261213)
    assert [x["max_rel_diff"] for x in c["checks"]] == [x["max_rel_diff"] for x in d["checks"]]


def test_the_tutorial_runs(tmp_path, monkeypatch):
    """Every python block of docs/python.md, in order, in one namespace."""
    text = (ROOT / "docs" / "python.md").read_text()
    blocks = [b.split("```", 1)[0] for b in text.split("```python\n")[1:]]
    assert len(blocks) >= 4
    monkeypatch.chdir(tmp_path)
    scope = {}
    checked = 0
    for b in blocks:
        exec(compile(b, "docs/python.md", "exec"), scope)
        # A print whose comment is numbers shows what it prints (evaluated
        # again after its block).
        for ln in b.splitlines():
            code, _, said = ln.partition("#")
            if ln.startswith("print(") and re.fullmatch(r"[-+0-9.e ]+", said.strip()):
                out = io.StringIO()
                with contextlib.redirect_stdout(out):
                    exec(code, scope)
                got = out.getvalue().strip()
                assert got == said.strip(), f"docs/python.md says {said.strip()!r}, prints {got!r}"
                checked += 1
    assert checked >= 1
    assert (tmp_path / "fig3a.png").stat().st_size > 10_000


def _interrupted_after_a_second(call):
    """Runs `call` (Python source) as the first call of a fresh process,
    sends SIGINT 1 s after it began and returns the process's stdout and
    stderr and the seconds from the signal to its end. The process prints
    'interrupted' and the CPU seconds it spent in the second after the
    KeyboardInterrupt (work left running in the background would show
    there), or 'finished' if the call ended first."""
    import signal
    import time

    # Python's own SIGINT handler, even where the parent ignores SIGINT (a
    # job started in the background of a non-interactive shell inherits
    # SIG_IGN, and Python installs no handler then).
    code = (
        "import signal, resource, time\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "import sailstab\n"
        "print('calling', flush=True)\n"
        "try:\n"
        f"    {call}\n"
        "    print('finished', flush=True)\n"
        "except KeyboardInterrupt:\n"
        "    cpu = resource.getrusage(resource.RUSAGE_SELF).ru_utime\n"
        "    time.sleep(1.0)\n"
        "    later = resource.getrusage(resource.RUSAGE_SELF).ru_utime\n"
        "    print('interrupted', later - cpu, flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    # The signal is sent once the call has begun, however long the start-up
    # takes on a loaded machine.
    assert p.stdout.readline() == "calling\n"
    time.sleep(1.0)
    start = time.perf_counter()
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
        raise AssertionError(f"still running 30 s after SIGINT; stdout {out!r}, stderr {err!r}")
    return out, err, time.perf_counter() - start


def test_ctrl_c_interrupts_a_long_simulate_as_its_first_call():
    """SIGINT 1 s into one long trajectory (its integration alone would take
    some 10 s) raises KeyboardInterrupt at once, and the integration stops
    with it: the process's CPU time in the second after the interrupt is a
    fraction of that second."""
    out, err, took = _interrupted_after_a_second(
        "sailstab.simulate(init={'x': 0.1}, t_end=1e7, samples=11)")
    assert "interrupted" in out, err
    assert "PanicException" not in err, err
    assert took < 3.0
    assert float(out.split()[1]) < 0.3, out


# Each takes some 4 s or (much) more on two cores of this machine.
LONG_CALLS = {
    "table": "sailstab.table('k', 0.5, 2.0, points=10**6, model='ma')",
    "trace": "sailstab.trace('k', 0.5, 2.0, points=10**6, model='ma')",
    "map": "sailstab.map('phi', 0.8, 1.0, 'k', 0.004, 0.02, x_points=1500, y_points=1500, "
           f"design={str(ROOT / 'data' / 'designs' / 'mm.toml')!r})",
    "check": "sailstab.check(samples=10**6)",
    "optimize": "sailstab.optimize(vary={'gamma': (1e-3, 1.0, 'log'), "
                "'k_ratio': (1.01, 40.0, 'log')}, preset='fig3b', starts=100000)",
}


@pytest.mark.parametrize("name", sorted(LONG_CALLS))
def test_ctrl_c_stops_sweeps_maps_checks_and_searches(name):
    """KeyboardInterrupt within a fraction of a second, and the work stops
    with it (no CPU in the second after)."""
    out, err, took = _interrupted_after_a_second(LONG_CALLS[name])
    assert "interrupted" in out, (out, err)
    assert took < 3.0
    assert float(out.split()[1]) < 0.3, out


def test_max_steps_returns_the_partial_run_with_a_warning():
    with pytest.warns(RuntimeWarning, match="max_steps_reached"):
        r = sailstab.simulate(init={"x": 0.1}, t_end=1000.0, max_steps=10)
    assert r["outcome"] == "max_steps_reached"
    assert 0.0 < r["t_end"] < 1000.0
    assert r["steps"] == 10


def test_ctrl_c_interrupts_a_long_call():
    """SIGINT during the paper's full ensemble (minutes of work) raises
    KeyboardInterrupt within a second, and the process ends."""
    out, err, took = _interrupted_after_a_second("sailstab.ensemble()")
    assert "interrupted" in out, err
    assert took < 5.0


def _long_mm(tmp_path, pairs):
    """mm.toml with the left mirror's spring force lengthened by `pairs`
    terms `+xi-xi` (one left-deep sum)."""
    text = (ROOT / "data" / "designs" / "mm.toml").read_text()
    force = 'fx = "(k*xi + gamma*vxi)*cos(theta)'
    assert force in text
    path = tmp_path / f"long-{pairs}.toml"
    path.write_text(text.replace(force, force + "+xi-xi" * pairs, 1))
    return path


def test_long_designs_are_refused_or_work_on_the_worker_thread(tmp_path):
    # A 500 KB file (10^5 terms in one sum): ValueError with the limit.
    text = (ROOT / "data" / "designs" / "mm.toml").read_text()
    big = tmp_path / "big.toml"
    big.write_text(text.replace('fx = "', 'fx = "xi' + "+xi" * 170_000 + '"\nq = "', 1))
    assert big.stat().st_size > 500_000
    with pytest.raises(ValueError, match="at most 262144 are read"):
        sailstab.design_check(big)
    with pytest.raises(ValueError, match="at most 262144 are read"):
        sailstab.eig(design=big)
    # A formula over its own limit, then one just under it: the graph's
    # passes run on the worker thread's stack without recursion.
    with pytest.raises(ValueError, match="at most 65536 are allowed"):
        sailstab.design_check(_long_mm(tmp_path, 11_000))
    under = _long_mm(tmp_path, 10_900)
    assert sailstab.design_check(under)["eig"]["stability"] == "asymptotically_stable"
    run = sailstab.simulate(design=under, init={"x": 0.1}, t_end=20)
    assert run["outcome"] == "completed"
