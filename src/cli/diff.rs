//! `squirm diff A B [--tolerance REL] [--json]`: where two run folders, checkpoints or log
//! segments part. One line per finding on stdout and a one-line verdict last (or one JSON
//! document); exit 0 when they agree (bitwise, or within the tolerance), 1 when they differ, 2
//! on bad usage. Readers' warnings go to stderr.

use std::io::Write;

use serde::Serialize;

use crate::diff::{self, CheckpointDiff, DiffError, LogDiff, QuantitySummary, Report, Tolerance};

use super::CliError;
use super::args::DiffArgs;

pub fn diff(args: DiffArgs) -> Result<(), CliError> {
    let tolerance = match &args.tolerance {
        None => Tolerance::BITWISE,
        Some(text) => text.trim().parse::<f64>().ok().and_then(Tolerance::relative).ok_or_else(|| {
            CliError::Usage(format!("--tolerance: `{text}` is not a relative tolerance (a number >= 0, e.g. 1e-12)"))
        })?,
    };
    let report = diff::diff(&args.a, &args.b, tolerance).map_err(|e| match e {
        DiffError::Usage(message) => CliError::Usage(message),
        DiffError::Unreadable(message) => CliError::Failure(message),
    })?;
    for warning in &report.warnings {
        eprintln!("warning: {warning}");
    }
    let verdict = verdict(&report);
    let mut out = String::new();
    if args.json {
        #[derive(Serialize)]
        struct Document<'a> {
            identical: bool,
            verdict: &'a str,
            #[serde(flatten)]
            report: &'a Report,
        }
        let document = Document { identical: !report.differs(), verdict: &verdict, report: &report };
        out = serde_json::to_string_pretty(&document).expect("the report serializes");
        out.push('\n');
    } else {
        for line in findings(&report) {
            out.push_str(&line);
            out.push('\n');
        }
        out.push_str(&verdict);
        out.push('\n');
    }
    // `squirm diff A B | head` closes the pipe early: the exit code still tells the verdict.
    match std::io::stdout().lock().write_all(out.as_bytes()) {
        Err(error) if error.kind() != std::io::ErrorKind::BrokenPipe => {
            return Err(CliError::Failure(format!("cannot write the report to stdout: {error}")));
        }
        _ => {}
    }
    if report.differs() { Err(CliError::Differs) } else { Ok(()) }
}

/// One line per finding, in report order.
fn findings(report: &Report) -> Vec<String> {
    let mut lines = Vec::new();
    for key in &report.config {
        let side = |value: &Option<String>| value.clone().unwrap_or_else(|| "(absent)".into());
        let within = if key.within_tolerance { " (within tolerance)" } else { "" };
        lines.push(format!("config: {}: {} vs {}{within}", key.key, side(&key.a), side(&key.b)));
    }
    if let Some([a, b]) = &report.config_hashes {
        lines.push(format!("config: the checkpoints' configuration hashes differ: {a} vs {b}"));
    }
    if let Some(log) = &report.log {
        log_findings(log, &mut lines);
    }
    if let Some(steps) = &report.checkpoint_steps {
        let list = |steps: &[u64]| steps.iter().map(u64::to_string).collect::<Vec<_>>().join(", ");
        if !steps.only_in_a.is_empty() {
            lines.push(format!("checkpoint: steps only in A (not compared): {}", list(&steps.only_in_a)));
        }
        if !steps.only_in_b.is_empty() {
            lines.push(format!("checkpoint: steps only in B (not compared): {}", list(&steps.only_in_b)));
        }
        if steps.compared.is_none() {
            lines.push("checkpoint: no step with a checkpoint in both runs (none compared)".into());
        }
    }
    if let Some(checkpoint) = &report.checkpoint {
        checkpoint_findings(checkpoint, &mut lines);
    }
    lines
}

fn log_findings(log: &LogDiff, lines: &mut Vec<String>) {
    if let Some(first) = &log.first {
        lines.push(format!("log: first difference: {} {} at {}", first.channel, first.quantity, first.instance));
    }
    for channel in &log.channels {
        let bitwise = channel.quantities.iter().all(|q| q.differing == 0);
        let equal = if bitwise { ", bitwise equal" } else { "" };
        lines.push(format!("log: {}: {} common steps{equal}", channel.topic, channel.common_steps));
        for quantity in channel.quantities.iter().filter(|q| q.differing > 0) {
            lines.push(format!("log: {} {}: {}", channel.topic, quantity.quantity, summary_text(quantity)));
        }
        for (side, steps) in [("A", &channel.only_in_a), ("B", &channel.only_in_b)] {
            if let Some(steps) = steps {
                lines.push(format!(
                    "log: {}: {} steps only in {side}, {} to {}",
                    channel.topic, steps.count, steps.first, steps.last
                ));
            }
        }
    }
}

/// How one quantity differs: its first difference beyond the tolerance, its largest, counts.
fn summary_text(quantity: &QuantitySummary) -> String {
    let mut text = match &quantity.first {
        Some(first) => format!("first at {first}"),
        None => "within tolerance".to_string(),
    };
    if let Some(max) = &quantity.max {
        text.push_str(&format!("; largest at {max}"));
        // Relative differences are on each value's own scale: the largest absolute one may
        // sit elsewhere.
        if max.abs.is_some_and(|abs| abs < quantity.max_abs) {
            text.push_str(&format!("; max abs {:?}", quantity.max_abs));
        }
    }
    text.push_str(&format!(
        "; {} of {} values differ, {} beyond tolerance",
        quantity.differing, quantity.compared, quantity.beyond_tolerance
    ));
    text
}

fn checkpoint_findings(checkpoint: &CheckpointDiff, lines: &mut Vec<String>) {
    let step = if checkpoint.step_a == checkpoint.step_b {
        format!("checkpoint step {}", checkpoint.step_a)
    } else {
        format!("checkpoint steps {} and {}", checkpoint.step_a, checkpoint.step_b)
    };
    if checkpoint.state_hash_a == checkpoint.state_hash_b {
        lines.push(format!("{step}: state hash {} in both", checkpoint.state_hash_a));
    } else {
        lines.push(format!("{step}: state hashes {} vs {}", checkpoint.state_hash_a, checkpoint.state_hash_b));
    }
    // Every body has two parts; equal bodies are counted on one line, not listed.
    let (bodies, others): (Vec<_>, Vec<_>) = checkpoint.parts.iter().partition(|p| p.is_body_part());
    for part in others {
        match &part.summary {
            Some(summary) if !part.bitwise_equal => {
                lines.push(format!("{step}: {}: {}", part.part, summary_text(summary)))
            }
            None if !part.bitwise_equal => lines.push(format!("{step}: {}: bytes differ", part.part)),
            _ => lines.push(format!("{step}: {}: bitwise equal", part.part)),
        }
    }
    if !bodies.is_empty() {
        let equal = bodies.iter().filter(|p| p.bitwise_equal).count();
        lines.push(format!("{step}: bodies: {equal} of {} body parts (state, lambda) bitwise equal", bodies.len()));
    }
    for part in bodies.iter().filter(|p| !p.bitwise_equal) {
        if let Some(summary) = &part.summary {
            lines.push(format!("{step}: {}: {}", part.part, summary_text(summary)));
        }
    }
}

/// The one-line verdict.
fn verdict(report: &Report) -> String {
    let within = match report.tolerance {
        Some(tolerance) => format!("within tolerance {tolerance:?}"),
        None => "bitwise".to_string(),
    };
    let mut counts = Vec::new();
    let keys = report.config.iter().filter(|k| !k.within_tolerance).count();
    if keys > 0 {
        counts.push(plural(keys, "configuration key"));
    }
    if report.config_hashes.is_some() {
        counts.push("the configuration hash".to_string());
    }
    if let Some(log) = &report.log {
        let quantities = log.channels.iter().flat_map(|c| &c.quantities).filter(|q| q.differs()).count();
        if quantities > 0 {
            counts.push(plural(quantities, "log quantity"));
        }
        let uneven = log.channels.iter().filter(|c| c.only_in_a.is_some() || c.only_in_b.is_some()).count();
        if uneven > 0 {
            counts.push(format!("the logged steps of {}", plural(uneven, "channel")));
        }
    }
    if let Some(checkpoint) = &report.checkpoint {
        let parts = checkpoint.parts.iter().filter(|p| p.differs()).count();
        if parts > 0 {
            counts.push(plural(parts, "checkpoint part"));
        }
    }
    if report.differs() {
        let first = match report.log.as_ref().and_then(|log| log.first.as_ref()) {
            Some(first) => format!(
                "; first at step {} on {} ({}{})",
                first.instance.step,
                first.channel,
                first.quantity,
                if first.instance.site.to_string().is_empty() {
                    String::new()
                } else {
                    format!(", {}", first.instance.site)
                }
            ),
            None => String::new(),
        };
        format!("differ ({within}): {}{first}", counts.join(", "))
    } else {
        let what = match (&report.log, &report.checkpoint) {
            (Some(log), Some(checkpoint)) => {
                format!("{} channels of the log and checkpoint step {}", log.channels.len(), checkpoint.step_a)
            }
            (Some(log), None) => format!("{} channels of the log", log.channels.len()),
            (None, Some(checkpoint)) => format!("checkpoint step {}", checkpoint.step_a),
            (None, None) => "nothing comparable".to_string(),
        };
        let bits: u64 = report
            .log
            .iter()
            .flat_map(|log| log.channels.iter().flat_map(|c| &c.quantities))
            .chain(report.checkpoint.iter().flat_map(|c| c.parts.iter().filter_map(|p| p.summary.as_ref())))
            .map(|q| q.differing)
            .sum();
        let bits = if bits > 0 {
            format!("; {bits} values differ in their bits, none beyond the tolerance")
        } else {
            String::new()
        };
        format!("identical ({within}): {what}{bits}")
    }
}

fn plural(count: usize, noun: &str) -> String {
    match (count, noun.strip_suffix('y')) {
        (1, _) => format!("1 {noun}"),
        (_, Some(stem)) => format!("{count} {stem}ies"),
        (_, None) => format!("{count} {noun}s"),
    }
}
