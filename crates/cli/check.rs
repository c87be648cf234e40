//! `sailstab check`: the paper's printed items against first principles
//! ([`sailstab_check`]). Exit status 0 whatever the findings (a disagreement
//! is a finding); with `--strict`, 1 if any item disagrees. The report is
//! written before a strict failure is reported, so the findings are seen.

use crate::args::CheckArgs;
use crate::error::CliError;
use crate::output::{emit, Format, Report};
use sailstab_check::{run as run_checks, to_json, to_markdown, to_table, Check, Settings};
use serde::{Serialize, Serializer};
use std::fmt;
use std::io::Write;

/// The report of `sailstab check`: `{"checks": […], "summary": {"agrees",
/// "disagrees"}}` in JSON.
pub struct CheckReport(pub Vec<Check>);

impl Serialize for CheckReport {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        to_json(&self.0).serialize(s)
    }
}

impl fmt::Display for CheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&to_table(&self.0))
    }
}

impl Report for CheckReport {
    const FORMATS: &'static [Format] = &[Format::Text, Format::Json, Format::Markdown];

    fn write_markdown(&self, w: &mut dyn Write) -> std::io::Result<()> {
        w.write_all(to_markdown(&self.0).as_bytes())
    }
}

/// Runs `sailstab check`.
pub fn run(a: &CheckArgs) -> Result<(), CliError> {
    let mut out = a.out.clone();
    if a.markdown {
        out.format = Some(Format::Markdown);
    }
    let (format, sink) = out.prepare::<CheckReport>("check")?;
    if a.samples == 0 {
        return Err(CliError::Usage("--samples must be at least 1".into()));
    }
    let checks = run_checks(&Settings {
        samples: a.samples,
        seed: a.seed,
    });
    let disagree = checks.iter().filter(|c| !c.agrees()).count();
    emit(&CheckReport(checks), format, sink)?;
    if a.strict && disagree > 0 {
        return Err(CliError::Numerical(format!(
            "{disagree} printed items disagree with first principles (--strict)"
        )));
    }
    Ok(())
}
