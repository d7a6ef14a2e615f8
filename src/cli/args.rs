//! The command line (clap derive): the contract's subcommands and their flags.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// Fully resolved simulations of squirmers by the direct-forcing fictitious domain method
/// (Lin & Gao, Phys. Rev. E 100, 013304, 2019), with checkpointed bitwise-reproducible runs and
/// MCAP logs.
#[derive(Debug, Parser)]
#[command(name = "squirm", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Start a run from a configuration file (or the embedded quick start).
    Run(RunArgs),
    /// Continue a run from its newest checkpoint that verifies.
    Resume(ResumeArgs),
    /// Check checkpoints and log segments: a checkpoint, a log segment or a run folder.
    Verify {
        /// A .ckpt file, a .mcap segment, or a run folder.
        path: PathBuf,
    },
    /// Print the state hash of a checkpoint (or of a run folder's newest).
    Hash {
        /// A .ckpt file or a run folder.
        path: PathBuf,
    },
    /// Recompute the paper's statistics from a run's logs into DIR/stats (tables and plots).
    Replay(ReplayArgs),
    /// Where two runs part: two run folders, checkpoints or log segments (exit 0 identical, 1 differ).
    Diff(DiffArgs),
    /// Write a checkpoint's 3-D fields and bodies as VTK files for ParaView.
    Export(ExportArgs),
    /// Describe a run folder, a checkpoint or a log segment.
    Info {
        path: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Configuration file (TOML). Without it, the embedded runs/quickstart.toml.
    pub config: Option<PathBuf>,
    /// Run folder [default: out/<config file stem>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace a run already in the output folder.
    #[arg(long)]
    pub force: bool,
    /// Total steps of the run (overrides time.steps).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Worker threads (never changes a result) [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// How `mpirun -n P` splits the grid: P1 ranks along z times P2 along y (P1 x P2 = P;
    /// P2 = 1 is z slabs) [default: the slabs if every rank gets 2 z planes, else the layout
    /// with the most ranks along z that fits]. Never changes a result.
    #[arg(long, value_name = "P1xP2")]
    pub ranks_grid: Option<String>,
    /// Override a configuration key by dotted path, e.g. --set fluid.re=0.1 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Also serve the run live over the Foxglove WebSocket protocol on ADDR (IP:PORT; port 0
    /// picks a free one) [default when given without ADDR: 127.0.0.1:8765].
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8765")]
    pub live: Option<std::net::SocketAddr>,
}

#[derive(Debug, Args)]
pub struct ResumeArgs {
    /// The run folder.
    pub dir: PathBuf,
    /// Steps to add [default: run to time.steps of run.toml].
    #[arg(long)]
    pub steps: Option<u64>,
    /// Worker threads (never changes a result) [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// How `mpirun -n P` splits the grid: P1 ranks along z times P2 along y (P1 x P2 = P;
    /// P2 = 1 is z slabs) [default: the slabs if every rank gets 2 z planes, else the layout
    /// with the most ranks along z that fits]. Never changes a result.
    #[arg(long, value_name = "P1xP2")]
    pub ranks_grid: Option<String>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Also serve the run live over the Foxglove WebSocket protocol, as `run --live`.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8765")]
    pub live: Option<std::net::SocketAddr>,
}

#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// The run folder.
    pub dir: PathBuf,
    /// Output folder [default: DIR/stats].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Comma-separated statistics [default: every one the run's content allows].
    #[arg(long, value_delimiter = ',')]
    pub stats: Vec<String>,
    /// Skip frames before this simulated time.
    #[arg(long)]
    pub from: Option<f64>,
    /// Skip frames after this simulated time.
    #[arg(long)]
    pub to: Option<f64>,
    /// Overlay these other runs in the plots (one legend entry per run).
    #[arg(long, num_args = 1..)]
    pub compare: Vec<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, Args)]
pub struct DiffArgs {
    /// A run folder, a .ckpt checkpoint or a .mcap log segment.
    pub a: PathBuf,
    /// Another of the same kind.
    pub b: PathBuf,
    /// Agree within this relative difference of each quantity's scale (e.g. 1e-12, for runs
    /// from another platform or compiler) [default: bitwise].
    #[arg(long, value_name = "REL", allow_hyphen_values = true)]
    pub tolerance: Option<String>,
    /// Print one JSON document instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The run folder.
    pub dir: PathBuf,
    /// Step of the checkpoint to export [default: the newest that verifies].
    #[arg(long)]
    pub step: Option<u64>,
    /// The fields file, ending in .vti; the bodies go beside it as <stem>-bodies.vtp and
    /// <stem>-obstacles.vtp [default: DIR/export/step-NNNNNNNN.vti].
    #[arg(long)]
    pub out: Option<PathBuf>,
}
