//! Whether a run's log is complete: every channel holds every step its schedule in `run.toml`
//! asks for (`/diagnostics`, `/particles` and, with obstacles, `/obstacles` every
//! `output.log_every` steps; each `/fields/<plane>` every `output.field_every`), up to a given
//! step. A step missing in the middle is a gap, whatever left it (a cut segment, a deleted
//! file, a repair that dropped chunks): `verify` reports gaps as faults, `replay` as warnings
//! and in `summary.json`.

use std::fmt;

use serde::Serialize;

use super::reader::RunLog;
use super::{DIAGNOSTICS_TOPIC, FIELDS_TOPIC_PREFIX, OBSTACLES_TOPIC, PARTICLES_TOPIC};
use crate::config::Config;

/// A run of consecutive scheduled steps that one channel lacks.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct LogGap {
    pub topic: String,
    pub first_step: u64,
    pub last_step: u64,
    /// Scheduled messages missing (the steps first_step, first_step + every, ..., last_step).
    pub missing: u64,
}

impl fmt::Display for LogGap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let plural = if self.missing == 1 { "" } else { "s" };
        if self.first_step == self.last_step {
            write!(f, "{}: step {} is missing", self.topic, self.first_step)
        } else {
            write!(
                f,
                "{}: steps {} to {} are missing ({} scheduled message{plural})",
                self.topic, self.first_step, self.last_step, self.missing
            )
        }
    }
}

/// The gaps of one channel logged every `every` steps, whose sorted distinct steps are
/// `present`, over the scheduled steps `every, 2 every, ...` up to `up_to`.
fn channel_gaps(topic: &str, every: u64, present: impl IntoIterator<Item = u64>, up_to: u64) -> Vec<LogGap> {
    let mut gaps = Vec::new();
    let mut present = present.into_iter().peekable();
    let mut open: Option<LogGap> = None;
    for step in (every..=up_to).step_by(every as usize) {
        while present.next_if(|&p| p < step).is_some() {}
        if present.next_if_eq(&step).is_some() {
            gaps.extend(open.take());
        } else {
            match &mut open {
                Some(gap) => {
                    gap.last_step = step;
                    gap.missing += 1;
                }
                None => open = Some(LogGap { topic: topic.to_string(), first_step: step, last_step: step, missing: 1 }),
            }
        }
    }
    gaps.extend(open);
    gaps
}

/// Every gap of `log` against the schedule of `config`, up to step `up_to`.
pub fn log_gaps(log: &RunLog, config: &Config, up_to: u64) -> Vec<LogGap> {
    let output = &config.output;
    let mut gaps = channel_gaps(DIAGNOSTICS_TOPIC, output.log_every, log.diagnostics.iter().map(|r| r.step), up_to);
    gaps.extend(channel_gaps(PARTICLES_TOPIC, output.log_every, log.particles.iter().map(|r| r.step), up_to));
    if !config.obstacles.is_empty() {
        gaps.extend(channel_gaps(OBSTACLES_TOPIC, output.log_every, log.obstacles.iter().map(|r| r.step), up_to));
    }
    for plane in &output.planes {
        let steps = log.fields.get(&plane.name).into_iter().flatten().map(|r| r.step);
        gaps.extend(channel_gaps(&format!("{FIELDS_TOPIC_PREFIX}{}", plane.name), output.field_every, steps, up_to));
    }
    gaps
}

/// The newest step any squirm channel of `log` holds.
pub fn last_logged_step(log: &RunLog) -> u64 {
    let diagnostics = log.diagnostics.iter().map(|r| r.step);
    let particles = log.particles.iter().map(|r| r.step);
    let obstacles = log.obstacles.iter().map(|r| r.step);
    let fields = log.fields.values().flatten().map(|r| r.step);
    diagnostics.chain(particles).chain(obstacles).chain(fields).max().unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_are_runs_of_missing_scheduled_steps() {
        let gaps = channel_gaps("/t", 2, [2, 4, 10, 12, 16], 18);
        let spans: Vec<(u64, u64, u64)> = gaps.iter().map(|g| (g.first_step, g.last_step, g.missing)).collect();
        assert_eq!(spans, vec![(6, 8, 2), (14, 14, 1), (18, 18, 1)]);
        assert!(channel_gaps("/t", 5, [5, 10], 10).is_empty());
        assert_eq!(channel_gaps("/t", 5, [], 12).len(), 1);
    }
}
