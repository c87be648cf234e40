//! The command line's computations and typed reports, as a library: the
//! `sailstab` binary (`main.rs`) parses its arguments and calls these; the
//! Python module calls the same ones, so that both give the same values.
//! Each command's module builds its report from the libraries; `output`
//! writes it.

pub mod args;
pub mod check;
pub mod coalescence;
pub mod design;
pub mod eig;
pub mod ensemble;
pub mod error;
pub mod locate;
pub mod map;
pub mod output;
pub mod plot;
pub mod report;
pub mod roots;
pub mod sail;
pub mod simulate;
pub mod sweep;
pub mod table;
pub mod trace;
