//! `squirm export DIR [--step N] [--out FILE]`: a checkpoint's 3-D cell-centred fields and its
//! bodies as VTK files (see `crate::export` for the files).

use std::path::PathBuf;

use crate::checkpoint;
use crate::config::Config;
use crate::export::{ExportBody, write};
use crate::geometry::BodyShape;
use crate::geometry::rotate;
use crate::particles::BodyKind;
use crate::simulation::observe::cell_centred_fields;
use crate::simulation::serialize::restore;

use super::args::ExportArgs;
use super::session::config_hash;
use super::{CliError, newest_valid_checkpoint};
use crate::checkpoint::LOG_SEQUENCES_PART;

pub fn export(args: ExportArgs) -> Result<(), CliError> {
    let out = match &args.out {
        Some(path) if path.extension().is_none_or(|extension| extension != "vti") => {
            return Err(CliError::Usage(format!("--out {}: the fields file must end in .vti", path.display())));
        }
        other => other.clone(),
    };
    let run_toml = args.dir.join("run.toml");
    let config_text = std::fs::read_to_string(&run_toml)
        .map_err(|e| CliError::Usage(format!("{}: cannot read ({e}); is this a run folder?", run_toml.display())))?;
    let config = Config::from_toml_with_overrides(&config_text, &[])
        .map_err(|e| CliError::Usage(format!("{}: {e}", run_toml.display())))?;
    let directory = args.dir.join("checkpoints");
    let loaded = match args.step {
        None => newest_valid_checkpoint(&args.dir, false)?,
        Some(step) => {
            let path = directory.join(checkpoint::file_name(step));
            if !path.exists() {
                let steps: Vec<String> =
                    checkpoint::list(&directory).iter().map(|(step, _)| step.to_string()).collect();
                return Err(CliError::Usage(format!(
                    "--step {step}: {} does not exist (checkpoints at steps: {})",
                    path.display(),
                    if steps.is_empty() { "none".to_string() } else { steps.join(", ") }
                )));
            }
            checkpoint::read(&path).map_err(|e| CliError::Failure(e.to_string()))?
        }
    };
    if loaded.header.config_hash != config_hash(&config_text) {
        return Err(CliError::Failure(format!(
            "{}: does not match the configuration of the checkpoint at step {} (run.toml was edited?)",
            run_toml.display(),
            loaded.header.step
        )));
    }
    let parts: Vec<(String, Vec<u8>)> =
        loaded.parts.into_iter().filter(|(name, _)| name != LOG_SEQUENCES_PART).collect();
    let simulation = restore(&config, parts).map_err(|e| CliError::Failure(format!("checkpoint: {e}")))?;
    let fields_path = out.unwrap_or_else(|| {
        args.dir.join("export").join(PathBuf::from(checkpoint::file_name(loaded.header.step)).with_extension("vti"))
    });
    if let Some(parent) = fields_path.parent().filter(|parent| !parent.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(|e| CliError::Failure(format!("{}: cannot create ({e})", parent.display())))?;
    }
    let bodies: Vec<ExportBody> = simulation
        .state
        .bodies
        .iter()
        .enumerate()
        .map(|(index, body)| {
            let (id, kind, shape) = match body.kind {
                BodyKind::Squirmer => (index as u32, 0, None),
                BodyKind::Obstacle { index } => (index as u32, 1, Some(config.obstacles[index].shape.body_shape())),
            };
            let (orientation, radius) = match shape {
                None => (body.orientation(), simulation.squirmer.radius),
                Some(BodyShape::Sphere { radius }) => (rotate(body.rigid.quaternion, [1.0, 0.0, 0.0]), radius),
                Some(_) => (rotate(body.rigid.quaternion, [1.0, 0.0, 0.0]), 0.0),
            };
            ExportBody {
                id,
                kind,
                position: body.rigid.position,
                quaternion: body.rigid.quaternion,
                orientation,
                velocity: body.rigid.velocity,
                angular_velocity: body.rigid.angular_velocity,
                radius,
                shape,
            }
        })
        .collect();
    let fields = cell_centred_fields(&simulation);
    let written = write(&fields_path, &fields, &bodies, simulation.state.step, simulation.state.time)
        .map_err(|e| CliError::Failure(format!("{}: cannot write ({e})", fields_path.display())))?;
    println!("{}", written.fields.display());
    println!("{}", written.bodies.display());
    if let Some(obstacles) = written.obstacles {
        println!("{}", obstacles.display());
    }
    Ok(())
}
