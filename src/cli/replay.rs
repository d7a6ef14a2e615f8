//! `squirm replay`: the statistics of Sec. III from a run's `run.toml` and log segments alone
//! (checkpoints may be gone), written to DIR/stats or `--out`; `--compare` overlays other runs.

use std::io::IsTerminal;
use std::path::Path;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::config::Config;
use crate::log::{last_logged_step, log_gaps, read_run_log};
use crate::replay::{self, ReplayInput, StatName, TimeWindow};

use super::CliError;
use super::args::ReplayArgs;

/// Read one run folder into replay input, reporting the reader's warnings (torn segments).
fn load_run(dir: &Path) -> Result<ReplayInput, CliError> {
    let run_toml = dir.join("run.toml");
    let text = std::fs::read_to_string(&run_toml)
        .map_err(|e| CliError::Usage(format!("{}: cannot read ({e}); is this a run folder?", run_toml.display())))?;
    let config = Config::from_toml_with_overrides(&text, &[])
        .map_err(|e| CliError::Failure(format!("{}: {e}", run_toml.display())))?;
    let log = read_run_log(dir).map_err(|e| CliError::Failure(e.to_string()))?;
    for warning in &log.warnings {
        eprintln!("warning: {warning}");
    }
    // Only gaps before the newest logged step can be seen from the log alone.
    let gaps = log_gaps(&log, &config, last_logged_step(&log));
    for gap in &gaps {
        eprintln!("warning: {}: {gap}; the statistics leave these steps out", dir.join("log").display());
    }
    Ok(ReplayInput {
        gaps,
        config,
        diagnostics: log.diagnostics,
        particles: log.particles,
        obstacles: log.obstacles,
        fields: log.fields,
    })
}

fn case_name(dir: &Path) -> String {
    dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| dir.display().to_string())
}

pub fn replay(args: ReplayArgs) -> Result<(), CliError> {
    let stats: Vec<StatName> = if args.stats.is_empty() {
        Vec::new()
    } else {
        StatName::parse_list(&args.stats.join(",")).map_err(|e| CliError::Usage(format!("--stats: {e}")))?
    };
    for (flag, value) in [("--from", args.from), ("--to", args.to)] {
        if value.is_some_and(|v| !v.is_finite()) {
            return Err(CliError::Usage(format!("{flag}: must be a finite time")));
        }
    }
    let window = TimeWindow { from: args.from, to: args.to };
    let out_dir = args.out.clone().unwrap_or_else(|| args.dir.join("stats"));
    let progress = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template("{bar:30} {pos}/{len} statistics {elapsed}").expect("static template"),
        );
        bar
    };
    let mut report = |done: usize, total: usize| {
        progress.set_length(total as u64);
        progress.set_position(done as u64);
    };
    let input = load_run(&args.dir)?;
    let failure = |e: replay::ReplayError| match e {
        replay::ReplayError::UnknownStat { .. } | replay::ReplayError::Unavailable { .. } => {
            CliError::Usage(e.to_string())
        }
        other => CliError::Failure(other.to_string()),
    };
    if args.compare.is_empty() {
        let summary = replay::replay(&input, &out_dir, &stats, window, &mut report).map_err(failure)?;
        progress.finish_and_clear();
        if !args.quiet {
            eprintln!("{}: {} statistics written", out_dir.display(), summary.stats.len());
        }
    } else {
        let mut inputs = vec![(case_name(&args.dir), input)];
        for other in &args.compare {
            inputs.push((case_name(other), load_run(other)?));
        }
        replay::compare(&inputs, &out_dir, &stats, window, &mut report).map_err(failure)?;
        progress.finish_and_clear();
        if !args.quiet {
            eprintln!("{}: comparison of {} runs written", out_dir.display(), inputs.len());
        }
    }
    Ok(())
}
