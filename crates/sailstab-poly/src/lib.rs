//! Real polynomials: roots with guaranteed inclusion radii, Routh–Hurwitz and
//! stability classification. Knows nothing about sails.
//!
//! - [`roots`]: every root with a guaranteed radius, by a readable
//!   reference route or the fast kernels ([`roots::RootParams`]).
//! - [`verdict`]: stability from the discs, confirmed by Routh's table,
//!   the Hurwitz determinants and Liénard–Chipart.
//! - `simd` (private): the lane layout and the degree cap the fast kernels
//!   share.
//! - [`pencil`], [`jet`]: double roots of affine families and polynomials
//!   with parameter derivatives; [`balance`]: matrix balancing.
//!
//! Coefficient order, everywhere in this crate: descending powers, leading
//! coefficient first (`[1, 0, -2]` is λ² − 2).
//!
//! ```
//! use sailstab_poly::poly::Poly;
//! let roots = Poly::new(&[1.0, 0.0, -2.0])?.roots()?;
//! assert_eq!(roots.roots.len(), 2);
//! for r in &roots.roots {
//!     // √2 lies within the reported radius of the first root.
//!     assert!(r.radius < 1e-14 && (r.re.abs() - 2f64.sqrt()).abs() <= r.radius.max(1e-16));
//! }
//! # Ok::<(), sailstab_poly::error::PolyError>(())
//! ```

pub mod balance;
pub mod ball;
pub mod error;
pub mod jet;
pub mod pencil;
pub mod poly;
pub mod roots;
mod simd;
#[cfg(test)]
mod testing;
pub mod verdict;
