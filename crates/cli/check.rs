//! `sailstab check`: the paper's printed items against first principles
//! ([`sailstab_check`]). Exit status 0 whatever the findings (a disagreement
//! is a finding); with `--strict`, 1 if any item disagrees. The table is
//! printed before a strict failure is reported, so the findings are seen.

use crate::args::CheckArgs;
use crate::error::CliError;
use sailstab_check::{run as run_checks, to_json, to_markdown, to_table, Settings};

/// Runs `sailstab check`.
pub fn run(a: &CheckArgs) -> Result<String, CliError> {
    if a.samples == 0 {
        return Err(CliError::Usage("--samples must be at least 1".into()));
    }
    let checks = run_checks(&Settings {
        samples: a.samples,
        seed: a.seed,
    });
    let text = if a.json {
        format!("{}\n", to_json(&checks))
    } else if a.markdown {
        to_markdown(&checks)
    } else {
        to_table(&checks)
    };
    let disagree = checks.iter().filter(|c| !c.agrees()).count();
    if a.strict && disagree > 0 {
        crate::write_stdout(&text)?;
        return Err(CliError::Numerical(format!(
            "{disagree} printed items disagree with first principles (--strict)"
        )));
    }
    Ok(text)
}
