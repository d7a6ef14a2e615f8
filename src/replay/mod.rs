//! Offline replay: the statistics of Sec. III of Lin & Gao 2019, recomputed from a run's logged
//! messages alone, written as CSV tables (header line first) and PNG plots, plus `summary.json`.
//!
//! Each statistic is a pure function on in-memory records in its own module, named as the
//! contract names it, with the equation or figure it reproduces in its documentation:
//! `trajectory`, `speed`, `separation`, `c_uu` (Eq. 30), `g_r` (Eq. 31), `i_p` (Eq. 32), `q6`,
//! `pdf_u` (Fig. 5), `pdf_speed` (Fig. 9), `mean_speeds` (Fig. 10), `msd` (Fig. 11b), `p_theta`
//! (Fig. 12), `density` (Fig. 13). Each is described once, by its row of `statistics::STATISTICS`:
//! its name, what the run must hold for it, the channels it reads and how its outputs are made.
//! [`replay`] runs the chosen ones over a time window; [`compare`] overlays several runs in one
//! plot per statistic.
//!
//! Everything is computed in a fixed order on one thread, numbers are written in shortest
//! round-trip form and plots drawn with an embedded font, so a replay run twice writes identical
//! bytes. Library code never prints; progress leaves through a callback.

pub mod body_frame;
pub mod c_uu;
pub mod comoving_flow;
pub mod density;
pub mod fields;
pub mod g_r;
pub mod histogram;
pub mod i_p;
pub mod mean_speeds;
pub mod migration;
pub mod monolayer_flow;
pub mod msd;
pub mod p_theta;
pub mod pdf_speed;
pub mod pdf_u;
pub mod plot;
pub mod q6;
pub mod scene;
pub mod separation;
pub mod speed;
mod statistics;
pub mod summary;
pub mod table;
pub mod trajectory;
pub mod vertical_flow;

use crate::config::{Config, Confinement};
use crate::geometry::BodyShape;
use crate::geometry::PeriodicBox;
use crate::simulation::records::{DiagnosticsRecord, FieldPlaneRecord, ObstaclesRecord, ParticlesRecord};
use plot::Figure;
use statistics::{Content, no_frames, statistic};
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use summary::ReplaySummary;
use table::Table;

/// Everything replay reads: the resolved configuration and every logged message, each channel in
/// time order with resumed steps already de-duplicated.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReplayInput {
    /// The run's resolved configuration (`run.toml`).
    pub config: Config,
    /// `/diagnostics`.
    pub diagnostics: Vec<DiagnosticsRecord>,
    /// `/particles`.
    pub particles: Vec<ParticlesRecord>,
    /// `/obstacles`.
    pub obstacles: Vec<ObstaclesRecord>,
    /// `/fields/<name>` by plane name.
    pub fields: BTreeMap<String, Vec<FieldPlaneRecord>>,
    /// Scheduled steps the log lacks (reported in `summary.json`).
    pub gaps: Vec<crate::log::LogGap>,
}

/// The statistics of the contract, in its order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum StatName {
    /// `trajectory`: unwrapped paths (Figs. 2, 11a).
    Trajectory,
    /// `speed`: |U_p| against time (Fig. 1a).
    Speed,
    /// `separation`: pair distance and F_H,y against time (Fig. 2 insets).
    Separation,
    /// `c_uu`: fluid velocity correlation (Eq. 30).
    FluidVelocityCorrelation,
    /// `g_r`: pair distribution (Eq. 31).
    PairDistribution,
    /// `i_p`: particle velocity correlation (Eq. 32).
    ParticleVelocityCorrelation,
    /// `q6`: bond order distribution.
    BondOrder,
    /// `pdf_u`: PDF of u'/sigma' (Fig. 5).
    FluidVelocityPdf,
    /// `pdf_speed`: PDF of |U_p| (Fig. 9).
    ParticleSpeedPdf,
    /// `mean_speeds`: <|u|> and <|U_p|> (Fig. 10).
    MeanSpeeds,
    /// `msd`: obstacle mean-square displacement (Fig. 11b).
    MeanSquareDisplacement,
    /// `p_theta`: direction distributions in the body frame (Fig. 12).
    DirectionDistribution,
    /// `density`: squirmer density around the obstacle (Fig. 13).
    Density,
    /// `comoving_flow`: the flow around a swimmer in its frame (Fig. 1b-d).
    ComovingFlow,
    /// `monolayer_flow`: in-plane velocity and squirmers by |q6|^2 (Fig. 4a-c, e-g).
    MonolayerFlow,
    /// `vertical_flow`: the vertical plane through a monolayer (Fig. 4d, h).
    VerticalFlow,
    /// `speed_decay`: fluid |u| against distance from the monolayer (Fig. 4h inset).
    SpeedDecay,
    /// `migration`: obstacle speed and MSD slope against the opening angle (Fig. 11b inset).
    Migration,
}

impl StatName {
    /// Every statistic, in the contract's order.
    pub const ALL: [StatName; 18] = [
        StatName::Trajectory,
        StatName::Speed,
        StatName::Separation,
        StatName::FluidVelocityCorrelation,
        StatName::PairDistribution,
        StatName::ParticleVelocityCorrelation,
        StatName::BondOrder,
        StatName::FluidVelocityPdf,
        StatName::ParticleSpeedPdf,
        StatName::MeanSpeeds,
        StatName::MeanSquareDisplacement,
        StatName::DirectionDistribution,
        StatName::Density,
        StatName::ComovingFlow,
        StatName::MonolayerFlow,
        StatName::VerticalFlow,
        StatName::SpeedDecay,
        StatName::Migration,
    ];

    /// The contract's name, also the file stem of its outputs.
    pub fn name(self) -> &'static str {
        statistic(self).name
    }

    /// A comma-separated list (`--stats g_r,msd`); the error names the first unknown name.
    pub fn parse_list(text: &str) -> Result<Vec<StatName>, ReplayError> {
        let mut names = Vec::new();
        for part in text.split(',').map(str::trim).filter(|part| !part.is_empty()) {
            let name: StatName = part.parse()?;
            if !names.contains(&name) {
                names.push(name);
            }
        }
        Ok(names)
    }
}

impl fmt::Display for StatName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for StatName {
    type Err = ReplayError;

    fn from_str(text: &str) -> Result<StatName, ReplayError> {
        StatName::ALL
            .into_iter()
            .find(|stat| stat.name() == text)
            .ok_or_else(|| ReplayError::UnknownStat { name: text.to_string() })
    }
}

/// Frames with `from <= time <= to` are used; `None` leaves that side open.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TimeWindow {
    /// Earliest time used (skips the start-up transient).
    pub from: Option<f64>,
    /// Latest time used.
    pub to: Option<f64>,
}

impl TimeWindow {
    /// Whether `time` lies in the window.
    pub fn contains(&self, time: f64) -> bool {
        self.from.is_none_or(|from| time >= from) && self.to.is_none_or(|to| time <= to)
    }

    /// The contiguous run of `records` (in time order) inside the window.
    pub fn select<'a, T>(&self, records: &'a [T], time: impl Fn(&T) -> f64) -> &'a [T] {
        let start = records.partition_point(|record| self.from.is_some_and(|from| time(record) < from));
        let end = records.partition_point(|record| self.to.is_none_or(|to| time(record) <= to));
        &records[start..end.max(start)]
    }
}

/// Why a replay failed; every message is one line naming the statistic, file or record at fault.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// A name that is not one of the contract's statistics.
    #[error(
        "unknown statistic `{name}`; known: trajectory, speed, separation, c_uu, g_r, i_p, q6, pdf_u, pdf_speed, mean_speeds, msd, p_theta, density, comoving_flow, monolayer_flow, vertical_flow, speed_decay, migration"
    )]
    UnknownStat {
        /// The bad name.
        name: String,
    },
    /// A statistic the run's content does not allow.
    #[error("statistic `{stat}` cannot be computed for this run: {reason}")]
    Unavailable {
        /// The statistic.
        stat: StatName,
        /// What is missing.
        reason: String,
    },
    /// Logged data that do not make sense.
    #[error("bad log data: {what}")]
    BadData {
        /// What is wrong, naming the channel and step.
        what: String,
    },
    /// A file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A plot could not be drawn.
    #[error("cannot draw {}: {message}", path.display())]
    Plot {
        /// The file.
        path: PathBuf,
        /// The cause.
        message: String,
    },
}

/// A statistic's table and figure, before writing.
#[derive(Debug, Clone, PartialEq)]
pub struct StatOutput {
    /// Written as `<name>.csv`.
    pub table: Table,
    /// Drawn as `<name>.png`.
    pub figure: Figure,
}

/// The run's content that a statistic needs, after the time window.
struct Selection<'a> {
    config: &'a Config,
    periodic: PeriodicBox,
    /// Squirmers confined to a monolayer: 2-D statistics.
    planar: bool,
    particles: &'a [ParticlesRecord],
    obstacles: &'a [ObstaclesRecord],
    plane: &'a [FieldPlaneRecord],
    plane_name: Option<&'a str>,
    /// The vertical plane through a monolayer (`fields::vertical_plane`).
    vertical: &'a [FieldPlaneRecord],
    /// Every logged plane by name.
    planes: Vec<(&'a str, &'a [FieldPlaneRecord])>,
}

fn squirmer_count(input: &ReplayInput) -> usize {
    input.particles.first().map_or(0, |frame| frame.particles.len())
}

fn obstacle_count(input: &ReplayInput) -> usize {
    input.obstacles.first().map_or(0, |frame| frame.obstacles.len())
}

/// Why `stat` cannot be computed from `input`, or `None` when it can.
fn missing(stat: StatName, input: &ReplayInput) -> Option<String> {
    let content = Content {
        squirmers: squirmer_count(input),
        obstacles: obstacle_count(input),
        obstacle_frames: input.obstacles.len(),
        plane: fields::monolayer_plane(&input.config, &input.fields).is_some_and(|(_, records)| !records.is_empty()),
        planar: input.config.squirmers.confine == Confinement::Monolayer,
        vertical_plane: fields::vertical_plane(&input.config, &input.fields).is_some(),
        axis_plane: comoving_flow::find(&all_planes(input, TimeWindow::default()), &input.particles).is_some(),
    };
    (statistic(stat).requirement)(&content).map(String::from)
}

/// Every statistic the run's content allows, in the contract's order.
pub fn available_stats(input: &ReplayInput) -> Vec<StatName> {
    StatName::ALL.into_iter().filter(|stat| missing(*stat, input).is_none()).collect()
}

/// Records must be in time order and list the same bodies, in the same order, in every frame.
fn check_records(input: &ReplayInput) -> Result<(), ReplayError> {
    let bad = |what: String| Err(ReplayError::BadData { what });
    for pair in input.particles.windows(2) {
        if pair[1].time < pair[0].time {
            return bad(format!("/particles at step {} is earlier than step {}", pair[1].step, pair[0].step));
        }
    }
    for pair in input.obstacles.windows(2) {
        if pair[1].time < pair[0].time {
            return bad(format!("/obstacles at step {} is earlier than step {}", pair[1].step, pair[0].step));
        }
    }
    for (name, records) in &input.fields {
        for pair in records.windows(2) {
            if pair[1].time < pair[0].time {
                return bad(format!("/fields/{name} at step {} is earlier than step {}", pair[1].step, pair[0].step));
            }
        }
    }
    if let Some(first) = input.particles.first() {
        for frame in &input.particles {
            let same = frame.particles.len() == first.particles.len()
                && frame.particles.iter().zip(&first.particles).all(|(a, b)| a.id == b.id);
            if !same {
                return bad(format!(
                    "/particles at step {} lists other squirmers than step {}",
                    frame.step, first.step
                ));
            }
        }
    }
    if let Some(first) = input.obstacles.first() {
        for frame in &input.obstacles {
            let same = frame.obstacles.len() == first.obstacles.len()
                && frame.obstacles.iter().zip(&first.obstacles).all(|(a, b)| a.id == b.id);
            if !same {
                return bad(format!(
                    "/obstacles at step {} lists other obstacles than step {}",
                    frame.step, first.step
                ));
            }
        }
    }
    Ok(())
}

/// The first obstacle of the log and its shape from the configuration (its id indexes
/// `[[obstacles]]`).
fn first_obstacle_shape(selection: &Selection) -> Result<BodyShape, ReplayError> {
    let record = selection
        .obstacles
        .first()
        .and_then(|frame| frame.obstacles.first())
        .ok_or_else(|| ReplayError::BadData { what: "no obstacle in the time window".into() })?;
    let config = selection.config.obstacles.get(record.id as usize).ok_or_else(|| ReplayError::BadData {
        what: format!("/obstacles: obstacle id {} has no [[obstacles]] entry in run.toml", record.id),
    })?;
    if config.shape.name() != record.shape {
        return Err(ReplayError::BadData {
            what: format!(
                "/obstacles: obstacle {} is a \"{}\" in the log but a \"{}\" in run.toml",
                record.id,
                record.shape,
                config.shape.name()
            ),
        });
    }
    Ok(config.shape.body_shape())
}

/// Area fraction N pi a^2 / (L_x L_y) in a monolayer, else volume fraction.
fn concentration(config: &Config, squirmers: usize, planar: bool) -> f64 {
    let [lx, ly, lz] = config.domain.length;
    let radius = config.squirmers.radius;
    if planar {
        squirmers as f64 * std::f64::consts::PI * radius * radius / (lx * ly)
    } else {
        squirmers as f64 * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3) / (lx * ly * lz)
    }
}

fn evaluate(stat: StatName, selection: &Selection) -> Result<StatOutput, ReplayError> {
    let config = selection.config;
    let radius = config.squirmers.radius;
    if !(radius.is_finite() && radius > 0.0) {
        return Err(ReplayError::BadData {
            what: format!("run.toml: squirmers.radius = {radius} must be a finite number > 0"),
        });
    }
    if config.domain.length.iter().any(|l| !(l.is_finite() && *l > 0.0)) {
        return Err(ReplayError::BadData {
            what: format!("run.toml: domain.length = {:?} must be finite and > 0", config.domain.length),
        });
    }
    let row = statistic(stat);
    if row.reads.particles && selection.particles.is_empty() {
        return Err(no_frames(stat, "/particles"));
    }
    if row.reads.obstacles && selection.obstacles.is_empty() {
        return Err(no_frames(stat, "/obstacles"));
    }
    if row.reads.plane && selection.plane.is_empty() {
        return Err(no_frames(stat, "/fields"));
    }
    (row.compute)(selection)
}

fn select<'a>(input: &'a ReplayInput, window: TimeWindow) -> Selection<'a> {
    let plane = fields::monolayer_plane(&input.config, &input.fields);
    Selection {
        config: &input.config,
        periodic: input.config.domain.periodic_box(),
        planar: input.config.squirmers.confine == Confinement::Monolayer,
        particles: window.select(&input.particles, |r| r.time),
        obstacles: window.select(&input.obstacles, |r| r.time),
        plane: plane.map_or(&[][..], |(_, records)| window.select(records, |r| r.time)),
        plane_name: plane.map(|(name, _)| name),
        vertical: fields::vertical_plane(&input.config, &input.fields)
            .map_or(&[][..], |(_, records)| window.select(records, |r| r.time)),
        planes: all_planes(input, window),
    }
}

/// Every logged plane's records inside `window`, by name.
fn all_planes(input: &ReplayInput, window: TimeWindow) -> Vec<(&str, &[FieldPlaneRecord])> {
    input.fields.iter().map(|(name, records)| (name.as_str(), window.select(records, |r| r.time))).collect()
}

/// The /particles frame nearest to `time` (the earlier on a tie); `None` without frames.
fn nearest_frame(particles: &[ParticlesRecord], time: f64) -> Option<&ParticlesRecord> {
    let after = particles.partition_point(|frame| frame.time < time);
    let candidates = [after.checked_sub(1), Some(after)];
    candidates
        .into_iter()
        .flatten()
        .filter_map(|index| particles.get(index))
        .min_by(|a, b| (a.time - time).abs().total_cmp(&(b.time - time).abs()))
}

/// The statistics to compute: `stats`, or every available one when empty; each checked.
fn resolve_stats(input: &ReplayInput, stats: &[StatName]) -> Result<Vec<StatName>, ReplayError> {
    if stats.is_empty() {
        return Ok(available_stats(input));
    }
    let mut chosen = Vec::new();
    for stat in stats {
        if let Some(reason) = missing(*stat, input) {
            return Err(ReplayError::Unavailable { stat: *stat, reason });
        }
        if !chosen.contains(stat) {
            chosen.push(*stat);
        }
    }
    Ok(chosen)
}

fn create_dir(path: &Path) -> Result<(), ReplayError> {
    std::fs::create_dir_all(path).map_err(|source| ReplayError::Io { path: path.to_path_buf(), source })
}

fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), ReplayError> {
    let mut text = serde_json::to_string_pretty(value)
        .map_err(|error| ReplayError::Io { path: path.to_path_buf(), source: std::io::Error::other(error) })?;
    text.push('\n');
    std::fs::write(path, text).map_err(|source| ReplayError::Io { path: path.to_path_buf(), source })
}

/// Compute `stats` (every available one when empty) over the frames inside `window` and write
/// `out_dir/<name>.csv`, `out_dir/<name>.png` for each, and `out_dir/summary.json`.
/// `progress(done, total)` is called before the first and after every statistic.
pub fn replay(
    input: &ReplayInput,
    out_dir: &Path,
    stats: &[StatName],
    window: TimeWindow,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<ReplaySummary, ReplayError> {
    check_records(input)?;
    let chosen = resolve_stats(input, stats)?;
    let selection = select(input, window);
    create_dir(out_dir)?;
    progress(0, chosen.len());
    for (done, stat) in chosen.iter().enumerate() {
        let output = evaluate(*stat, &selection)?;
        output.table.write(&out_dir.join(format!("{}.csv", stat.name())))?;
        output.figure.draw(&out_dir.join(format!("{}.png", stat.name())))?;
        progress(done + 1, chosen.len());
    }
    let summary = summary::compute(input, &selection_view(&selection), window, &chosen)?;
    write_json(&out_dir.join("summary.json"), &summary)?;
    Ok(summary)
}

fn selection_view<'a>(selection: &Selection<'a>) -> summary::WindowedRecords<'a> {
    summary::WindowedRecords {
        periodic: selection.periodic,
        planar: selection.planar,
        particles: selection.particles,
        obstacles: selection.obstacles,
        plane: selection.plane,
        plane_name: selection.plane_name,
    }
}

/// Overlay several runs: for each statistic (every one all runs allow when `stats` is empty)
/// one `out_dir/<name>.png` with a legend naming each run, one `out_dir/<name>.csv` with a
/// leading `case` column (the union of the runs' columns, empty where a run has none), and
/// `out_dir/summary.json` holding each run's summary under its name.
pub fn compare(
    inputs: &[(String, ReplayInput)],
    out_dir: &Path,
    stats: &[StatName],
    window: TimeWindow,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<(), ReplayError> {
    for (_, input) in inputs {
        check_records(input)?;
    }
    let chosen: Vec<StatName> = if stats.is_empty() {
        StatName::ALL
            .into_iter()
            .filter(|stat| inputs.iter().all(|(_, input)| missing(*stat, input).is_none()))
            .collect()
    } else {
        for (case, input) in inputs {
            for stat in stats {
                if let Some(reason) = missing(*stat, input) {
                    return Err(ReplayError::Unavailable { stat: *stat, reason: format!("{reason} (run {case})") });
                }
            }
        }
        let mut unique = Vec::new();
        for stat in stats {
            if !unique.contains(stat) {
                unique.push(*stat);
            }
        }
        unique
    };
    let selections: Vec<(&str, Selection)> =
        inputs.iter().map(|(case, input)| (case.as_str(), select(input, window))).collect();
    create_dir(out_dir)?;
    progress(0, chosen.len());
    for (done, stat) in chosen.iter().enumerate() {
        let mut figures = Vec::new();
        let mut tables = Vec::new();
        for (case, selection) in &selections {
            let output = evaluate(*stat, selection)?;
            figures.push((case.to_string(), output.figure));
            tables.push((case.to_string(), output.table));
        }
        merged_table(&tables).write(&out_dir.join(format!("{}.csv", stat.name())))?;
        Figure::overlay(&figures).draw(&out_dir.join(format!("{}.png", stat.name())))?;
        progress(done + 1, chosen.len());
    }
    let mut summaries = BTreeMap::new();
    for ((case, input), (_, selection)) in inputs.iter().zip(&selections) {
        summaries.insert(case.clone(), summary::compute(input, &selection_view(selection), window, &chosen)?);
    }
    write_json(&out_dir.join("summary.json"), &summaries)
}

/// Tables of several runs as one, with a leading `case` column.
fn merged_table(tables: &[(String, Table)]) -> Table {
    let mut columns: Vec<String> = Vec::new();
    for (_, table) in tables {
        for column in &table.columns {
            if !columns.contains(column) {
                columns.push(column.clone());
            }
        }
    }
    let mut merged = Table {
        columns: std::iter::once("case".to_string()).chain(columns.iter().cloned()).collect(),
        rows: Vec::new(),
    };
    for (case, table) in tables {
        let case = case.replace([',', '\n', '\r'], ";");
        let positions: Vec<Option<usize>> =
            columns.iter().map(|column| table.columns.iter().position(|c| c == column)).collect();
        for row in &table.rows {
            let mut cells = vec![case.clone()];
            cells.extend(positions.iter().map(|p| p.and_then(|index| row.get(index).cloned()).unwrap_or_default()));
            merged.rows.push(cells);
        }
    }
    merged
}
