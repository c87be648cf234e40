//! Integration tests of the `sailstab` binary (one test binary, modules per
//! command, as ripgrep does).

mod util;

mod bad_input;
mod build;
mod check;
mod designs;
mod docs;
mod dynamics;
mod eig;
mod figures;
mod gallery;
mod help;
mod locate;
mod map;
mod optimize;
mod output;
mod plot;
mod roots;
mod sail_roots;
mod table;
mod trace;
mod units;
