//! Long work as the front ends see it: progress reported to whoever shows
//! it ([`Progress`]: a bar on the command line's terminal, nothing in
//! Python) and a flag that stops it ([`Work::cancel`]: Ctrl-C in Python,
//! checked between points of a sweep and between trajectories, so that a
//! long call stops within a fraction of a second).
//!
//! The layer decides what is long (sweeps and maps of [`LONG`] points or
//! more, every ensemble); a front end shows every bar it is given.

use crate::error::AppError;
use std::sync::atomic::{AtomicBool, Ordering};

/// Sweeps and maps of this many points or more report their progress.
pub const LONG: usize = 10_000;

/// The most points a sweep, a map or a time series may have: each holds
/// its results in memory (a table's point about 200 bytes), so 10⁷ is a
/// few GB at most.
pub const MAX_POINTS: usize = 10_000_000;

/// The most trajectories an ensemble may have (each record about 300
/// bytes; the paper's has 84,035).
pub const MAX_TRAJECTORIES: usize = 10_000_000;

/// The refusal of a count over its limit, before anything is allocated:
/// `what` as the user gave it, `n` the count it makes, `bytes` the memory
/// one item would need.
pub fn too_many(what: &str, n: u128, max: usize, bytes: u128) -> AppError {
    let gb = n.saturating_mul(bytes) as f64 / 1e9;
    AppError::Usage(format!(
        "{what}: {n} is more than the {max} allowed (it would need about {gb:.3e} GB)"
    ))
}

/// Receives the progress of one piece of long work.
pub trait Progress: Sync {
    /// The work has `len` steps of the kind `unit` (`points`,
    /// `trajectories`), `done` of them done already (a resumed run).
    fn start(&self, len: u64, done: u64, unit: &'static str);
    /// `n` more steps are done (from any thread).
    fn advance(&self, n: u64);
    /// The work has ended, done or not.
    fn finish(&self);
}

/// A progress that shows nothing.
pub struct Silent;

impl Progress for Silent {
    fn start(&self, _: u64, _: u64, _: &'static str) {}
    fn advance(&self, _: u64) {}
    fn finish(&self) {}
}

/// How a command's long work is watched and stopped.
pub struct Work<'a> {
    pub progress: &'a dyn Progress,
    pub cancel: &'a AtomicBool,
}

static NEVER: AtomicBool = AtomicBool::new(false);

impl Work<'static> {
    /// No progress shown, never cancelled.
    pub fn quiet() -> Work<'static> {
        Work {
            progress: &Silent,
            cancel: &NEVER,
        }
    }
}

impl Work<'_> {
    /// An error if the caller asked the work to stop.
    pub fn check(&self) -> Result<(), AppError> {
        if self.cancel.load(Ordering::Relaxed) {
            Err(AppError::Cancelled)
        } else {
            Ok(())
        }
    }

    /// Whether the caller asked the work to stop.
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// Starts a bar for `len` steps if the work is long ([`LONG`]); the
    /// guard ends it when dropped.
    pub fn steps(&self, len: usize, unit: &'static str) -> Steps<'_> {
        let shown = len >= LONG;
        if shown {
            self.progress.start(len as u64, 0, unit);
        }
        Steps {
            progress: shown.then_some(self.progress),
        }
    }

    /// Starts a bar for `len` steps, `done` of them done already, however
    /// few (an ensemble's trajectories are each long).
    pub fn resumed(&self, len: usize, done: usize, unit: &'static str) -> Steps<'_> {
        self.progress.start(len as u64, done as u64, unit);
        Steps {
            progress: Some(self.progress),
        }
    }
}

/// A bar in progress: [`Steps::advance`] moves it, dropping it ends it.
pub struct Steps<'a> {
    progress: Option<&'a dyn Progress>,
}

impl Steps<'_> {
    pub fn advance(&self, n: usize) {
        if let Some(p) = self.progress {
            p.advance(n as u64);
        }
    }
}

impl Drop for Steps<'_> {
    fn drop(&mut self) {
        if let Some(p) = self.progress {
            p.finish();
        }
    }
}
