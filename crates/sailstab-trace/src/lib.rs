//! Eigenvalue branches along parameter sweeps. Knows polynomials' roots, not
//! sails: the caller supplies the roots at each parameter value.

pub mod coalescence;
pub mod events;
pub mod hungarian;
pub mod track;
