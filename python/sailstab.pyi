"""Linear and nonlinear stability analysis of laser-driven light sails with
damped internal degrees of freedom (Rafat et al.), with numpy arrays in and
out. Parameters are keyword arguments with the CLI's names and defaults:
delta0, epsilon, phi | phi_ratio, k | k_ratio, gamma, alpha0. Every function
that takes a sail also takes design="FILE" (a design file, docs/designs.md)
in place of model, with the design's parameters as keywords."""

from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt

class NumericalError(RuntimeError):
    """A computation failed on valid input (no convergence, a non-finite value)."""

def eig(
    model: Optional[str] = None, preset: Optional[str] = None,
    design: Optional[str] = None, **params: float
) -> dict[str, Any]:
    """Linearise a sail about its equilibrium, as `sailstab eig` does.

    Keys: model, params, state_names, equilibrium, jacobian (2-D),
    char_poly (monic non-trivial factor, descending powers), eigenvalues
    (complex), radii, multiplicities, stability, routh_hurwitz {rhp,
    imag_axis, lhp}, spectral_abscissa, trivial_zero_roots."""

def roots(
    coeffs: npt.ArrayLike,
) -> tuple[
    npt.NDArray[np.complex128],
    npt.NDArray[np.float64],
    npt.NDArray[np.uint64],
    Union[str, list[str]],
]:
    """Roots with guaranteed inclusion radii, multiplicities and the verdict
    of one polynomial (1-D coefficients, descending powers) or of many (2-D,
    one per row, all of one degree, solved in batches)."""

def simulate(
    init: Optional[dict[str, float]] = None,
    t_end: float = 1000.0,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    samples: int = 10001,
    max_steps: int = 1000000,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[str] = None,
    **params: float,
) -> dict[str, Any]:
    """Integrate the full nonlinear equations from the equilibrium plus the
    offsets `init`, as `sailstab simulate` does (DOP853).

    Keys: outcome, outcome_t, steps, rhs_evaluations, names, t, states
    {name: array}, W_gamma, E_L, r_H (None without heat), peaks {name: (t,
    value)}, damping_time {name: {last_crossing, envelope_fit,
    envelope_crossing, flag}}."""

def table(
    over: str,
    start: float,
    stop: float,
    points: int = 101,
    log: bool = False,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[str] = None,
    **params: float,
) -> dict[str, Any]:
    """Eigenvalues against one swept parameter, every branch tracked, as
    `sailstab table` gives them: over, model, values, branches {lambda1…:
    complex array}, spectral_abscissa."""

def trace(
    over: str,
    start: float,
    stop: float,
    points: int = 101,
    log: bool = False,
    coalescence_distance: float = 0.05,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[str] = None,
    **params: float,
) -> dict[str, Any]:
    """The events along a sweep, as `sailstab trace --json` gives them."""

def locate_ep(
    model: Optional[str] = None, preset: Optional[str] = None,
    design: Optional[str] = None, **params: float
) -> dict[str, Any]:
    """Every exceptional point in Γ > 0, as `sailstab locate ep --json`."""

def locate_coalescence(
    near_k_ratio: Optional[float] = None,
    near_k: Optional[float] = None,
    near_gamma: Optional[float] = None,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[str] = None,
    **params: float,
) -> dict[str, Any]:
    """A coalescence point by Newton, as `sailstab locate coalescence --json`."""

def check(samples: int = 12, seed: int = 20261213) -> dict[str, Any]:
    """The paper's printed items against first principles, as `sailstab check --json`."""

def ensemble(
    vary: Optional[list[str]] = None,
    values: int = 7,
    ranges: Optional[dict[str, tuple[Any, ...]]] = None,
    ic_points: int = 7,
    ic_max: float = 0.15,
    t_end: float = 1000.0,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_steps: int = 1000000,
    model: Optional[str] = None,
    preset: Optional[str] = None,
    design: Optional[str] = None,
    **params: float,
) -> dict[str, Any]:
    """The Sec. VI ensemble, as `sailstab ensemble --json`: {settings, groups}."""
