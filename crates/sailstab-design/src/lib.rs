//! Sail designs read from files (a format of formulas for masses,
//! positions, mirrors and forces): [`expr`], the formula language, parsed
//! once and evaluated over any scalar so that derivatives stay exact;
//! [`file`], the TOML file and the engine geometry it describes
//! ([`conditioning`], how well its mass matrix is conditioned);
//! [`compiled`], the fast route: the equations written out once on an
//! expression graph with shared subexpressions and exact symbolic
//! derivatives ([`graph`]), run as register programs ([`program`]), as
//! x86-64 machine code where it can be had ([`native`]); [`table`], a
//! mirror's response from a CSV table; [`functions`], the formulas'
//! functions in one table. Sails built on it, of any kind, are
//! `sailstab-sails`'.

pub mod compiled;
pub mod conditioning;
pub mod expr;
pub mod file;
pub mod functions;
pub mod graph;
#[cfg(target_arch = "x86_64")]
pub mod native;
pub mod program;
pub mod table;
