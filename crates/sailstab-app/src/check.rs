//! `sailstab check`: the paper's printed items against first principles
//! ([`sailstab_check`]). A disagreement is a finding, not an error: the
//! document says how many items disagree, and the front end decides (the
//! command line's `--strict` fails then, after writing the document).
//!
//! JSON: `{"checks": [{"name", "source", "status", "max_rel_diff",
//! "worst_point", "criterion", "note"}], "summary": {"agrees",
//! "disagrees"}}`.

use crate::document::{Document, Format};
use crate::error::{field, usage, AppError};
use crate::work::Work;
use sailstab_check::{run, to_markdown, to_table, Check, Settings};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::io::Write;

/// `sailstab check`: how many random parameter points per item, and the
/// seed of their draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckRequest {
    pub samples: usize,
    pub seed: u64,
}

impl Default for CheckRequest {
    fn default() -> Self {
        let s = Settings::default();
        CheckRequest {
            samples: s.samples,
            seed: s.seed,
        }
    }
}

impl CheckRequest {
    /// The request, the defaults where nothing is given; at least one
    /// sample.
    pub fn new(samples: Option<usize>, seed: Option<u64>) -> Result<Self, AppError> {
        let d = CheckRequest::default();
        let samples = samples.unwrap_or(d.samples);
        if samples == 0 {
            return Err(usage(format!("{} must be at least 1", field("samples"))));
        }
        Ok(CheckRequest {
            samples,
            seed: seed.unwrap_or(d.seed),
        })
    }
}

/// How many items agree and disagree.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub agrees: usize,
    pub disagrees: usize,
}

/// The document of `sailstab check`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckDocument {
    pub checks: Vec<Check>,
    pub summary: Summary,
}

/// Every item, checked.
pub fn check(r: &CheckRequest, work: &Work) -> Result<CheckDocument, AppError> {
    work.check()?;
    let checks = run(&Settings {
        samples: r.samples,
        seed: r.seed,
        stop: Some(work.cancel),
    });
    work.check()?;
    let agrees = checks.iter().filter(|c| c.agrees()).count();
    Ok(CheckDocument {
        summary: Summary {
            agrees,
            disagrees: checks.len() - agrees,
        },
        checks,
    })
}

impl fmt::Display for CheckDocument {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&to_table(&self.checks))
    }
}

impl Document for CheckDocument {
    const FORMATS: &'static [Format] = &[Format::Text, Format::Json, Format::Markdown];

    fn write_markdown(&self, w: &mut dyn Write) -> std::io::Result<()> {
        w.write_all(to_markdown(&self.checks).as_bytes())
    }
}
