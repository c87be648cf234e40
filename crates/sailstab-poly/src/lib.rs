//! Real polynomials and stability criteria. Knows nothing about sails.
//!
//! Coefficient order, everywhere in this crate: descending powers, leading
//! coefficient first (`[1, 0, -2]` is λ² − 2).

pub mod hurwitz;
