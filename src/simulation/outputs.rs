//! The output schedule: which records leave the model after which step, and when a checkpoint
//! is due. The binary's run session, the benchmarks and the regression tests all fire their
//! outputs through [`OutputSchedule`] into a [`RecordSink`], so the golden payload hash of a case
//! is the hash of the log the binary writes for it.

use super::records::RecordSink;
use super::{Simulation, observe};
use crate::config::Config;

/// The cadences of `[output]`, in steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputSchedule {
    /// `/diagnostics`, `/particles` and (with obstacles) `/obstacles`.
    pub log_every: u64,
    /// Every `/fields/<name>` plane.
    pub field_every: u64,
    pub checkpoint_every: u64,
    /// Whether the run has obstacles: without, there is no `/obstacles` channel.
    pub obstacles: bool,
}

impl OutputSchedule {
    pub fn new(config: &Config) -> Self {
        let output = &config.output;
        Self {
            log_every: output.log_every,
            field_every: output.field_every,
            checkpoint_every: output.checkpoint_every,
            obstacles: !config.obstacles.is_empty(),
        }
    }

    /// Write what is due after the step `simulation` has just taken: the records every
    /// `log_every` steps, the field planes every `field_every`.
    pub fn write_due<S: RecordSink>(&self, simulation: &Simulation, sink: &mut S) -> Result<(), S::Error> {
        let step = simulation.state.step;
        if step.is_multiple_of(self.log_every) {
            self.write_records(simulation, sink)?;
        }
        if step.is_multiple_of(self.field_every) {
            self.write_fields(simulation, sink)?;
        }
        Ok(())
    }

    /// `/diagnostics`, `/particles` and, with obstacles, `/obstacles` of the current step.
    pub fn write_records<S: RecordSink>(&self, simulation: &Simulation, sink: &mut S) -> Result<(), S::Error> {
        sink.write_diagnostics(&observe::diagnostics(simulation))?;
        sink.write_particles(&observe::particles(simulation))?;
        if self.obstacles {
            sink.write_obstacles(&observe::obstacles(simulation))?;
        }
        Ok(())
    }

    /// Every field plane of the current step.
    pub fn write_fields<S: RecordSink>(&self, simulation: &Simulation, sink: &mut S) -> Result<(), S::Error> {
        for plane in observe::field_planes(simulation) {
            sink.write_field(&plane)?;
        }
        Ok(())
    }

    /// Whether anything is written from the state after `step` (records, field planes or a
    /// checkpoint): a split run gathers it then.
    pub fn reads_state(&self, step: u64) -> bool {
        step.is_multiple_of(self.log_every) || step.is_multiple_of(self.field_every) || self.checkpoint_due(step)
    }

    /// Whether the state after `step` is checkpointed (the session also checkpoints the last).
    pub fn checkpoint_due(&self, step: u64) -> bool {
        step.is_multiple_of(self.checkpoint_every)
    }
}
