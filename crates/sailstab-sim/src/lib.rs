//! Time integration of the nonlinear equations of motion (paper Sec. IV–VI):
//! [`dop853`], Dormand and Prince's 8(5,3) pair with Hairer's step-size
//! control and degree-7 dense output, on states of a fixed size on the
//! stack with the right-hand side monomorphised, and runs that never end
//! silently ([`dop853::Outcome`]); [`sail::simulate`] runs any sail of
//! the model crate through it. Knows no command line.

pub mod damping;
pub mod dense;
pub mod dop853;
pub mod ensemble;
pub mod envelope;
pub mod journal;
pub mod sail;
