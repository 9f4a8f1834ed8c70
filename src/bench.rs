use std::process::Command;

use crate::CliError;
use crate::cli::BenchArgs;

/// `sluice bench`: one child process per thread count, so each peak-memory figure is
/// that run's alone.
pub fn bench(args: &BenchArgs) -> Result<(), CliError> {
    let exe = std::env::current_exe().map_err(|e| CliError::Other(e.to_string()))?;
    let mut results = Vec::new();
    println!(
        "| threads | particles | steps | wall s | steps/s | PIPS | peak MB | bytes/particle |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for &threads in &args.threads {
        let mut cmd = Command::new(&exe);
        cmd.arg("run")
            .arg(&args.scene.scene)
            .args(["--no-output", "--json"])
            .arg(format!("--end-time={}", args.end_time))
            .arg(format!("--threads={threads}"));
        if let Some(backend) = &args.scene.backend {
            cmd.arg(format!("--backend={backend}"));
        }
        if let Some(dp) = args.scene.dp {
            cmd.arg(format!("--dp={dp}"));
        }
        let out = cmd
            .output()
            .map_err(|e| CliError::Other(format!("cannot start {}: {e}", exe.display())))?;
        if !out.status.success() {
            return Err(CliError::Other(format!(
                "the run with {threads} threads failed: {}",
                String::from_utf8_lossy(&out.stderr).trim()
            )));
        }
        let v: serde_json::Value = serde_json::from_slice(&out.stdout)
            .map_err(|e| CliError::Other(format!("unreadable run summary: {e}")))?;
        let f = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
        println!(
            "| {threads} | {} | {} | {:.1} | {:.2} | {:.3e} | {:.1} | {:.0} |",
            f("fluid") + f("boundary"),
            f("steps"),
            f("wall_s"),
            f("steps_per_s"),
            f("pips"),
            f("peak_rss_bytes") / 1e6,
            f("bytes_per_particle"),
        );
        results.push(v);
    }
    if let Some(path) = &args.json {
        let text =
            serde_json::to_string_pretty(&results).map_err(|e| CliError::Other(e.to_string()))?;
        std::fs::write(path, text)
            .map_err(|e| CliError::Other(format!("{}: {e}", path.display())))?;
    }
    Ok(())
}
