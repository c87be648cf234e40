//! The Python module `sailstab` (PyO3, abi3 for CPython ≥ 3.9): a thin front
//! end over the application layer (`sailstab-app`), as the command line
//! is. Each function builds the command's typed request from its keyword
//! arguments (the request's constructor holds every default and rule, so a
//! conflict the CLI refuses is refused here with the CLI's message) and
//! converts the command's document directly into Python objects
//! (`pythonize`), with numpy arrays for the numbers and complex128 for
//! every eigenvalue.
//!
//! Errors: an unknown keyword or a value of the wrong type is `TypeError`;
//! bad input `ValueError` with the CLI's message; a computation that fails
//! on valid input `sailstab.NumericalError` (a `RuntimeError`); a failed
//! read or write `OSError`. Long calls release the GIL and stop at Ctrl-C
//! (KeyboardInterrupt) within a fraction of a second.

use num_complex::Complex64;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use sailstab_app::axis::{AxisRequest, Spacing};
use sailstab_app::check::{check as run_check, CheckRequest};
use sailstab_app::coalescence::{coalescence, CoalescenceRequest};
use sailstab_app::design::{design_check as run_design_check, DesignCheckRequest};
use sailstab_app::eig::{eig as run_eig, EigRequest};
use sailstab_app::ensemble::{
    ensemble as run_ensemble, EnsembleOptions, EnsembleRequest, RangeRequest,
};
use sailstab_app::ep::{ep, ep_curve, EpCurveRequest, EpRequest};
use sailstab_app::error::AppError;
use sailstab_app::map::{map as run_map, MapRequest};
use sailstab_app::optimize::{
    optimize as run_optimize, Objective, OptimizeOptions, OptimizeRequest, Sense,
};
use sailstab_app::roots::{roots as run_roots, RootsLine, RootsRequest};
use sailstab_app::sail::SailRequest;
use sailstab_app::simulate::{simulate_until as run_simulate, IntegratorRequest, SimulateRequest};
use sailstab_app::table::{table as run_table, TableRequest};
use sailstab_app::trace::{trace as run_trace, TraceRequest};
use sailstab_app::work::{Silent, Work};
use sailstab_design::compiled::Route;
use sailstab_poly::roots::Kernel;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

pyo3::create_exception!(
    sailstab,
    NumericalError,
    PyRuntimeError,
    "A computation failed on valid input (no convergence, a non-finite value)."
);

/// A request's field as Python spells it: its keyword argument (the
/// request's field name, but `ranges` for a range), `name=value` with a
/// number, `name='value'` with a name, `name['key']` for a dict entry
/// (`vary['gamma']` for the range `gamma=1e-3:1`).
fn python_spelling(name: &str, value: Option<&str>) -> String {
    let name = if name == "range" { "ranges" } else { name };
    match value {
        None => name.to_string(),
        Some(v) => match v.split_once('=') {
            Some((key, _)) => format!("{name}['{key}']"),
            None if v.parse::<f64>().is_ok() => format!("{name}={v}"),
            None => format!("{name}='{v}'"),
        },
    }
}

/// The keyword arguments of `table` and `trace` for the axis' fields.
const OVER: &[(&str, &str)] = &[
    ("x", "over"),
    ("x_from", "start"),
    ("x_to", "stop"),
    ("x_points", "points"),
    ("x_log", "log"),
];

/// The keyword arguments of `locate_ep_curve` for the axis' fields.
const CURVE: &[(&str, &str)] = &[("x_points", "points"), ("x_log", "log")];

/// [`app_error`] for a function whose keyword arguments for some fields
/// are not the fields' names (`renamed`: field, keyword).
fn app_error_as(renamed: &'static [(&'static str, &'static str)]) -> impl Fn(AppError) -> PyErr {
    move |e| {
        let spelling = |name: &str, value: Option<&str>| {
            let name = renamed
                .iter()
                .find(|(f, _)| *f == name)
                .map_or(name, |(_, k)| k);
            python_spelling(name, value)
        };
        exception(e.spelled(&spelling))
    }
}

/// The application layer's error as the Python exception of its kind, its
/// fields spelled as the keyword arguments.
fn app_error(e: AppError) -> PyErr {
    exception(e.spelled(&python_spelling))
}

fn exception(e: AppError) -> PyErr {
    let m = e.message();
    match e {
        AppError::UnknownName { .. } => PyTypeError::new_err(m),
        AppError::Usage(_) => PyValueError::new_err(m),
        AppError::Io(_) => PyOSError::new_err(m),
        AppError::Cancelled => PyKeyboardInterrupt::new_err(m),
        _ => NumericalError::new_err(m),
    }
}

fn value_error(m: impl Into<String>) -> PyErr {
    PyValueError::new_err(m.into())
}

fn type_error(m: impl Into<String>) -> PyErr {
    PyTypeError::new_err(m.into())
}

// ------------------------------------------------------------ arguments

/// A size argument: None, or a whole number of at least `min` (a bool, a
/// float or a negative number is a `ValueError` naming the argument).
fn size(name: &str, v: Option<&Bound<'_, PyAny>>, min: usize) -> PyResult<Option<usize>> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    let bad = || {
        value_error(format!(
            "{name} must be a whole number of at least {min}, got {}",
            v.repr().map_or("?".into(), |r| r.to_string())
        ))
    };
    if v.is_instance_of::<pyo3::types::PyBool>() || v.is_instance_of::<pyo3::types::PyFloat>() {
        return Err(bad());
    }
    let n: i128 = v.extract().map_err(|_| {
        type_error(format!(
            "{name}: expected an int, got {}",
            v.get_type().name().map_or("?".into(), |n| n.to_string())
        ))
    })?;
    if n < min as i128 || n > usize::MAX as i128 {
        return Err(bad());
    }
    Ok(Some(n as usize))
}

/// A number argument (a `TypeError` naming it if it is not one).
fn number(name: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    if v.is_instance_of::<pyo3::types::PyString>() || v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(not_a_number(name, v));
    }
    v.extract::<f64>().map_err(|_| not_a_number(name, v))
}

fn not_a_number(name: &str, v: &Bound<'_, PyAny>) -> PyErr {
    type_error(format!(
        "{name}: expected a number, got {}",
        v.get_type().name().map_or("?".into(), |n| n.to_string())
    ))
}

/// A list of names: one name (a str) or an iterable of them.
fn names(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    if let Ok(s) = v.extract::<String>() {
        return Ok(vec![s]);
    }
    let err = || type_error(format!("{name}: expected a name or a list of names"));
    v.try_iter()
        .map_err(|_| err())?
        .map(|x| x.and_then(|x| x.extract::<String>()).map_err(|_| err()))
        .collect()
}

/// The sail the keywords describe: a model (default MM), a preset or a
/// design file (a str or `os.PathLike`), and the parameters by name. A
/// keyword that is not one of the sail's parameters is a `TypeError`
/// naming it.
fn sail(
    function: &str,
    model: Option<&str>,
    preset: Option<&str>,
    design: Option<&Bound<'_, PyAny>>,
    design_route: Option<&str>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<SailRequest> {
    let route = match design_route {
        None | Some("compiled") => Route::Compiled,
        Some("reference") => Route::Reference,
        Some(other) => {
            return Err(PyValueError::new_err(format!(
                "design_route: '{other}' is not a route (compiled or reference)"
            )))
        }
    };
    let design: Option<PathBuf> = match design.filter(|d| !d.is_none()) {
        None => None,
        Some(d) => Some(
            d.extract::<PathBuf>()
                .map_err(|_| type_error("design: expected a path (a str or an os.PathLike)"))?,
        ),
    };
    let origin = SailRequest::new(model, preset, design.as_deref(), vec![]).map_err(app_error)?;
    let mut given = Vec::new();
    if let Some(params) = params {
        for (k, v) in params.iter() {
            let key: String = k.extract()?;
            let name = sailstab_sails::any::canonical_name(&key);
            let spec = origin.spec();
            if spec.param(&name).is_none() {
                let why = spec
                    .with(&name, 1.0)
                    .err()
                    .map_or(String::new(), |e| format!(": {e}"));
                return Err(type_error(format!(
                    "{function}() got an unexpected keyword argument '{key}'{why}"
                )));
            }
            given.push((name, number(&key, &v)?));
        }
    }
    origin
        .with(given)
        .and_then(|r| r.with_design_route(route))
        .map_err(app_error)
}

/// An axis from the positional sweep arguments.
fn axis(
    name: &str,
    start: f64,
    stop: f64,
    points: Option<usize>,
    log: bool,
    default: usize,
) -> AxisRequest {
    AxisRequest {
        name: name.to_string(),
        from: start,
        to: stop,
        points: points.unwrap_or(default),
        spacing: if log { Spacing::Log } else { Spacing::Linear },
    }
}

/// The integrator's settings from their keywords.
fn integrator(
    rtol: Option<f64>,
    atol: Option<f64>,
    max_steps: Option<&Bound<'_, PyAny>>,
) -> PyResult<IntegratorRequest> {
    Ok(IntegratorRequest {
        rtol,
        atol,
        max_steps: size("max_steps", max_steps, 1)?,
    })
}

/// `{name: (from, to)}` or `{name: (from, to, "log")}` as ranges; `what`
/// names the argument in messages.
fn range_dict<'py>(what: &str, ranges: Option<&Bound<'py, PyDict>>) -> PyResult<Vec<RangeRequest>> {
    let mut range_list = Vec::new();
    if let Some(r) = ranges {
        for (k, v) in r.iter() {
            let name: String = k
                .extract()
                .map_err(|_| type_error(format!("{what}: the keys are parameter names (str)")))?;
            let bad = || {
                value_error(format!(
                    "{what}[{name:?}]: expected (from, to) or (from, to, \"log\")"
                ))
            };
            let parts: Vec<Bound<'py, PyAny>> =
                v.try_iter().map_err(|_| bad())?.collect::<PyResult<_>>()?;
            let spacing = match parts.len() {
                2 => Spacing::Linear,
                3 => match parts[2].extract::<String>() {
                    Ok(t) if t == "log" => Spacing::Log,
                    _ => return Err(bad()),
                },
                _ => return Err(bad()),
            };
            range_list.push(RangeRequest {
                from: number(&format!("{what}[{name}][0]"), &parts[0])?,
                to: number(&format!("{what}[{name}][1]"), &parts[1])?,
                name,
                spacing,
            });
        }
    }
    Ok(range_list)
}

// ---------------------------------------------------------------- work

/// Runs `f` on a thread of its own while this one waits with the GIL
/// released, checking for signals every 50 ms: Ctrl-C sets the work's
/// cancel flag (sweeps, maps and ensembles stop at their next point) and
/// raises KeyboardInterrupt at once. A panic in `f` is a NumericalError,
/// never a crash.
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    f: impl FnOnce(&Work) -> Result<T, AppError> + Send + 'static,
) -> PyResult<T> {
    use std::sync::mpsc::RecvTimeoutError;
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = cancel.clone();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let work = Work {
            progress: &Silent,
            cancel: &flag,
        };
        let _ = tx.send(f(&work));
    });
    let mut rx = rx;
    loop {
        let (got, back) = py.detach(move || {
            let got = rx.recv_timeout(std::time::Duration::from_millis(50));
            (got, rx)
        });
        rx = back;
        match got {
            Ok(v) => return v.map_err(app_error),
            Err(RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    cancel.store(true, Ordering::Relaxed);
                    return Err(e);
                }
            }
            Err(RecvTimeoutError::Disconnected) => {
                return Err(NumericalError::new_err(
                    "the computation stopped (a bug: it panicked)",
                ))
            }
        }
    }
}

// ------------------------------------------------------------ documents

/// A document as Python objects (dicts, lists, numbers, strings), every
/// `{"re", "im"}` pair a complex128.
fn to_py<'py>(py: Python<'py>, doc: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let v = pythonize::pythonize(py, doc)
        .map_err(|e| NumericalError::new_err(format!("converting the result: {e}")))?;
    complexify(py, &v)
}

fn complexify<'py>(py: Python<'py>, v: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    if let Ok(d) = v.cast::<PyDict>() {
        if d.len() == 2 {
            if let (Some(re), Some(im)) = (d.get_item("re")?, d.get_item("im")?) {
                let z = Complex64::new(re.extract()?, im.extract()?);
                return complex128(py, z);
            }
        }
        let out = PyDict::new(py);
        for (k, x) in d.iter() {
            out.set_item(k, complexify(py, &x)?)?;
        }
        return Ok(out.into_any());
    }
    if let Ok(l) = v.cast::<PyList>() {
        let items = l
            .iter()
            .map(|x| complexify(py, &x))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(PyList::new(py, items)?.into_any());
    }
    Ok(v.clone())
}

fn complex128<'py>(py: Python<'py>, z: Complex64) -> PyResult<Bound<'py, PyAny>> {
    let c = pyo3::types::PyComplex::from_doubles(py, z.re, z.im);
    py.import("numpy")?.getattr("complex128")?.call1((c,))
}

fn dict<'py>(v: Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    v.cast_into::<PyDict>()
        .map_err(|_| NumericalError::new_err("a document is not a dict"))
}

/// Replaces `d[key]` (a list of numbers) by a float64 array.
fn array<'py>(py: Python<'py>, d: &Bound<'py, PyDict>, key: &str, v: Vec<f64>) -> PyResult<()> {
    d.set_item(key, v.into_pyarray(py))
}

/// Roots as arrays: values (complex128), radii and multiplicities.
type RootArrays<'py> = (
    Bound<'py, PyArray1<Complex64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<usize>>,
);

/// The roots of one analysis expanded by multiplicity.
fn expanded<'py>(
    py: Python<'py>,
    roots: impl Iterator<Item = (Complex64, f64, usize)>,
) -> RootArrays<'py> {
    let (mut z, mut r, mut m) = (Vec::new(), Vec::new(), Vec::new());
    for (a, b, c) in roots {
        z.push(a);
        r.push(b);
        m.push(c);
    }
    (z.into_pyarray(py), r.into_pyarray(py), m.into_pyarray(py))
}

/// `d["eigenvalues"]`, `d["radii"]`, `d["multiplicities"]` from a
/// document's roots: arrays with each cluster repeated by its multiplicity.
fn set_eigenvalues<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyDict>,
    roots: &[sailstab_app::analysis::RootJson],
) -> PyResult<()> {
    let (z, rad, m) = expanded(
        py,
        roots.iter().flat_map(|r| {
            std::iter::repeat_n((r.value(), r.radius, r.multiplicity), r.multiplicity)
        }),
    );
    d.set_item("eigenvalues", z)?;
    d.set_item("radii", rad)?;
    d.set_item("multiplicities", m)?;
    Ok(())
}

// ------------------------------------------------------------ functions

/// eig(*, model=None, preset=None, design=None, design_route=None, dimensional=False, **params) -> dict
///
/// Linearise a sail about its equilibrium, as `sailstab eig --json` does:
/// every key of its JSON, with numpy arrays for the numbers.
///
/// Keys: model, params {name: value, phi_min, k_min}, equilibrium {state
/// (array), state_names, residual, acceleration_y, iterations,
/// paper_point_residual, paper_point_is_equilibrium}, jacobian (2-D
/// array), char_poly, char_poly_closed_form (arrays, monic non-trivial
/// factor, descending powers; None for a design that prints none),
/// coefficient_errors (array: rigorous bounds on the analysed
/// coefficients' rounding, which the radii cover; None where they could
/// not be bounded), routes_max_rel_diff, eigenvalues_of, eigenvalues
/// (complex128 array, clusters repeated by multiplicity), radii,
/// multiplicities, trivial_zero_roots, stability, verdict_basis,
/// verdict_note (where there is one: why the verdict is undecided), routh_hurwitz {rhp,
/// imag_axis, lhp, hurwitz, lienard_chipart, consistent_with_discs},
/// spectral_abscissa {value, radius}, and with dimensional=True
/// dimensional {eigenvalues, k, gamma, scales, spectral_abscissa_per_s}.
#[pyfunction]
#[pyo3(signature = (*, model=None, preset=None, design=None, design_route=None, dimensional=false, **params))]
fn eig<'py>(
    py: Python<'py>,
    model: Option<&str>,
    preset: Option<&str>,
    design: Option<&Bound<'py, PyAny>>,
    design_route: Option<&str>,
    dimensional: bool,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let r = EigRequest {
        sail: sail("eig", model, preset, design, design_route, params)?,
        dimensional,
    };
    let doc = interruptible(py, move |_| run_eig(&r))?;
    let d = dict(to_py(py, &doc)?)?;
    array(py, &d, "char_poly", doc.char_poly.clone())?;
    if let Some(c) = &doc.char_poly_closed_form {
        array(py, &d, "char_poly_closed_form", c.clone())?;
    }
    if let Some(e) = &doc.coefficient_errors {
        array(py, &d, "coefficient_errors", e.clone())?;
    }
    d.set_item(
        "jacobian",
        PyArray2::from_vec2(py, &doc.jacobian)
            .map_err(|e| NumericalError::new_err(e.to_string()))?,
    )?;
    let eq = dict(
        d.get_item("equilibrium")?
            .ok_or_else(|| value_error("no equilibrium"))?,
    )?;
    array(py, &eq, "state", doc.equilibrium.equilibrium.state.clone())?;
    set_eigenvalues(py, &d, &doc.eigenvalues)?;
    Ok(d)
}

/// roots(coeffs) -> dict
///
/// Roots of real polynomials (descending powers) with guaranteed
/// inclusion radii and the stability verdict: the document of `sailstab
/// roots --json` (degree, roots, stability, verdict_basis, routh_hurwitz
/// {rhp, imag_axis, lhp, hurwitz, lienard_chipart, consistent_with_discs},
/// spectral_abscissa {value, radius}), the roots as arrays: `roots`
/// (complex128), `radii`, `multiplicities`, a cluster repeated by its
/// multiplicity. `coeffs` 1-D: one polynomial. 2-D: one polynomial per
/// row, all of one degree, solved in parallel batches; every entry then
/// an array with one row (or entry) per polynomial. An (n, 1) array is
/// refused: it is a column of coefficients, not n constants.
#[pyfunction]
fn roots<'py>(py: Python<'py>, coeffs: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    // A float64 array as it is; anything else through numpy.asarray, but
    // complex coefficients are refused, not cast (numpy would drop the
    // imaginary parts with a warning and answer for another polynomial).
    let arr = match coeffs.cast::<PyArrayDyn<f64>>() {
        Ok(a) => a.clone(),
        Err(_)
            if py
                .import("numpy")?
                .call_method1("iscomplexobj", (coeffs,))?
                .is_truthy()? =>
        {
            return Err(type_error(
                "coeffs: complex coefficients are not supported (real polynomials only)",
            ))
        }
        Err(_) => py
            .import("numpy")?
            .call_method1("asarray", (coeffs, "float64"))
            .map_err(|_| type_error("coeffs: expected an array of numbers"))?
            .cast_into::<PyArrayDyn<f64>>()
            .map_err(|_| type_error("coeffs: expected an array of numbers"))?,
    };
    let ro = arr.readonly();
    let view = ro.as_array();
    let shape = view.shape().to_vec();
    let rows: Vec<Vec<f64>> = match shape.len() {
        1 => vec![view.iter().copied().collect()],
        // One column is a column of coefficients (a DataFrame's df[["c"]]),
        // not that many constant polynomials: refused, as np.roots refuses
        // what is not 1-D.
        2 if shape[1] == 1 && shape[0] > 1 => {
            return Err(value_error(format!(
                "coeffs: an array of shape ({}, 1) would be {} polynomials of degree 0; give one \
                 polynomial as a 1-D array (a.ravel()) or one polynomial per row",
                shape[0], shape[0]
            )))
        }
        2 => view
            .outer_iter()
            .map(|r| r.iter().copied().collect())
            .collect(),
        d => {
            return Err(value_error(format!(
                "coeffs: a 1-D or 2-D array, not {d}-D"
            )))
        }
    };
    drop(ro);
    let r = RootsRequest::from_rows(rows, Kernel::Auto)
        .map_err(|e| value_error(format!("coeffs: {}", e.message())))?;
    let (n, degree) = (r.polys.len(), r.polys[0].degree());
    let (doc, _) = interruptible(py, move |_| run_roots(&r))?;
    let lines = &doc.polynomials;
    let (z, rad, m) = expanded(py, lines.iter().flat_map(RootsLine::expanded));
    if shape.len() == 1 {
        // The CLI's document for the one polynomial, its roots as arrays.
        let d = dict(to_py(py, &lines[0])?)?;
        d.del_item("line")?;
        d.set_item("roots", z)?;
        d.set_item("radii", rad)?;
        d.set_item("multiplicities", m)?;
        return Ok(d.into_any());
    }
    // The batch: every key of the document, one array entry per row.
    let np = py.import("numpy")?;
    let strings = |v: Vec<&str>| np.call_method1("array", (PyList::new(py, v)?,));
    let shape2 = [n, degree];
    let d = PyDict::new(py);
    d.set_item("degree", degree)?;
    d.set_item("roots", z.reshape(shape2)?)?;
    d.set_item("radii", rad.reshape(shape2)?)?;
    d.set_item("multiplicities", m.reshape(shape2)?)?;
    d.set_item(
        "stability",
        strings(lines.iter().map(|l| l.stability.as_str()).collect())?,
    )?;
    d.set_item(
        "verdict_basis",
        strings(lines.iter().map(|l| l.verdict_basis.as_str()).collect())?,
    )?;
    let sa = PyDict::new(py);
    array(
        py,
        &sa,
        "value",
        lines.iter().map(|l| l.spectral_abscissa.value).collect(),
    )?;
    array(
        py,
        &sa,
        "radius",
        lines.iter().map(|l| l.spectral_abscissa.radius).collect(),
    )?;
    d.set_item("spectral_abscissa", sa)?;
    let rh = PyDict::new(py);
    let counts = |f: fn(&RootsLine) -> usize| -> Vec<usize> { lines.iter().map(f).collect() };
    rh.set_item("rhp", counts(|l| l.routh_hurwitz.rhp).into_pyarray(py))?;
    rh.set_item(
        "imag_axis",
        counts(|l| l.routh_hurwitz.imag_axis).into_pyarray(py),
    )?;
    rh.set_item("lhp", counts(|l| l.routh_hurwitz.lhp).into_pyarray(py))?;
    let flags = |f: fn(&RootsLine) -> bool| -> Vec<bool> { lines.iter().map(f).collect() };
    rh.set_item(
        "lienard_chipart",
        flags(|l| l.routh_hurwitz.lienard_chipart).into_pyarray(py),
    )?;
    rh.set_item(
        "consistent_with_discs",
        flags(|l| l.routh_hurwitz.consistent_with_discs).into_pyarray(py),
    )?;
    let hurwitz: Vec<f64> = lines
        .iter()
        .flat_map(|l| l.routh_hurwitz.hurwitz.iter().copied())
        .collect();
    rh.set_item("hurwitz", hurwitz.into_pyarray(py).reshape(shape2)?)?;
    d.set_item("routh_hurwitz", rh)?;
    Ok(d.into_any())
}

/// simulate(*, init=None, t_end=None, rtol=None, atol=None, samples=None,
/// max_steps=None, model=None, preset=None, design=None, design_route=None, **params) -> dict
///
/// Integrate the full nonlinear equations from the equilibrium plus the
/// offsets `init` ({state name: offset}, names as eig's state_names), as
/// `sailstab simulate --json` does (DOP853 with dense output). Defaults:
/// t_end 1000, rtol 1e-10, atol 1e-12, samples 10001, max_steps 1000000.
///
/// Keys: every key of the CLI's JSON summary (model, params, init,
/// equilibrium, components, settings, outcome, outcome_detail, t_end,
/// steps, accepted, rejected, rhs_evaluations, peaks {name: {t, value}},
/// damping_time {name: {last_crossing, envelope_fit, envelope_crossing,
/// flag}}, heat, acceleration_y), and the time series: names, t (array),
/// states {name: array}, W_gamma, E_L, r_H (arrays, None where the model
/// defines no heat). Reaching max_steps returns the run so far (outcome
/// max_steps_reached) with a RuntimeWarning; Ctrl-C stops the integration
/// within a step (KeyboardInterrupt).
#[pyfunction]
#[pyo3(signature = (*, init=None, t_end=None, rtol=None, atol=None, samples=None, max_steps=None, model=None, preset=None, design=None, design_route=None, **params))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    init: Option<&Bound<'py, PyDict>>,
    t_end: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    samples: Option<&Bound<'py, PyAny>>,
    max_steps: Option<&Bound<'py, PyAny>>,
    model: Option<&str>,
    preset: Option<&str>,
    design: Option<&Bound<'py, PyAny>>,
    design_route: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = sail("simulate", model, preset, design, design_route, params)?;
    let mut given = Vec::new();
    if let Some(init) = init {
        for (k, v) in init.iter() {
            let name: String = k.extract()?;
            given.push((name.clone(), number(&format!("init[{name}]"), &v)?));
        }
    }
    let r = SimulateRequest::new(
        s,
        &given,
        t_end,
        &integrator(rtol, atol, max_steps)?,
        size("samples", samples, 2)?,
    )
    .map_err(app_error)?;
    let doc = interruptible(py, move |w| run_simulate(&r, w))?;
    // Reaching max_steps is a partial run, returned with its outcome (as
    // the command line prints it) and a warning; other failures raise.
    if let Some(why) = doc.failure() {
        if doc.outcome != sailstab_sim::dop853::OutcomeKind::MaxStepsReached {
            return Err(NumericalError::new_err(why));
        }
        let warning = py.get_type::<pyo3::exceptions::PyRuntimeWarning>();
        let message = std::ffi::CString::new(format!(
            "{why}: the run so far is returned (outcome 'max_steps_reached'); raise max_steps"
        ))
        .unwrap_or_default();
        PyErr::warn(py, &warning, &message, 1)?;
    }
    // Arrays too coarse to plot as lines say so, as the command line does.
    if let Some(s) = doc.sampling.filter(|s| s.undersampled()) {
        let warning = py.get_type::<pyo3::exceptions::PyUserWarning>();
        let message =
            std::ffi::CString::new(s.warning(doc.settings.t_end, "samples=")).unwrap_or_default();
        PyErr::warn(py, &warning, &message, 1)?;
    }
    let d = dict(to_py(py, &doc)?)?;
    let series = &doc.series;
    d.set_item("names", series.names.clone())?;
    array(py, &d, "t", series.t.clone())?;
    let states = PyDict::new(py);
    for (n, c) in series.names.iter().zip(&series.columns) {
        states.set_item(n, c.clone().into_pyarray(py))?;
    }
    d.set_item("states", states)?;
    match &series.energies {
        Some(e) => {
            array(py, &d, "W_gamma", e.w_gamma.clone())?;
            array(py, &d, "E_L", e.e_l.clone())?;
            array(py, &d, "r_H", e.r_h.clone())?;
        }
        None => {
            for k in ["W_gamma", "E_L", "r_H"] {
                d.set_item(k, py.None())?;
            }
        }
    }
    Ok(d)
}

/// table(over, start, stop, *, points=None, log=False, dimensional=False,
/// model=None, preset=None, design=None, design_route=None, **params) -> dict
///
/// Eigenvalues against one swept parameter, every branch tracked, as
/// `sailstab table --json` gives them (101 points by default).
///
/// Keys: every key of the CLI's JSON: over, spacing, model, params,
/// symbols, values (array), branches (complex128 array, points × branches: column
/// b is labels[b]), spectral_abscissa (array), refined_steps,
/// unresolved_steps, failed (the points that could not be computed, their
/// values NaN: [{index, value, reason}]), units (with dimensional=True);
/// and labels (lambda1…).
/// `pandas.DataFrame(t["branches"], index=t["values"], columns=t["labels"])`
/// is the table.
#[pyfunction]
#[pyo3(signature = (over, start, stop, *, points=None, log=false, dimensional=false, model=None, preset=None, design=None, design_route=None, **params))]
#[allow(clippy::too_many_arguments)]
fn table<'py>(
    py: Python<'py>,
    over: &str,
    start: f64,
    stop: f64,
    points: Option<&Bound<'py, PyAny>>,
    log: bool,
    dimensional: bool,
    model: Option<&str>,
    preset: Option<&str>,
    design: Option<&Bound<'py, PyAny>>,
    design_route: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = sail("table", model, preset, design, design_route, params)?;
    let x = axis(
        over,
        start,
        stop,
        size("points", points, 1)?,
        log,
        AxisRequest::POINTS,
    );
    let r = TableRequest::new(s, &x, dimensional).map_err(app_error_as(OVER))?;
    let doc = interruptible(py, move |w| run_table(&r, w))?;
    let t = &doc.tracked;
    let d = PyDict::new(py);
    d.set_item("over", &doc.over)?;
    d.set_item("spacing", doc.spacing.name())?;
    d.set_item("model", &doc.model)?;
    d.set_item("params", to_py(py, &doc.params)?)?;
    d.set_item("symbols", to_py(py, &doc.symbols)?)?;
    array(py, &d, "values", t.values.clone())?;
    let (n, nb) = (t.values.len(), t.branches.len());
    let mut z = Vec::with_capacity(n * nb);
    for i in 0..n {
        z.extend(t.branches.iter().map(|b| b[i]));
    }
    d.set_item("branches", z.into_pyarray(py).reshape([n, nb])?)?;
    let labels: Vec<String> = (1..=nb).map(|b| format!("lambda{b}")).collect();
    d.set_item("labels", labels)?;
    array(py, &d, "spectral_abscissa", doc.spectral_abscissa())?;
    d.set_item("failed", to_py(py, &doc.failed)?)?;
    d.set_item("refined_steps", t.refined_steps)?;
    d.set_item("unresolved_steps", t.unresolved_steps)?;
    if let Some(u) = &doc.units {
        d.set_item("units", to_py(py, u)?)?;
    }
    Ok(d)
}

/// trace(over, start, stop, *, points=None, log=False,
/// coalescence_distance=None, dimensional=False, model=None, preset=None,
/// design=None, design_route=None, **params) -> dict
///
/// The events along a sweep (exceptional points, coalescences, stability
/// changes), each refined, as `sailstab trace --json` gives them (101
/// points, coalescence distance 0.05 by default).
///
/// Keys: model, params, over, from, to, points, spacing, events [{kind,
/// parameter, value, lambda (complex128), branches, residual, …}], units
/// (with dimensional=True).
#[pyfunction]
#[pyo3(signature = (over, start, stop, *, points=None, log=false, coalescence_distance=None, dimensional=false, model=None, preset=None, design=None, design_route=None, **params))]
#[allow(clippy::too_many_arguments)]
fn trace<'py>(
    py: Python<'py>,
    over: &str,
    start: f64,
    stop: f64,
    points: Option<&Bound<'py, PyAny>>,
    log: bool,
    coalescence_distance: Option<f64>,
    dimensional: bool,
    model: Option<&str>,
    preset: Option<&str>,
    design: Option<&Bound<'py, PyAny>>,
    design_route: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let s = sail("trace", model, preset, design, design_route, params)?;
    let x = axis(
        over,
        start,
        stop,
        size("points", points, 1)?,
        log,
        AxisRequest::POINTS,
    );
    let r =
        TraceRequest::new(s, &x, coalescence_distance, dimensional).map_err(app_error_as(OVER))?;
    let doc = interruptible(py, move |w| run_trace(&r, w))?;
    to_py(py, &doc)
}

/// map(x, x_from, x_to, y, y_from, y_to, *, x_points=None, y_points=None,
/// x_log=False, y_log=False, counts=True, model=None, preset=None, design=None,
/// design_route=None, **params) -> dict
///
/// A stability map over two parameters, as `sailstab map --json` gives it
/// (101 × 101 points by default).
///
/// Keys: model, params, symbols, x, y, x_values, y_values (arrays), x_spacing,
/// y_spacing, and 2-D arrays (one row per y value) spectral_abscissa,
/// unstable_roots, axis_roots (the discs within the coefficients' error
/// bounds), phi_min_printed, k_min_printed, phi_min, k_min (NaN where the
/// model has no such formula); failed (the points that could not be
/// computed, their abscissa and counts NaN: [{x_index, y_index, reason}]).
/// counts=False skips the counts (NaN everywhere; `--no-counts`), about 10×
/// faster on a design.
#[pyfunction]
#[pyo3(signature = (x, x_from, x_to, y, y_from, y_to, *, x_points=None, y_points=None, x_log=false, y_log=false, counts=true, model=None, preset=None, design=None, design_route=None, **params))]
#[allow(clippy::too_many_arguments)]
fn map<'py>(
    py: Python<'py>,
    x: &str,
    x_from: f64,
    x_to: f64,
    y: &str,
    y_from: f64,
    y_to: f64,
    x_points: Option<&Bound<'py, PyAny>>,
    y_points: Option<&Bound<'py, PyAny>>,
    x_log: bool,
    y_log: bool,
    counts: bool,
    model: Option<&str>,
    preset: Option<&str>,
    design: Option<&Bound<'py, PyAny>>,
    design_route: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = sail("map", model, preset, design, design_route, params)?;
    let xa = axis(
        x,
        x_from,
        x_to,
        size("x_points", x_points, 1)?,
        x_log,
        MapRequest::POINTS,
    );
    let ya = axis(
        y,
        y_from,
        y_to,
        size("y_points", y_points, 1)?,
        y_log,
        MapRequest::POINTS,
    );
    let mut r = MapRequest::new(s, &xa, &ya).map_err(app_error)?;
    r.counted = counts;
    let doc = interruptible(py, move |w| run_map(&r, w))?;
    let d = PyDict::new(py);
    d.set_item("model", &doc.model)?;
    d.set_item("params", to_py(py, &doc.params)?)?;
    d.set_item("symbols", to_py(py, &doc.symbols)?)?;
    d.set_item("x", &doc.x.name)?;
    d.set_item("y", &doc.y.name)?;
    array(py, &d, "x_values", doc.x.values.clone())?;
    array(py, &d, "y_values", doc.y.values.clone())?;
    d.set_item("x_spacing", doc.x.spacing.name())?;
    d.set_item("y_spacing", doc.y.spacing.name())?;
    let grid = |f: &dyn Fn(&sailstab_app::map::Cell) -> f64| -> PyResult<Bound<'py, PyAny>> {
        let rows: Vec<Vec<f64>> = doc.grid.iter().map(|r| r.iter().map(f).collect()).collect();
        Ok(PyArray2::from_vec2(py, &rows)
            .map_err(|e| NumericalError::new_err(e.to_string()))?
            .into_any())
    };
    let opt = |v: Option<f64>| v.unwrap_or(f64::NAN);
    d.set_item("spectral_abscissa", grid(&|c| c.abscissa)?)?;
    let count = |v: Option<usize>| v.map_or(f64::NAN, |v| v as f64);
    d.set_item("unstable_roots", grid(&|c| count(c.unstable))?)?;
    d.set_item("axis_roots", grid(&|c| count(c.axis))?)?;
    d.set_item("phi_min_printed", grid(&|c| opt(c.phi_min))?)?;
    d.set_item("k_min_printed", grid(&|c| opt(c.k_min))?)?;
    d.set_item("phi_min", grid(&|c| opt(c.resolved_phi_min))?)?;
    d.set_item("k_min", grid(&|c| opt(c.resolved_k_min))?)?;
    d.set_item("failed", to_py(py, &doc.failed)?)?;
    Ok(d)
}

/// locate_ep(*, model=None, preset=None, design=None, design_route=None, **params) -> dict
///
/// Every exceptional point in Γ > 0 at once, as `sailstab locate ep
/// --json` gives them. Keys: model, params, points [{gamma, lambda
/// (complex128), radius, kind, residual}], crossings (the same).
#[pyfunction]
#[pyo3(signature = (*, model=None, preset=None, design=None, design_route=None, **params))]
fn locate_ep<'py>(
    py: Python<'py>,
    model: Option<&str>,
    preset: Option<&str>,
    design: Option<&Bound<'py, PyAny>>,
    design_route: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let r = EpRequest {
        sail: sail("locate_ep", model, preset, design, design_route, params)?,
    };
    let doc = interruptible(py, move |_| ep(&r))?;
    to_py(py, &doc)
}

/// locate_ep_curve(*, x=None, x_from, x_to, points=None, log=False,
/// model=None, preset=None, design=None, design_route=None, **params) -> dict
///
/// The exceptional points in Γ as another parameter (k_ratio by default)
/// runs from x_from to x_to (21 points by default), as `sailstab locate
/// ep-curve --json` gives them. Keys: model, x, curve [a row per value],
/// points [every exceptional point with its row's values].
#[pyfunction]
#[pyo3(signature = (*, x_from, x_to, x=None, points=None, log=false, model=None, preset=None, design=None, design_route=None, **params))]
#[allow(clippy::too_many_arguments)]
fn locate_ep_curve<'py>(
    py: Python<'py>,
    x_from: f64,
    x_to: f64,
    x: Option<&str>,
    points: Option<&Bound<'py, PyAny>>,
    log: bool,
    model: Option<&str>,
    preset: Option<&str>,
    design: Option<&Bound<'py, PyAny>>,
    design_route: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let s = sail(
        "locate_ep_curve",
        model,
        preset,
        design,
        design_route,
        params,
    )?;
    let xa = axis(
        x.unwrap_or(EpCurveRequest::X),
        x_from,
        x_to,
        size("points", points, 1)?,
        log,
        EpCurveRequest::POINTS,
    );
    let r = EpCurveRequest::new(s, &xa).map_err(app_error_as(CURVE))?;
    let doc = interruptible(py, move |w| ep_curve(&r, w))?;
    to_py(py, &doc)
}

/// locate_coalescence(*, near_k_ratio=None, near_k=None, near_gamma=None,
/// model=None, preset=None, design=None, design_route=None, **params) -> dict
///
/// A coalescence point (a complex double root in the (k, Γ) plane) by
/// Newton, as `sailstab locate coalescence --json` gives it. Keys: model,
/// params, k, k_ratio, gamma, lambda (complex128), residual, iterations,
/// start {k, gamma, lambda}, cluster {re, im, radius, multiplicity},
/// double_root_confirmed.
#[pyfunction]
#[pyo3(signature = (*, near_k_ratio=None, near_k=None, near_gamma=None, model=None, preset=None, design=None, design_route=None, **params))]
#[allow(clippy::too_many_arguments)]
fn locate_coalescence<'py>(
    py: Python<'py>,
    near_k_ratio: Option<f64>,
    near_k: Option<f64>,
    near_gamma: Option<f64>,
    model: Option<&str>,
    preset: Option<&str>,
    design: Option<&Bound<'py, PyAny>>,
    design_route: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let s = sail(
        "locate_coalescence",
        model,
        preset,
        design,
        design_route,
        params,
    )?;
    let r = CoalescenceRequest::new(s, near_k, near_k_ratio, near_gamma).map_err(app_error)?;
    let doc = interruptible(py, move |_| coalescence(&r))?;
    to_py(py, &doc)
}

/// check(*, samples=None, seed=None) -> dict
///
/// Every printed item of the paper against first principles, as
/// `sailstab check --json` gives it (12 samples, seed 20261213 by
/// default). Keys: checks [{name, source, status, max_rel_diff,
/// worst_point, criterion, note}], summary {agrees, disagrees}.
#[pyfunction]
#[pyo3(signature = (*, samples=None, seed=None))]
fn check<'py>(
    py: Python<'py>,
    samples: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let seed = size("seed", seed, 0)?.map(|s| s as u64);
    let r = CheckRequest::new(size("samples", samples, 1)?, seed).map_err(app_error)?;
    let doc = interruptible(py, move |w| run_check(&r, w))?;
    to_py(py, &doc)
}

/// design_check(file, **params) -> dict
///
/// A design file parsed, validated and summarised at the values given, as
/// `sailstab design check --json` gives it. Keys: file, name,
/// description, units, coordinates, parameters, masses, mirrors, forces,
/// generalised_forces, dissipated_power, conditions, start,
/// at_equilibrium, boundaries, eig (as eig's JSON).
#[pyfunction]
#[pyo3(signature = (file, **params))]
fn design_check<'py>(
    py: Python<'py>,
    file: &Bound<'py, PyAny>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let path: PathBuf = file
        .extract()
        .map_err(|_| type_error("file: expected a path (a str or an os.PathLike)"))?;
    let mut given = Vec::new();
    if let Some(params) = params {
        for (k, v) in params.iter() {
            let key: String = k.extract()?;
            given.push((key.clone(), number(&key, &v)?));
        }
    }
    let r = DesignCheckRequest::new(path, given).map_err(app_error)?;
    let doc = interruptible(py, move |_| run_design_check(&r))?;
    to_py(py, &doc)
}

/// ensemble(*, vary=None, values=None, ranges=None, ic=None,
/// ic_points=None, ic_max=None, t_end=None, rtol=None, atol=None,
/// max_steps=None, model=None, preset=None, design=None, design_route=None, **params) -> dict
///
/// The Sec. VI ensemble (the paper's design by default: 84,035
/// trajectories, minutes on a laptop), as `sailstab ensemble --json`
/// gives it. `vary`: a name or a list of names; `ranges`: {name: (from,
/// to) or (from, to, "log")}. Defaults: the paper's five parameters, 7
/// values each, ic x, theta, vx, vtheta with 7 points up to 0.15, t_end
/// 1000.
///
/// Keys: settings, quantities, groups [{vary, index, value, params,
/// trajectories, outcomes, flags, rhs_evaluations, stats}] (as the CLI's
/// JSON), and statistics: {vary, index, value (arrays over the groups),
/// QUANTITY: {p5, p25, p50, p75, p95, count, flagged, undefined: arrays
/// over the groups, NaN where undefined}}.
#[pyfunction]
#[pyo3(signature = (*, vary=None, values=None, ranges=None, ic=None, ic_points=None, ic_max=None, t_end=None, rtol=None, atol=None, max_steps=None, model=None, preset=None, design=None, design_route=None, **params))]
#[allow(clippy::too_many_arguments)]
fn ensemble<'py>(
    py: Python<'py>,
    vary: Option<&Bound<'py, PyAny>>,
    values: Option<&Bound<'py, PyAny>>,
    ranges: Option<&Bound<'py, PyDict>>,
    ic: Option<&Bound<'py, PyAny>>,
    ic_points: Option<&Bound<'py, PyAny>>,
    ic_max: Option<f64>,
    t_end: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    max_steps: Option<&Bound<'py, PyAny>>,
    model: Option<&str>,
    preset: Option<&str>,
    design: Option<&Bound<'py, PyAny>>,
    design_route: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = sail("ensemble", model, preset, design, design_route, params)?;
    let range_list = range_dict("ranges", ranges)?;
    let options = EnsembleOptions {
        vary: vary
            .filter(|v| !v.is_none())
            .map(|v| names("vary", v))
            .transpose()?,
        values: size("values", values, 1)?,
        ranges: range_list,
        ic: ic
            .filter(|v| !v.is_none())
            .map(|v| names("ic", v))
            .transpose()?,
        ic_points: size("ic_points", ic_points, 1)?,
        ic_max,
        t_end,
        integrator: integrator(rtol, atol, max_steps)?,
    };
    let r = EnsembleRequest::new(s, &options).map_err(app_error)?;
    let doc = interruptible(py, move |w| run_ensemble(&r, w))?;
    let d = dict(to_py(py, &doc)?)?;
    let groups = &doc.0.groups;
    let st = PyDict::new(py);
    st.set_item(
        "vary",
        groups.iter().map(|g| g.vary.clone()).collect::<Vec<_>>(),
    )?;
    st.set_item(
        "index",
        groups
            .iter()
            .map(|g| g.index)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    array(py, &st, "value", groups.iter().map(|g| g.value).collect())?;
    for q in &doc.0.quantities {
        let per = PyDict::new(py);
        let col = |f: &dyn Fn(&sailstab_sim::ensemble::Stat) -> Option<f64>| -> Vec<f64> {
            groups
                .iter()
                .map(|g| g.stats.get(q).and_then(f).unwrap_or(f64::NAN))
                .collect()
        };
        array(py, &per, "p5", col(&|s| s.p5))?;
        array(py, &per, "p25", col(&|s| s.p25))?;
        array(py, &per, "p50", col(&|s| s.p50))?;
        array(py, &per, "p75", col(&|s| s.p75))?;
        array(py, &per, "p95", col(&|s| s.p95))?;
        array(py, &per, "count", col(&|s| Some(s.count as f64)))?;
        array(py, &per, "flagged", col(&|s| Some(s.flagged as f64)))?;
        array(py, &per, "undefined", col(&|s| Some(s.undefined as f64)))?;
        st.set_item(q, per)?;
    }
    d.set_item("statistics", st)?;
    Ok(d)
}

/// optimize(*, vary, maximize=False, objective="spectral_abscissa",
/// starts=None, seed=None, tol=None, model=None, preset=None, design=None, design_route=None,
/// **params) -> dict
///
/// The point of a box where the decay is fastest (the least spectral
/// abscissa), or with maximize=True slowest (the worst case over a
/// tolerance box), as `sailstab optimize --json` gives it. `vary`:
/// {name: (lo, hi)} or {name: (lo, hi, "log")}, any parameter of the sail.
/// Defaults: 16 starts per varied parameter, seed 1, tol 1e-10 (relative,
/// on each varied parameter).
///
/// Keys: every key of the CLI's JSON: optimum {params {name: value},
/// value, radius, spread {name: relative}, agreeing_starts}, eigenvalues
/// (complex128 array, clusters repeated by multiplicity), radii,
/// multiplicities, active_modes (list of complex128), event (None,
/// "exceptional_point" or "coalescence"), event_point, events_unchecked,
/// verdict, verdict_basis, termination, evaluations, failed_evaluations,
/// first_failure, starts [{origin, from, params, value, evaluations,
/// restarts, termination}], scan {points, best, value}, model, params,
/// symbols, objective, sense, seed, tol, vary.
#[pyfunction]
#[pyo3(signature = (*, vary, maximize=false, objective="spectral_abscissa", starts=None, seed=None, tol=None, model=None, preset=None, design=None, design_route=None, **params))]
#[allow(clippy::too_many_arguments)]
fn optimize<'py>(
    py: Python<'py>,
    vary: &Bound<'py, PyAny>,
    maximize: bool,
    objective: &str,
    starts: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    tol: Option<f64>,
    model: Option<&str>,
    preset: Option<&str>,
    design: Option<&Bound<'py, PyAny>>,
    design_route: Option<&str>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = sail("optimize", model, preset, design, design_route, params)?;
    let vary = vary
        .cast::<PyDict>()
        .map_err(|_| type_error("vary: expected a dict {name: (lo, hi) or (lo, hi, \"log\")}"))?;
    let objective = match objective {
        "spectral_abscissa" => Objective::SpectralAbscissa,
        other => {
            return Err(value_error(format!(
                "objective: '{other}' is not one of: spectral_abscissa"
            )))
        }
    };
    let seed = match seed.filter(|v| !v.is_none()) {
        None => None,
        Some(v) => Some(
            v.extract::<u64>()
                .map_err(|_| value_error("seed: expected a whole number from 0 to 2**64 - 1"))?,
        ),
    };
    let options = OptimizeOptions {
        sense: if maximize {
            Sense::Maximize
        } else {
            Sense::Minimize
        },
        objective,
        starts: size("starts", starts, 1)?,
        seed,
        tol,
    };
    let r =
        OptimizeRequest::new(s, &range_dict("vary", Some(vary))?, &options).map_err(app_error)?;
    let doc = interruptible(py, move |w| run_optimize(&r, w))?;
    let d = dict(to_py(py, &doc)?)?;
    set_eigenvalues(py, &d, &doc.eigenvalues)?;
    Ok(d)
}

/// Linear and nonlinear stability analysis of laser-driven light sails with
/// damped internal degrees of freedom (Rafat et al.): eig, roots, table,
/// trace, map, locate_ep, locate_ep_curve, locate_coalescence, check,
/// design_check, simulate, ensemble, optimize; NumericalError for failed
/// computations.
#[pymodule]
fn sailstab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("NumericalError", m.py().get_type::<NumericalError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    let functions = [
        wrap_pyfunction!(eig, m)?,
        wrap_pyfunction!(roots, m)?,
        wrap_pyfunction!(table, m)?,
        wrap_pyfunction!(trace, m)?,
        wrap_pyfunction!(map, m)?,
        wrap_pyfunction!(locate_ep, m)?,
        wrap_pyfunction!(locate_ep_curve, m)?,
        wrap_pyfunction!(locate_coalescence, m)?,
        wrap_pyfunction!(check, m)?,
        wrap_pyfunction!(design_check, m)?,
        wrap_pyfunction!(simulate, m)?,
        wrap_pyfunction!(ensemble, m)?,
        wrap_pyfunction!(optimize, m)?,
    ];
    // `__version__` among the names the package's `from .sailstab import *`
    // takes (maturin's wrapper beside the stubs).
    let mut all = vec!["NumericalError".to_string(), "__version__".to_string()];
    for f in functions {
        all.push(f.getattr("__name__")?.extract::<String>()?);
        m.add_function(f)?;
    }
    m.add("__all__", all)?;
    Ok(())
}
