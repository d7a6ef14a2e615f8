//! `squirm replay`: statistics from a run's logs alone.

use super::CliError;
use super::args::ReplayArgs;

pub fn replay(args: ReplayArgs) -> Result<(), CliError> {
    Err(CliError::Failure(format!("{}: replay is not built yet", args.dir.display())))
}
