"""Linear and nonlinear stability analysis of laser-driven light sails with
damped internal degrees of freedom (Rafat et al.), with numpy arrays in and
out. Each function builds the same typed request as the command of the same
name and returns its document with every key of its --json. Parameters are
keyword arguments with the CLI's names, defaults and rules: delta0, epsilon,
phi | phi_ratio, k | k_ratio, gamma, alpha0, or a design's own. Every
function that takes a sail also takes design=PATH (a design file,
docs/designs.md) in place of model and preset."""

import os
from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = [
    "NumericalError",
    "__version__",
    "eig",
    "roots",
    "table",
    "trace",
    "map",
    "locate_ep",
    "locate_ep_curve",
    "locate_coalescence",
    "check",
    "design_check",
    "simulate",
    "ensemble",
    "optimize",
]

_Path = Union[str, os.PathLike[str]]

class NumericalError(RuntimeError):
    """A computation failed on valid input (no convergence, a non-finite value)."""

def eig(
    *,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[_Path] = None,
    design_route: Optional[str] = None,
    dimensional: bool = False,
    **params: float,
) -> dict[str, Any]:
    """Linearise a sail about its equilibrium, as `sailstab eig --json` does.

    Keys: model, params, equilibrium {state (array), state_names, residual,
    acceleration_y, iterations, paper_point_residual,
    paper_point_is_equilibrium}, jacobian (2-D array), char_poly,
    char_poly_closed_form (arrays or None), coefficient_errors (array of
    rigorous bounds on the analysed coefficients' rounding, covered by the
    radii; None where they could not be bounded), routes_max_rel_diff,
    eigenvalues_of, eigenvalues (complex128 array), radii, multiplicities,
    trivial_zero_roots, stability, verdict_basis, verdict_note (where there
    is one), routh_hurwitz,
    spectral_abscissa {value, radius}, dimensional (with dimensional=True)."""

def roots(coeffs: npt.ArrayLike) -> dict[str, Any]:
    """Roots with guaranteed inclusion radii and the stability verdict of
    one polynomial (1-D coefficients, descending powers) or of many (2-D,
    one per row, all of one degree, solved in parallel batches): the
    document of `sailstab roots --json` (degree, roots, stability,
    verdict_basis, routh_hurwitz, spectral_abscissa), the roots as arrays
    (roots complex128, radii, multiplicities); for a batch every entry an
    array with one row or entry per polynomial. An (n, 1) array is a
    ValueError (a column of coefficients, not n constants)."""

def simulate(
    *,
    init: Optional[dict[str, float]] = None,
    t_end: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    samples: Optional[int] = None,
    max_steps: Optional[int] = None,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[_Path] = None,
    design_route: Optional[str] = None,
    **params: float,
) -> dict[str, Any]:
    """Integrate the full nonlinear equations from the equilibrium plus the
    offsets `init`, as `sailstab simulate --json` does (DOP853). Defaults:
    t_end 1000, rtol 1e-10, atol 1e-12, samples 10001, max_steps 1000000.

    Keys: the CLI's summary (model, params, init, equilibrium, components,
    settings, outcome, outcome_detail, t_end, steps, accepted, rejected,
    rhs_evaluations, peaks, damping_time, heat, acceleration_y, sampling)
    and the time series: names, t, states {name: array}, W_gamma, E_L, r_H
    (arrays, None without heat). Reaching max_steps returns the run so far
    (outcome max_steps_reached) with a RuntimeWarning; fewer than 10
    samples per period of the fastest mode (sampling.per_period) a
    UserWarning."""

def table(
    over: str,
    start: float,
    stop: float,
    *,
    points: Optional[int] = None,
    log: bool = False,
    dimensional: bool = False,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[_Path] = None,
    design_route: Optional[str] = None,
    **params: float,
) -> dict[str, Any]:
    """Eigenvalues against one swept parameter, every branch tracked, as
    `sailstab table --json` gives them (101 points by default).

    Keys: over, spacing, model, params, values (array), branches (complex128
    array, points × branches), labels, spectral_abscissa (array),
    refined_steps, unresolved_steps, failed (the points that could not be
    computed, their values NaN: [{index, value, reason}]), units (with
    dimensional=True)."""

def trace(
    over: str,
    start: float,
    stop: float,
    *,
    points: Optional[int] = None,
    log: bool = False,
    coalescence_distance: Optional[float] = None,
    dimensional: bool = False,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[_Path] = None,
    design_route: Optional[str] = None,
    **params: float,
) -> dict[str, Any]:
    """The events along a sweep, as `sailstab trace --json` gives them.

    Keys: model, params, over, from, to, points, spacing, events (each
    lambda a complex128), units (with dimensional=True)."""

def map(
    x: str,
    x_from: float,
    x_to: float,
    y: str,
    y_from: float,
    y_to: float,
    *,
    x_points: Optional[int] = None,
    y_points: Optional[int] = None,
    x_log: bool = False,
    y_log: bool = False,
    counts: bool = True,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[_Path] = None,
    design_route: Optional[str] = None,
    **params: float,
) -> dict[str, Any]:
    """A stability map over two parameters, as `sailstab map --json` gives it.

    Keys: model, params, x, y, x_values, y_values, x_spacing, y_spacing, and
    2-D arrays spectral_abscissa, unstable_roots, axis_roots,
    phi_min_printed, k_min_printed, phi_min, k_min; failed (the points that
    could not be computed, their abscissa NaN: [{x_index, y_index, reason}]).
    counts=False leaves the counts NaN and skips the coefficient bounds."""

def locate_ep(
    *,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[_Path] = None,
    design_route: Optional[str] = None,
    **params: float,
) -> dict[str, Any]:
    """Every exceptional point in Γ > 0, as `sailstab locate ep --json`.

    Keys: model, params, points, crossings."""

def locate_ep_curve(
    *,
    x_from: float,
    x_to: float,
    x: Optional[str] = None,
    points: Optional[int] = None,
    log: bool = False,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[_Path] = None,
    design_route: Optional[str] = None,
    **params: float,
) -> dict[str, Any]:
    """The exceptional points in Γ along another parameter, as `sailstab
    locate ep-curve --json`.

    Keys: model, x, curve, points."""

def locate_coalescence(
    *,
    near_k_ratio: Optional[float] = None,
    near_k: Optional[float] = None,
    near_gamma: Optional[float] = None,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[_Path] = None,
    design_route: Optional[str] = None,
    **params: float,
) -> dict[str, Any]:
    """A coalescence point by Newton, as `sailstab locate coalescence --json`.

    Keys: model, params, k, k_ratio, gamma, lambda, residual, iterations,
    start, cluster, double_root_confirmed."""

def check(*, samples: Optional[int] = None, seed: Optional[int] = None) -> dict[str, Any]:
    """The paper's printed items against first principles, as `sailstab check --json`.

    Keys: checks, summary."""

def design_check(file: _Path, **params: float) -> dict[str, Any]:
    """A design file checked, as `sailstab design check --json`.

    Keys: file, name, description, units, coordinates, parameters, masses,
    mirrors, forces, generalised_forces, dissipated_power, conditions,
    start, at_equilibrium, boundaries, eig."""

def ensemble(
    *,
    vary: Union[str, list[str], None] = None,
    values: Optional[int] = None,
    ranges: Optional[dict[str, tuple[Any, ...]]] = None,
    ic: Union[str, list[str], None] = None,
    ic_points: Optional[int] = None,
    ic_max: Optional[float] = None,
    t_end: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    max_steps: Optional[int] = None,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[_Path] = None,
    design_route: Optional[str] = None,
    **params: float,
) -> dict[str, Any]:
    """The Sec. VI ensemble, as `sailstab ensemble --json`.

    Keys: settings, quantities, groups, statistics (arrays over the
    groups)."""


def optimize(
    *,
    vary: dict[str, tuple[Any, ...]],
    maximize: bool = False,
    objective: str = "spectral_abscissa",
    starts: Optional[int] = None,
    seed: Optional[int] = None,
    tol: Optional[float] = None,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[_Path] = None,
    design_route: Optional[str] = None,
    **params: float,
) -> dict[str, Any]:
    """The fastest (or, maximize=True, slowest) decay over a box of
    parameters, as `sailstab optimize --json`.

    Keys: optimum {params, value, radius, spread, agreeing_starts},
    eigenvalues (complex128 array), radii, multiplicities, active_modes,
    event, event_point, verdict, termination, evaluations, starts, scan."""
