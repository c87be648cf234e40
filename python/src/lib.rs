//! The Python module `sailstab` (PyO3, abi3 for CPython ≥ 3.9): the
//! library's sails, roots and dynamics with numpy arrays in and out, for
//! notebooks. Parameters are keyword arguments with the CLI's names and
//! defaults (`phi_ratio=1.05`, `gamma=0.01`, …) and its validation; bad
//! input raises `ValueError` with the CLI's message, a numerical failure
//! `sailstab.NumericalError` (a `RuntimeError`). Long calls release the
//! GIL and raise KeyboardInterrupt at Ctrl-C.

use num_complex::Complex64;
use numpy::{IntoPyArray, PyArray2, PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sailstab_model::any::{AnySail, CharPolyRoute, SailSpec};
use sailstab_model::error::{ModelError, ParamError};
use sailstab_poly::error::PolyError;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::{find_roots_batch, Kernel, RootParams, Roots};
use sailstab_poly::verdict::{classify, classify_all_with, Stability};
use sailstab_sim::dop853::Dop853Params;
use sailstab_sim::sail::{offsets_by_name, simulate as run_simulation, SimError};

pyo3::create_exception!(
    sailstab,
    NumericalError,
    PyRuntimeError,
    "A computation failed on valid input (no convergence, a non-finite value)."
);

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn numerical(e: impl std::fmt::Display) -> PyErr {
    NumericalError::new_err(e.to_string())
}

fn model_error(e: ModelError) -> PyErr {
    match e {
        ModelError::Param(_) | ModelError::State(_) | ModelError::EquilibriumOutside(_) => {
            value_error(e)
        }
        e => numerical(e),
    }
}

fn param_error(e: ParamError) -> PyErr {
    value_error(e)
}

fn poly_error(e: PolyError) -> PyErr {
    numerical(e)
}

/// The sail the keywords describe: a preset (if named) or the model's
/// defaults, then every parameter given, by name (as the CLI's flags).
fn sail_spec(
    model: Option<&str>,
    preset: Option<&str>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<SailSpec> {
    sailstab_cli::sail::spec(&sail_args(model, preset, params)?).map_err(cli_error)
}

fn sail(
    model: Option<&str>,
    preset: Option<&str>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<AnySail> {
    sail_spec(model, preset, params)?
        .resolve()
        .map_err(param_error)
}

fn params_dict<'py>(py: Python<'py>, s: &AnySail) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in s.values().0 {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// Roots expanded by multiplicity: values, radii and each one's cluster
/// multiplicity, in the root finder's order.
fn expanded(r: &Roots) -> (Vec<Complex64>, Vec<f64>, Vec<usize>) {
    let (mut z, mut rad, mut m) = (Vec::new(), Vec::new(), Vec::new());
    expand_into(r, &mut z, &mut rad, &mut m);
    (z, rad, m)
}

/// eig(model=None, preset=None, **params) -> dict
///
/// Linearise a sail about its equilibrium, as `sailstab eig` does: the
/// resolved parameters, the equilibrium, the exact (AD) Jacobian, the
/// characteristic polynomial's monic non-trivial factor (descending
/// powers), its eigenvalues with guaranteed inclusion radii, the stability
/// verdict and the Routh–Hurwitz counts.
///
/// Keys: model, params, state_names, equilibrium (ndarray), jacobian
/// (2-D ndarray), char_poly (ndarray), eigenvalues (complex ndarray),
/// radii, multiplicities, stability, routh_hurwitz {rhp, imag_axis, lhp},
/// spectral_abscissa, trivial_zero_roots.
#[pyfunction]
#[pyo3(signature = (model=None, preset=None, **params))]
fn eig<'py>(
    py: Python<'py>,
    model: Option<&str>,
    preset: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = sail(model, preset, params)?;
    let (lin, poly, roots, verdict) = py.detach(|| -> PyResult<_> {
        let lin = s.linearise().map_err(model_error)?;
        let analysed = s.char_poly(CharPolyRoute::Default).map_err(model_error)?;
        let poly = Poly::new(&analysed).map_err(poly_error)?;
        let roots = poly.roots().map_err(poly_error)?;
        let verdict = classify(&poly, &roots);
        Ok((lin, analysed, roots, verdict))
    })?;
    let d = PyDict::new(py);
    d.set_item("model", s.name())?;
    d.set_item("params", params_dict(py, &s)?)?;
    d.set_item("state_names", s.state_names())?;
    d.set_item(
        "equilibrium",
        lin.equilibrium.state.clone().into_pyarray(py),
    )?;
    d.set_item(
        "jacobian",
        PyArray2::from_vec2(py, &lin.jacobian).map_err(numerical)?,
    )?;
    d.set_item("char_poly", poly.into_pyarray(py))?;
    let (z, rad, m) = expanded(&roots);
    d.set_item("eigenvalues", z.into_pyarray(py))?;
    d.set_item("radii", rad.into_pyarray(py))?;
    d.set_item("multiplicities", m.into_pyarray(py))?;
    d.set_item("stability", verdict.stability.as_str())?;
    let rh = PyDict::new(py);
    rh.set_item("rhp", verdict.routh.counts.rhp)?;
    rh.set_item("imag_axis", verdict.routh.counts.imag_axis)?;
    rh.set_item("lhp", verdict.routh.counts.lhp)?;
    d.set_item("routh_hurwitz", rh)?;
    d.set_item("spectral_abscissa", roots.spectral_abscissa().0)?;
    d.set_item("trivial_zero_roots", lin.trivial_zero_roots)?;
    Ok(d)
}

/// roots(coeffs) -> (roots, radii, multiplicities, verdicts)
///
/// Roots of real polynomials (descending powers) with guaranteed
/// inclusion radii and the stability verdict, as `sailstab roots` gives
/// them. `coeffs` 1-D: one polynomial; the results are 1-D arrays of
/// length its degree (a cluster repeated by its multiplicity) and one
/// verdict string. 2-D: one polynomial per row, all of one degree, solved
/// in batches (the fast route); the results are 2-D arrays, one row each,
/// and a list of verdicts.
#[pyfunction]
fn roots<'py>(py: Python<'py>, coeffs: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    // A float64 array as it is; anything else through numpy.asarray.
    let arr = match coeffs.cast::<PyArrayDyn<f64>>() {
        Ok(a) => a.clone(),
        Err(_) => py
            .import("numpy")?
            .call_method1("asarray", (coeffs, "float64"))?
            .cast_into::<PyArrayDyn<f64>>()
            .map_err(|_| value_error("coeffs: expected an array of numbers"))?,
    };
    let ro = arr.readonly();
    let view = ro.as_array();
    let shape = view.shape().to_vec();
    match shape.len() {
        1 => {
            let c: Vec<f64> = view.iter().copied().collect();
            // The CLI's route (`sailstab roots`: the batched finder), so
            // that the values are the CLI's to the bit.
            let poly = Poly::from_vec(c).map_err(value_error)?;
            let one = std::slice::from_ref(&poly);
            let found = find_roots_batch(one, &RootParams::default())
                .pop()
                .ok_or_else(|| numerical("no result"))?
                .map_err(poly_error)?;
            let verdict = classify_all_with(one, std::slice::from_ref(&found), Kernel::Auto)
                .pop()
                .ok_or_else(|| numerical("no verdict"))?;
            let deg = poly.degree();
            let (mut z, mut rad, mut m) = (
                Vec::with_capacity(deg),
                Vec::with_capacity(deg),
                Vec::with_capacity(deg),
            );
            expand_into(&found, &mut z, &mut rad, &mut m);
            let t = (
                z.into_pyarray(py),
                rad.into_pyarray(py),
                m.into_pyarray(py),
                verdict.stability.as_str(),
            );
            Ok(t.into_pyobject(py)?.into_any())
        }
        2 => {
            let (n, width) = (shape[0], shape[1]);
            if n == 0 || width == 0 {
                return Err(value_error("coeffs: no coefficients"));
            }
            let polys = view
                .outer_iter()
                .enumerate()
                .map(|(i, r)| {
                    Poly::from_vec(r.iter().copied().collect())
                        .map_err(|e| value_error(format!("row {i}: {e}")))
                })
                .collect::<PyResult<Vec<Poly>>>()?;
            drop(ro);
            let degree = polys[0].degree();
            if let Some(i) = polys.iter().position(|p| p.degree() != degree) {
                return Err(value_error(format!(
                    "row {i}: degree {} where row 0 has {degree} (a leading zero?)",
                    polys[i].degree()
                )));
            }
            let (z, rad, m, stab) = py.detach(|| batch(&polys, degree))?;
            let [asym, marg, unst] = [
                pyo3::intern!(py, "asymptotically_stable"),
                pyo3::intern!(py, "marginally_stable"),
                pyo3::intern!(py, "unstable"),
            ];
            let names = pyo3::types::PyList::new(
                py,
                stab.iter().map(|s| match s.as_str() {
                    "asymptotically_stable" => asym,
                    "marginally_stable" => marg,
                    _ => unst,
                }),
            )?;
            let shape2 = [n, degree];
            let t = (
                z.into_pyarray(py).reshape(shape2)?,
                rad.into_pyarray(py).reshape(shape2)?,
                m.into_pyarray(py).reshape(shape2)?,
                names,
            );
            Ok(t.into_pyobject(py)?.into_any())
        }
        d => Err(value_error(format!(
            "coeffs: a 1-D or 2-D array, not {d}-D"
        ))),
    }
}

/// Roots expanded by multiplicity, appended to the outputs.
fn expand_into(r: &Roots, z: &mut Vec<Complex64>, rad: &mut Vec<f64>, m: &mut Vec<usize>) {
    for root in &r.roots {
        for _ in 0..root.multiplicity {
            z.push(root.value());
            rad.push(root.radius);
            m.push(root.multiplicity);
        }
    }
}

/// Rows of the batched route on the rayon pool, in chunks of a fixed size
/// (the same results whatever the thread count), with their verdicts.
#[allow(clippy::type_complexity)]
fn batch(
    polys: &[Poly],
    degree: usize,
) -> PyResult<(Vec<Complex64>, Vec<f64>, Vec<usize>, Vec<Stability>)> {
    use rayon::prelude::*;
    const CHUNK: usize = 4096;
    let parts = polys
        .par_chunks(CHUNK)
        .enumerate()
        .map(|(k, chunk)| -> PyResult<_> {
            let found = find_roots_batch(chunk, &RootParams::default())
                .into_iter()
                .enumerate()
                .map(|(i, r)| r.map_err(|e| numerical(format!("row {}: {e}", k * CHUNK + i))))
                .collect::<PyResult<Vec<Roots>>>()?;
            let verdicts = classify_all_with(chunk, &found, Kernel::Auto);
            let n = chunk.len() * degree;
            let (mut z, mut rad, mut m) = (
                Vec::with_capacity(n),
                Vec::with_capacity(n),
                Vec::with_capacity(n),
            );
            for r in &found {
                expand_into(r, &mut z, &mut rad, &mut m);
            }
            let stab: Vec<Stability> = verdicts.into_iter().map(|v| v.stability).collect();
            Ok((z, rad, m, stab))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let total = polys.len() * degree;
    let (mut z, mut rad, mut m, mut stab) = (
        Vec::with_capacity(total),
        Vec::with_capacity(total),
        Vec::with_capacity(total),
        Vec::with_capacity(polys.len()),
    );
    for (a, b, c, d) in parts {
        z.extend(a);
        rad.extend(b);
        m.extend(c);
        stab.extend(d);
    }
    Ok((z, rad, m, stab))
}

/// simulate(init=None, t_end=1000.0, rtol=1e-10, atol=1e-12, samples=10001,
/// max_steps=1000000, model=None, preset=None, **params) -> dict
///
/// Integrate the full nonlinear equations from the equilibrium plus the
/// offsets `init` ({state name: offset}, names as eig's state_names), as
/// `sailstab simulate` does (DOP853 with dense output).
///
/// Keys: outcome, outcome_t (where the run ended), steps, rhs_evaluations,
/// names, t (ndarray), states ({name: ndarray}), W_gamma, E_L, r_H
/// (ndarrays, None where the model defines no heat), peaks ({name: (t,
/// value)}), damping_time ({name: {last_crossing, envelope_fit,
/// envelope_crossing, flag}}).
#[pyfunction]
#[pyo3(signature = (init=None, t_end=1000.0, rtol=1e-10, atol=1e-12, samples=10001, max_steps=1000000, model=None, preset=None, **params))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    init: Option<&Bound<'py, PyDict>>,
    t_end: f64,
    rtol: f64,
    atol: f64,
    samples: usize,
    max_steps: usize,
    model: Option<&str>,
    preset: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = sail(model, preset, params)?;
    let mut given = Vec::new();
    if let Some(init) = init {
        for (k, v) in init.iter() {
            given.push((k.extract::<String>()?, v.extract::<f64>()?));
        }
    }
    let names = s.state_names();
    let offsets = offsets_by_name(&names, &given).map_err(|e| value_error(format!("init: {e}")))?;
    let dp = Dop853Params {
        rtol,
        atol,
        max_steps,
        ..Dop853Params::default()
    };
    let run = py
        .detach(|| run_simulation(&s, &offsets, t_end, &dp, samples))
        .map_err(|e| match e {
            SimError::Model(m) => model_error(m),
            e => value_error(e),
        })?;
    let d = PyDict::new(py);
    d.set_item("outcome", run.outcome.name())?;
    d.set_item("outcome_t", run.t)?;
    d.set_item("steps", run.stats.steps)?;
    d.set_item("rhs_evaluations", run.stats.rhs_evaluations)?;
    d.set_item("names", names.clone())?;
    d.set_item("t", run.times.clone().into_pyarray(py))?;
    let states = PyDict::new(py);
    for (i, n) in names.iter().enumerate() {
        states.set_item(*n, run.column(i).into_pyarray(py))?;
    }
    d.set_item("states", states)?;
    if run.heat_defined {
        d.set_item("W_gamma", run.heat.clone().into_pyarray(py))?;
        d.set_item("E_L", run.laser_energy.clone().into_pyarray(py))?;
        d.set_item("r_H", run.r_h().into_pyarray(py))?;
    } else {
        d.set_item("W_gamma", py.None())?;
        d.set_item("E_L", py.None())?;
        d.set_item("r_H", py.None())?;
    }
    let peaks = PyDict::new(py);
    let damping = PyDict::new(py);
    for (n, dec) in &run.summary.decays {
        peaks.set_item(*n, (dec.peak.t, dec.peak.value))?;
        let dt = PyDict::new(py);
        let t = &dec.damping_time;
        dt.set_item("last_crossing", t.last_crossing)?;
        dt.set_item("envelope_fit", t.envelope_fit)?;
        dt.set_item("envelope_crossing", t.envelope_crossing)?;
        dt.set_item("flag", t.flag.map(|f| f.name()))?;
        damping.set_item(*n, dt)?;
    }
    d.set_item("peaks", peaks)?;
    d.set_item("damping_time", damping)?;
    if !matches!(
        run.outcome,
        sailstab_sim::dop853::Outcome::Completed
            | sailstab_sim::dop853::Outcome::LeftValidRegion { .. }
    ) {
        return Err(numerical(format!(
            "the integration failed: {} at t = {}",
            run.outcome.name(),
            run.t
        )));
    }
    Ok(d)
}

// ------------------------------------------------------------------
// The commands' own computations (the `sailstab_cli` library): the same
// values as the CLI's JSON for the same arguments.

use sailstab_cli::args::{
    CoalescenceArgs, EnsemblePlanArgs, EpArgs, IntegratorArgs, SailArgs, TableArgs, TraceArgs,
    XAxis,
};
use sailstab_cli::error::CliError;
use sailstab_cli::output::{Format, OutputArgs};

/// Runs `f` on a thread of its own while this one waits with the GIL
/// released, checking for signals every 50 ms: Ctrl-C raises
/// KeyboardInterrupt at once and sets `cancel` (which the ensemble checks
/// between trajectories; other work runs to its end in the background and
/// is dropped). A panic in `f` is a NumericalError, never a crash.
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    f: impl FnOnce() -> T + Send + 'static,
) -> PyResult<T> {
    use std::sync::mpsc::RecvTimeoutError;
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    let mut rx = rx;
    loop {
        let (got, back) = py.detach(move || {
            let got = rx.recv_timeout(std::time::Duration::from_millis(50));
            (got, rx)
        });
        rx = back;
        match got {
            Ok(v) => return Ok(v),
            Err(RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    if let Some(c) = &cancel {
                        c.store(true, std::sync::atomic::Ordering::Relaxed);
                    }
                    return Err(e);
                }
            }
            Err(RecvTimeoutError::Disconnected) => {
                return Err(numerical("the computation stopped (a bug: it panicked)"))
            }
        }
    }
}

fn cli_error(e: CliError) -> PyErr {
    match e {
        CliError::Usage(m) => PyValueError::new_err(m),
        e => numerical(e.message()),
    }
}

/// The CLI's sail flags from the keywords: the parameters as `--set`, and
/// `design="FILE"` (a design file, docs/designs.md) as `--design`.
fn sail_args(
    model: Option<&str>,
    preset: Option<&str>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<SailArgs> {
    let mut set = Vec::new();
    let mut design = None;
    if let Some(params) = params {
        for (k, v) in params.iter() {
            let name = sailstab_model::any::canonical_name(&k.extract::<String>()?);
            if name == "design" {
                let path: String = v
                    .extract()
                    .map_err(|_| value_error("design: expected a file name"))?;
                design = Some(std::path::PathBuf::from(path));
                continue;
            }
            let v: f64 = v
                .extract()
                .map_err(|_| value_error(format!("{name}: expected a number")))?;
            set.push((name, v));
        }
    }
    Ok(SailArgs {
        model: model.map(String::from),
        preset: preset.map(String::from),
        delta0: None,
        epsilon: None,
        phi: None,
        phi_ratio: None,
        k: None,
        k_ratio: None,
        gamma: None,
        alpha0: None,
        design,
        set,
    })
}

fn out() -> OutputArgs {
    OutputArgs {
        format: Some(Format::Json),
        json: false,
        output: None,
    }
}

/// A report as the Python value of its JSON.
fn to_py<'py>(py: Python<'py>, report: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(report).map_err(numerical)?;
    py.import("json")?.call_method1("loads", (text,))
}

fn x_axis(over: &str, start: f64, stop: f64, points: usize, log: bool) -> PyResult<XAxis> {
    if points == 0 {
        return Err(value_error("points must be at least 1"));
    }
    Ok(XAxis {
        name: over.to_string(),
        from: start,
        to: stop,
        points,
        log,
    })
}

/// table(over, start, stop, points=101, log=False, model=None, preset=None, **params) -> dict
///
/// Eigenvalues against one swept parameter, every branch tracked, as
/// `sailstab table` gives them. Keys: over, model, values (ndarray),
/// branches ({label: complex ndarray}, labels lambda1…), spectral_abscissa
/// (ndarray).
#[pyfunction]
#[pyo3(signature = (over, start, stop, points=101, log=false, model=None, preset=None, **params))]
#[allow(clippy::too_many_arguments)]
fn table<'py>(
    py: Python<'py>,
    over: &str,
    start: f64,
    stop: f64,
    points: usize,
    log: bool,
    model: Option<&str>,
    preset: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let a = TableArgs {
        sail: sail_args(model, preset, params)?,
        x: x_axis(over, start, stop, points, log)?,
        dimensional: false,
        out: out(),
    };
    let report =
        interruptible(py, None, move || sailstab_cli::table::compute(&a))?.map_err(cli_error)?;
    let t = &report.tracked;
    let d = PyDict::new(py);
    d.set_item("over", &report.over)?;
    d.set_item("model", report.model)?;
    d.set_item("values", t.values.clone().into_pyarray(py))?;
    let branches = PyDict::new(py);
    for (i, b) in t.branches.iter().enumerate() {
        branches.set_item(format!("lambda{}", i + 1), b.clone().into_pyarray(py))?;
    }
    d.set_item("branches", branches)?;
    let abscissa: Vec<f64> = (0..t.values.len())
        .map(|i| {
            t.branches
                .iter()
                .map(|b| b[i].re)
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .collect();
    d.set_item("spectral_abscissa", abscissa.into_pyarray(py))?;
    Ok(d)
}

/// trace(over, start, stop, points=101, log=False, coalescence_distance=0.05,
/// model=None, preset=None, **params) -> dict
///
/// The events along a sweep (exceptional points, coalescences, stability
/// changes), each refined, as `sailstab trace --json` gives them.
#[pyfunction]
#[pyo3(signature = (over, start, stop, points=101, log=false, coalescence_distance=0.05, model=None, preset=None, **params))]
#[allow(clippy::too_many_arguments)]
fn trace<'py>(
    py: Python<'py>,
    over: &str,
    start: f64,
    stop: f64,
    points: usize,
    log: bool,
    coalescence_distance: f64,
    model: Option<&str>,
    preset: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = TraceArgs {
        sail: sail_args(model, preset, params)?,
        x: x_axis(over, start, stop, points, log)?,
        coalescence_distance,
        dimensional: false,
        out: out(),
    };
    let report =
        interruptible(py, None, move || sailstab_cli::trace::compute(&a))?.map_err(cli_error)?;
    to_py(py, &report)
}

/// locate_ep(model=None, preset=None, **params) -> dict
///
/// Every exceptional point in Γ > 0 at once, as `sailstab locate ep --json`
/// gives them.
#[pyfunction]
#[pyo3(signature = (model=None, preset=None, **params))]
fn locate_ep<'py>(
    py: Python<'py>,
    model: Option<&str>,
    preset: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = EpArgs {
        sail: sail_args(model, preset, params)?,
        out: out(),
    };
    let report = py
        .detach(|| sailstab_cli::locate::ep_report(&a))
        .map_err(cli_error)?;
    to_py(py, &report)
}

/// locate_coalescence(near_k_ratio=None, near_k=None, near_gamma=None,
/// model=None, preset=None, **params) -> dict
///
/// A coalescence point (a complex double root in the (k, Γ) plane) by
/// Newton, as `sailstab locate coalescence --json` gives it.
#[pyfunction]
#[pyo3(signature = (near_k_ratio=None, near_k=None, near_gamma=None, model=None, preset=None, **params))]
fn locate_coalescence<'py>(
    py: Python<'py>,
    near_k_ratio: Option<f64>,
    near_k: Option<f64>,
    near_gamma: Option<f64>,
    model: Option<&str>,
    preset: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    if near_k_ratio.is_some() && near_k.is_some() {
        return Err(value_error("near_k_ratio and near_k: give one"));
    }
    let a = CoalescenceArgs {
        sail: sail_args(model, preset, params)?,
        near_k_ratio,
        near_k,
        near_gamma,
        out: out(),
    };
    let report = py
        .detach(|| sailstab_cli::coalescence::report(&a))
        .map_err(cli_error)?;
    to_py(py, &report)
}

/// check(samples=12, seed=20261213) -> dict
///
/// Every printed item of the paper against first principles, as
/// `sailstab check --json` gives it.
#[pyfunction]
#[pyo3(signature = (samples=12, seed=20261213))]
fn check<'py>(py: Python<'py>, samples: usize, seed: u64) -> PyResult<Bound<'py, PyAny>> {
    if samples == 0 {
        return Err(value_error("samples must be at least 1"));
    }
    let checks = interruptible(py, None, move || {
        sailstab_check::run(&sailstab_check::Settings { samples, seed })
    })?;
    to_py(py, &sailstab_check::to_json(&checks))
}

/// ensemble(vary=("delta0", "epsilon", "phi_ratio", "k_ratio", "gamma"),
/// values=7, ranges=None, ic_points=7, ic_max=0.15, t_end=1000.0,
/// rtol=1e-10, atol=1e-12, max_steps=1000000, model=None, preset=None,
/// **params) -> dict
///
/// The Sec. VI ensemble (the paper's design by default: 84,035
/// trajectories, minutes on a laptop), as `sailstab ensemble --json`
/// gives it: {settings, groups}. `ranges`: {name: (from, to[, "log"])}.
#[pyfunction]
#[pyo3(signature = (vary=None, values=7, ranges=None, ic_points=7, ic_max=0.15, t_end=1000.0, rtol=1e-10, atol=1e-12, max_steps=1000000, model=None, preset=None, **params))]
#[allow(clippy::too_many_arguments)]
fn ensemble<'py>(
    py: Python<'py>,
    vary: Option<Vec<String>>,
    values: usize,
    ranges: Option<&Bound<'py, PyDict>>,
    ic_points: usize,
    ic_max: f64,
    t_end: f64,
    rtol: f64,
    atol: f64,
    max_steps: usize,
    model: Option<&str>,
    preset: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    if values == 0 || ic_points == 0 || max_steps == 0 {
        return Err(value_error(
            "values, ic_points and max_steps must be at least 1",
        ));
    }
    let mut range_flags = Vec::new();
    if let Some(r) = ranges {
        for (k, v) in r.iter() {
            let name: String = k.extract()?;
            let parts: Vec<Bound<'py, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
            let num = |i: usize| -> PyResult<f64> {
                parts
                    .get(i)
                    .ok_or_else(|| value_error(format!("ranges[{name}]: (from, to[, \"log\"])")))?
                    .extract()
            };
            let log = match parts.get(2) {
                Some(x) => x.extract::<String>()? == "log",
                None => false,
            };
            range_flags.push(format!(
                "{name}={}:{}{}",
                num(0)?,
                num(1)?,
                if log { ":log" } else { "" }
            ));
        }
    }
    let a = EnsemblePlanArgs {
        sail: sail_args(model, preset, params)?,
        vary: vary.unwrap_or_else(|| {
            ["delta0", "epsilon", "phi_ratio", "k_ratio", "gamma"]
                .map(String::from)
                .to_vec()
        }),
        values,
        ranges: range_flags,
        ic: ["x", "theta", "vx", "vtheta"].map(String::from).to_vec(),
        ic_points,
        ic_max,
        t_end,
        integrator: IntegratorArgs {
            rtol,
            atol,
            max_steps,
        },
    };
    let cancel = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = cancel.clone();
    let result = interruptible(py, Some(cancel), move || {
        sailstab_cli::ensemble::compute_with(&a, &flag)
    })?
    .map_err(cli_error)?;
    to_py(py, &result)
}

/// Linear and nonlinear stability analysis of laser-driven light sails with
/// damped internal degrees of freedom (Rafat et al.): eig, roots, table,
/// trace, locate_ep, locate_coalescence, check, simulate, ensemble;
/// NumericalError for failed computations.
#[pymodule]
fn sailstab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("NumericalError", m.py().get_type::<NumericalError>())?;
    m.add_function(wrap_pyfunction!(eig, m)?)?;
    m.add_function(wrap_pyfunction!(roots, m)?)?;
    m.add_function(wrap_pyfunction!(table, m)?)?;
    m.add_function(wrap_pyfunction!(trace, m)?)?;
    m.add_function(wrap_pyfunction!(locate_ep, m)?)?;
    m.add_function(wrap_pyfunction!(locate_coalescence, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(ensemble, m)?)?;
    Ok(())
}
