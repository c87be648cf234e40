//! Light-sail models of Rafat et al., "Self-stabilization of light sails by
//! damped internal degrees of freedom" (`../shared/paper`): the simple rigid
//! sail, the Moveable Mass (MM) sail and the Moving Arms (MA) sail.
//!
//! Data flows one way: parameters → equations of motion dz/dt = f(z; p),
//! written once over a generic scalar ([`sail::Scalar`]) → relative
//! equilibrium by Newton ([`equilibrium`]) → exact Jacobian by forward-mode
//! automatic differentiation ([`jacobian`]) → characteristic polynomial by
//! Hessenberg reduction and La Budde's recursion ([`charpoly`]), with the
//! trivial λ² of the cyclic y split off exactly ([`linearise`]).
//!
//! Every closed form of the paper is here twice where it matters: the
//! first-principles expression the library uses and the printed one
//! (`*_printed`), kept verbatim for the checker; `docs/errata.md` lists where
//! they differ.
//!
//! ```
//! use sailstab_model::{linearise::linearise, mm::{MmSail, MmSpec}};
//! let sail = MmSail::new(MmSpec::default().resolve()?);  // the paper's Sec. VI defaults
//! let lin = linearise(&sail)?;
//! assert_eq!(lin.char_poly.len(), 7);               // monic, degree 6
//! # Ok::<(), sailstab_model::error::ModelError>(())
//! ```

pub mod catalog;
pub mod charpoly;
pub mod dalembert;
pub mod enclosure;
pub mod equilibrium;
pub mod error;
pub mod geometry;
pub mod grid;
pub mod jacobian;
pub mod linearise;
pub mod ma;
pub mod mm;
pub mod modes;
pub mod nominal;
pub mod parametric;
pub mod params;
pub mod presets;
pub mod sail;
pub mod simple;
