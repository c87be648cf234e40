//! Sails of any kind behind one type: [`any`] (a sail's parameters as a
//! user states them, [`any::SailSpec`], over a built-in model's defaults,
//! a preset or a design file; a validated sail, [`any::AnySail`], with its
//! equilibrium, exact Jacobian, characteristic polynomial by an explicit
//! route and its rigorous error bounds) and [`design`] (a design at one
//! parameter point as the d'Alembert engine on its geometry, one variant
//! per number of coordinates).
//!
//! The model crate (`sailstab-model`) holds the built-in sails and the
//! generic routes; the design crate (`sailstab-design`) the formula
//! language, the file and the compiled programs. This crate is where the
//! two meet: every generic route is monomorphised here, once, for every
//! model and every design size.

pub mod any;
pub mod design;
