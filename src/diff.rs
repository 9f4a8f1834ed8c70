//! `sluice profile-diff A.json B.json`: two profiles side by side.

use std::path::Path;

use sluice_profiling::{Report, diff_table};

use crate::CliError;
use crate::cli::DiffArgs;

fn load(path: &Path) -> Result<Report, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::Usage(format!("{}: {e}", path.display())))?;
    Report::from_json(&text).map_err(|e| {
        CliError::Usage(format!(
            "{}:{}:{}: not a Sluice profile.json: {e}",
            path.display(),
            e.line(),
            e.column()
        ))
    })
}

pub fn profile_diff(args: &DiffArgs) -> Result<(), CliError> {
    let a = load(&args.a)?;
    let b = load(&args.b)?;
    print!(
        "{}",
        diff_table(
            &a,
            &b,
            &args.a.display().to_string(),
            &args.b.display().to_string()
        )
    );
    Ok(())
}
