//! No code: see this package's `Cargo.toml`. Its dependencies ask for the
//! features the whole workspace enables on shared crates, so that the main
//! job, the tests and `pip install ./python` compile them once.
