//! Sail designs read from files (a format of formulas for masses,
//! positions, mirrors and forces): [`expr`], the formula language, parsed
//! once and evaluated over any scalar so that derivatives stay exact;
//! [`file`], the TOML file and the engine geometry it describes;
//! [`sail`], a design at a parameter point as one sail of any size;
//! [`compiled`], the fast route: the equations written out once on an
//! expression graph with shared subexpressions and exact symbolic
//! derivatives ([`graph`]), run as register programs ([`program`]).

pub mod any;
pub mod compiled;
pub mod expr;
pub mod file;
pub mod functions;
pub mod graph;
#[cfg(target_arch = "x86_64")]
pub mod native;
pub mod program;
pub mod sail;
pub mod table;
