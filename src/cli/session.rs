//! A run session: the run folder, the open log segment, the output schedule and the progress
//! bar. It is the [`Observer`] of the run loop: after every step it fires what the schedule
//! (`simulation::outputs`) asks (log records and field samples into the segment writer,
//! checkpoints) and nothing reaches the numerics.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::checkpoint;
use crate::config::Config;
use crate::log::{ChannelLayout, LiveView, LogMetadata, SegmentWriter};
use crate::log::{ChannelSequences, segment_path};
use crate::simulation::outputs::OutputSchedule;
use crate::simulation::serialize::write_parts;
use crate::simulation::{Observer, Simulation};

use super::CliError;
use super::run_folder::Claim;

/// Where a session starts: its segment number, the log's sequence counters, and its steps.
pub struct SegmentStart {
    pub segment: u32,
    pub sequences: ChannelSequences,
    pub start_step: u64,
    pub end_step: u64,
    pub quiet: bool,
    /// Serve the segment's messages live on this address too (`--live`).
    pub live: Option<std::net::SocketAddr>,
}

pub struct Session {
    pub run_dir: PathBuf,
    config_hash: String,
    writer: Option<SegmentWriter>,
    schedule: OutputSchedule,
    progress: ProgressBar,
    last_checkpoint_step: Option<u64>,
    /// The folder's lock, held for the whole session, and the run a `--force` replaced.
    claim: Claim,
}

/// blake3 of the resolved configuration text.
pub fn config_hash(config_text: &str) -> String {
    blake3::hash(config_text.as_bytes()).to_hex().to_string()
}

impl Session {
    /// Open the next log segment of `run_dir` (locked by `claim`) and a progress bar up to
    /// `end_step`.
    pub fn open(
        run_dir: &Path,
        config: &Config,
        config_text: &str,
        start: &SegmentStart,
        claim: Claim,
    ) -> Result<Self, CliError> {
        let SegmentStart { segment, sequences, start_step, end_step, quiet, live } = start;
        let (segment, start_step, end_step, quiet) = (*segment, *start_step, *end_step, *quiet);
        let metadata = LogMetadata {
            config_toml: config_text.to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            build: BTreeMap::from([
                ("target_arch".to_string(), std::env::consts::ARCH.to_string()),
                ("target_os".to_string(), std::env::consts::OS.to_string()),
                ("profile".to_string(), if cfg!(debug_assertions) { "debug" } else { "release" }.to_string()),
            ]),
            host_facts: BTreeMap::from([("threads".to_string(), rayon::current_num_threads().to_string())]),
        };
        let layout = ChannelLayout {
            plane_names: config.output.planes.iter().map(|p| p.name.clone()).collect(),
            foxglove: config.output.foxglove,
            squirmer_radius: config.squirmers.radius,
            obstacle_shapes: config.obstacles.iter().map(|obstacle| obstacle.shape.body_shape()).collect(),
        };
        let mut writer = SegmentWriter::create(&segment_path(run_dir, segment), &metadata, &layout, sequences)
            .map_err(|e| CliError::Failure(e.to_string()))?;
        if let Some(address) = live {
            let view = LiveView::start(*address, &layout).map_err(|e| CliError::Failure(e.to_string()))?;
            if !quiet {
                eprintln!("live view: ws://{} (Foxglove: Open connection)", view.address());
            }
            writer.mirror_to(std::sync::Arc::new(view));
        }
        let progress = if quiet || !std::io::stderr().is_terminal() {
            ProgressBar::hidden()
        } else {
            let bar = ProgressBar::with_draw_target(Some(end_step - start_step), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template("{bar:30} step {msg} {per_sec} ETA {eta}")
                    .expect("static template")
                    .progress_chars("=> "),
            );
            bar
        };
        Ok(Self {
            run_dir: run_dir.to_path_buf(),
            config_hash: config_hash(config_text),
            writer: Some(writer),
            schedule: OutputSchedule::new(config),
            progress,
            last_checkpoint_step: None,
            claim,
        })
    }

    /// Where the run that `--force` replaced is still kept (the session has no checkpoint yet).
    pub fn replaced_run(&self) -> Option<&Path> {
        self.claim.replaced_run()
    }

    fn writer(&mut self) -> &mut SegmentWriter {
        self.writer.as_mut().expect("the segment is open until finish")
    }

    /// Write a checkpoint of the current state (closing the log chunk first, so the log holds
    /// everything up to it).
    pub fn checkpoint(&mut self, simulation: &Simulation) -> Result<PathBuf, CliError> {
        let writer = self.writer();
        writer.flush().map_err(|e| CliError::Failure(e.to_string()))?;
        let sequences = writer.sequences().to_bytes();
        let directory = self.run_dir.join("checkpoints");
        let (step, time) = (simulation.state.step, simulation.state.time);
        let path = checkpoint::write_atomic(&directory, step, time, &self.config_hash, |sink| {
            write_parts(&simulation.state, sink);
            sink.part(checkpoint::LOG_SEQUENCES_PART, &sequences);
        })
        .map_err(|e| CliError::Failure(e.to_string()))?;
        checkpoint::prune(&directory, simulation.config.output.keep_checkpoints)
            .map_err(|e| CliError::Failure(e.to_string()))?;
        self.last_checkpoint_step = Some(simulation.state.step);
        self.claim.checkpoint_written();
        Ok(path)
    }

    /// Final checkpoint (unless this step has one) and a cleanly closed segment.
    pub fn finish(mut self, simulation: &Simulation) -> Result<(), CliError> {
        if self.last_checkpoint_step != Some(simulation.state.step) {
            self.checkpoint(simulation)?;
        }
        self.progress.finish_and_clear();
        if let Some(writer) = self.writer.take() {
            writer.finish().map_err(|e| CliError::Failure(e.to_string()))?;
        }
        Ok(())
    }
}

impl Observer for Session {
    type Error = CliError;

    fn after_step(&mut self, simulation: &Simulation) -> Result<(), CliError> {
        let schedule = self.schedule;
        schedule.write_due(simulation, self.writer()).map_err(|e| CliError::Failure(e.to_string()))?;
        if self.schedule.checkpoint_due(simulation.state.step) {
            self.checkpoint(simulation)?;
        }
        self.progress.inc(1);
        self.progress.set_message(format!("{} t={:.4}", simulation.state.step, simulation.state.time));
        Ok(())
    }
}
