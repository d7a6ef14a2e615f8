//! The run configuration: the TOML keys of the README's "Configuration" table, their
//! defaults, `--set` overrides by dotted path, and validation with one-line errors naming the
//! key. Everything is dimensionless as in the paper (lengths in squirmer radii, velocities in
//! units of the swimming speed).
//!
//! Loading goes raw TOML -> overrides applied to the TOML tree -> typed `Config` (unknown keys
//! refused, with the dotted path of the offender) -> `Config::resolve` (defaults that depend on
//! other keys filled in) -> `Config::validate`. The resolved configuration is what `run.toml`
//! holds, so a run folder documents every value it used.

mod validate;

use serde::{Deserialize, Serialize};

use crate::geometry::{Axis, BodyShape, PeriodicBox};
use std::fmt;

pub use validate::{validate, validity_warnings};

/// A configuration fault: which key, and what is wrong with it.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// Dotted path of the key at fault (`domain.cells`), or empty when the file itself is bad.
    pub key: String,
    pub message: String,
}

impl ConfigError {
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self { key: key.into(), message: message.into() }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() { write!(f, "{}", self.message) } else { write!(f, "{}: {}", self.key, self.message) }
    }
}

/// Boundary condition of one axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Boundary {
    Periodic,
    /// Open boundary: zero normal gradient of velocity, zero pressure increment.
    FarField,
    /// No-slip wall.
    Wall,
}

impl Boundary {
    pub fn name(self) -> &'static str {
        match self {
            Boundary::Periodic => "periodic",
            Boundary::FarField => "far-field",
            Boundary::Wall => "wall",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DomainConfig {
    /// Box size along x, y, z.
    pub length: [f64; 3],
    /// Cells along x, y, z; dx = dy = dz is required.
    pub cells: [usize; 3],
    /// Per axis: periodic | far-field | wall. x and y must be periodic (FFT directions).
    pub boundary: [Boundary; 3],
}

impl DomainConfig {
    /// The periodic box of this domain.
    pub fn periodic_box(&self) -> PeriodicBox {
        PeriodicBox { length: self.length, periodic: self.boundary.map(|boundary| boundary == Boundary::Periodic) }
    }
}

impl Default for DomainConfig {
    fn default() -> Self {
        Self {
            length: [32.0, 32.0, 32.0],
            cells: [256, 256, 256],
            boundary: [Boundary::Periodic, Boundary::Periodic, Boundary::FarField],
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitialFlow {
    Rest,
    /// u = sin(2 pi x/Lx) cos(2 pi y/Ly), v = -cos(2 pi x/Lx) sin(2 pi y/Ly), w = 0.
    TaylorGreen,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FluidConfig {
    /// Reynolds number Re = U a / nu.
    pub re: f64,
    /// Uniform force density on the fluid (e.g. a mean pressure gradient).
    pub body_force: [f64; 3],
    pub initial: InitialFlow,
}

impl Default for FluidConfig {
    fn default() -> Self {
        Self { re: 1.0, body_force: [0.0; 3], initial: InitialFlow::Rest }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimeConfig {
    pub dt: f64,
    /// Total steps of the run.
    pub steps: u64,
    /// Collision sub-steps per fluid step (Sec. II C).
    pub collision_substeps: u32,
    /// The run stops with an error when the CFL number exceeds this.
    pub cfl_limit: f64,
}

impl Default for TimeConfig {
    fn default() -> Self {
        Self { dt: 0.002, steps: 5000, collision_substeps: 10, cfl_limit: 1.0 }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Confinement {
    None,
    /// Centres held in the plane z = domain centre, rotation only about z.
    Monolayer,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SquirmerPlacement {
    pub position: [f64; 3],
    /// Swimming direction e; normalized on load.
    pub orientation: [f64; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomPlacement {
    /// Number of squirmers; or give `area_fraction` (monolayer) / volume fraction instead.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area_fraction: Option<f64>,
    #[serde(default)]
    pub seed: u64,
    /// Smallest allowed surface gap between placed bodies, in grid cells.
    #[serde(default = "default_placement_gap")]
    pub min_gap: f64,
}

fn default_placement_gap() -> f64 {
    2.0
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SquirmersConfig {
    pub radius: f64,
    /// B1 of Eq. (2); free-space Stokes speed is 2*B1/3.
    pub b1: f64,
    /// B2/B1: < 0 pusher, > 0 puller, 0 neutral.
    pub beta: f64,
    /// rho_r = rho_s / rho_f of Eq. (15).
    pub density_ratio: f64,
    /// Fr * g/|g| of Eq. (15): gravity in units of U^2/a, zero by default.
    pub gravity: [f64; 3],
    pub confine: Confinement,
    /// Exponent m of the interior active field u_a, Eq. (3). 2 by default: the speed depends on
    /// the retraction delta as (2m + 4) delta/a, least for small m (docs/validation.md).
    pub active_exponent: u32,
    pub list: Vec<SquirmerPlacement>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub random: Option<RandomPlacement>,
}

impl Default for SquirmersConfig {
    fn default() -> Self {
        Self {
            radius: 1.0,
            b1: 1.5,
            beta: -3.0,
            density_ratio: 1.0,
            gravity: [0.0; 3],
            confine: Confinement::None,
            active_exponent: 2,
            list: Vec::new(),
            random: None,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CollisionConfig {
    /// kappa_0 of Eq. (4), per unit particle mass.
    pub stiffness: f64,
    /// d_c of Eq. (4), in grid cells (paper: 1-2). 2 by default: the repulsion must start
    /// before the delta kernels of two bodies overlap (below a gap of about 1.4 cells), or
    /// their direct forcing winds up and drives them through each other (docs/validation.md).
    pub range: f64,
}

impl Default for CollisionConfig {
    fn default() -> Self {
        Self { stiffness: 1000.0, range: 2.0 }
    }
}

/// Direct-forcing discretization of the bodies (Sec. II B-C).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ForcingConfig {
    /// How lambda, U and omega of a step are found (`crate::coupling`); it also picks the delta
    /// kernel and the layout of the points (`crate::particles::Discretization`).
    pub coupling: Coupling,
    /// Mean spacing of the collocation points in units of dx (paper: 1.0-1.2). Absent: the
    /// coupling's calibrated value ([`Coupling::point_spacing`]), written out in `run.toml`.
    pub point_spacing: Option<f64>,
    /// Retraction of the outermost shell from the surface, in units of dx (paper: 1/5-1/3).
    /// Absent: the coupling's calibrated value ([`Coupling::retraction`]).
    pub retraction: Option<f64>,
    /// Direct-forcing sweeps per step: 1 is the paper's explicit scheme; more repeat Eqs.
    /// (27)-(28) on the corrected field (multi-direct forcing, Breugem 2012).
    pub sweeps: u32,
    /// Implicit coupling: the largest velocity mismatch |U + omega x r + u_a - u| at any point
    /// that ends the iteration (a velocity; the swimming speed is 1 for B1 = 1.5).
    pub tolerance: f64,
    /// Implicit coupling: iterations per step at most (each costs about one fluid solve).
    pub max_iterations: u32,
}

impl Default for ForcingConfig {
    fn default() -> Self {
        Self {
            coupling: Coupling::Implicit,
            point_spacing: None,
            retraction: None,
            sweeps: 1,
            tolerance: 1e-3,
            max_iterations: 20,
        }
    }
}

impl ForcingConfig {
    /// The point spacing in units of dx, resolved.
    pub fn spacing(&self) -> f64 {
        self.point_spacing.unwrap_or(self.coupling.point_spacing())
    }

    /// The retraction in units of dx, resolved.
    pub fn retraction(&self) -> f64 {
        self.retraction.unwrap_or(self.coupling.retraction())
    }
}

/// The particle-fluid coupling of a step, with the discretization it was calibrated with
/// (docs/validation.md, "Particle-fluid coupling").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coupling {
    /// The paper's scheme, Eqs. (25)-(28) once per step from u* (no inner iterations), with its
    /// trilinear kernel and Fibonacci shells.
    Explicit,
    /// lambda^{n+1}, U^{n+1}, omega^{n+1} solved together with the fluid step, so the fluid
    /// inside every body follows its rigid motion plus u_a at the end of the step; Roma's
    /// three-point kernel and mirrored shells. The default: at the paper's viscous number of 5
    /// it is the scheme that swims at the right speed (docs/validation.md).
    Implicit,
}

impl Coupling {
    /// Calibrated point spacing / dx. Explicit: 1.2 (at 1.0 lambda creeps for thousands of
    /// steps). Implicit: 1.5 (the point response is then well conditioned with Roma's kernel).
    pub fn point_spacing(self) -> f64 {
        match self {
            Coupling::Explicit => 1.2,
            Coupling::Implicit => 1.5,
        }
    }

    /// The closest point spacing / dx the coupling is stable with. Implicit: 1.4; in a box of 4
    /// radii at a/dx 8 and viscous number 0.4, points 1.2 dx apart diverged within 450 steps and
    /// 1.3 needed ever more iterations (docs/validation.md, "The divergence at viscous number
    /// 0.4, explained").
    pub fn smallest_point_spacing(self) -> f64 {
        match self {
            Coupling::Explicit => 0.5,
            Coupling::Implicit => 1.4,
        }
    }

    /// Calibrated retraction / dx. Explicit: 0.32 (squirmer speed within 1.2% of U0 at a/dx 8
    /// and 16 at small viscous numbers). Implicit: 0.44 (sphere-array drag within 0.2% of Zick
    /// & Homsy at a/dx 5 and 8).
    pub fn retraction(self) -> f64 {
        match self {
            Coupling::Explicit => 0.32,
            Coupling::Implicit => 0.44,
        }
    }
}

/// An obstacle's shape and sizes as the file gives them: the `shape` key names the variant and
/// the variant's own keys follow in the same `[[obstacles]]` table. Every size has a default,
/// written out in `run.toml`; a key the shape does not use is refused.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "kebab-case")]
pub enum ObstacleShape {
    Sphere(SphereSize),
    Cylinder(CylinderSize),
    Wedge(WedgeSize),
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SphereSize {
    pub radius: f64,
}

impl Default for SphereSize {
    fn default() -> Self {
        Self { radius: 1.0 }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CylinderSize {
    pub radius: f64,
    pub height: f64,
}

impl Default for CylinderSize {
    fn default() -> Self {
        Self { radius: 3.0, height: 2.0 }
    }
}

/// The wedge-like cylinder of Fig. 11a (`geometry::BodyShape::Wedge`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WedgeSize {
    /// Arm length l.
    pub arm_length: f64,
    /// Arm thickness w.
    pub thickness: f64,
    /// Opening angle gamma, in degrees.
    pub opening_angle: f64,
    pub height: f64,
}

impl Default for WedgeSize {
    fn default() -> Self {
        Self { arm_length: 6.0, thickness: 1.0, opening_angle: 60.0, height: 2.0 }
    }
}

impl ObstacleShape {
    pub fn name(&self) -> &'static str {
        match self {
            ObstacleShape::Sphere(_) => "sphere",
            ObstacleShape::Cylinder(_) => "cylinder",
            ObstacleShape::Wedge(_) => "wedge",
        }
    }

    /// Each size with its key, in the order of the table.
    pub fn sizes(&self) -> Vec<(&'static str, f64)> {
        match *self {
            ObstacleShape::Sphere(SphereSize { radius }) => vec![("radius", radius)],
            ObstacleShape::Cylinder(CylinderSize { radius, height }) => vec![("radius", radius), ("height", height)],
            ObstacleShape::Wedge(WedgeSize { arm_length, thickness, opening_angle, height }) => vec![
                ("arm_length", arm_length),
                ("thickness", thickness),
                ("opening_angle", opening_angle),
                ("height", height),
            ],
        }
    }

    /// The body this describes (the sizes are checked by `validate`).
    pub fn body_shape(&self) -> BodyShape {
        match *self {
            ObstacleShape::Sphere(SphereSize { radius }) => BodyShape::Sphere { radius },
            ObstacleShape::Cylinder(CylinderSize { radius, height }) => BodyShape::Cylinder { radius, height },
            ObstacleShape::Wedge(WedgeSize { arm_length, thickness, opening_angle, height }) => {
                BodyShape::Wedge { arm_length, thickness, opening_angle_radians: opening_angle.to_radians(), height }
            }
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObstacleMotion {
    Free,
    Fixed,
}

/// One rigid obstacle. Unknown keys are refused by the shape's own table, which receives every
/// key this one does not name (serde cannot deny unknown fields around a flattened field).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleConfig {
    #[serde(flatten)]
    pub shape: ObstacleShape,
    pub center: [f64; 3],
    #[serde(default = "default_motion")]
    pub motion: ObstacleMotion,
    /// Rotation of the body about z, in degrees (the wedge's axis of symmetry starts along +x).
    #[serde(default)]
    pub angle: f64,
    #[serde(default = "default_density_ratio")]
    pub density_ratio: f64,
    /// Prescribed angular velocity of a `fixed` obstacle (e.g. the rotating sphere of Hofmann
    /// et al.); its logged T_H is then the torque that turns it.
    #[serde(default)]
    pub spin: [f64; 3],
}

fn default_motion() -> ObstacleMotion {
    ObstacleMotion::Free
}

fn default_density_ratio() -> f64 {
    1.0
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneConfig {
    /// Channel is `/fields/<name>`.
    pub name: String,
    pub normal: Axis,
    /// Coordinate along the normal, sampled there by linear interpolation between the two
    /// cell-centre layers around it.
    pub coordinate: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// `/particles`, `/obstacles`, `/diagnostics` cadence, in steps.
    pub log_every: u64,
    /// `/fields/*` cadence, in steps.
    pub field_every: u64,
    pub checkpoint_every: u64,
    /// Checkpoints kept in the run folder (newest first); older ones are deleted.
    pub keep_checkpoints: usize,
    /// Field sample planes; empty means one z plane through the domain centre.
    pub planes: Vec<PlaneConfig>,
    /// Also write `/foxglove/scene` (foxglove.SceneUpdate) and `/foxglove/grid/<name>`.
    pub foxglove: bool,
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            log_every: 10,
            field_every: 100,
            checkpoint_every: 1000,
            keep_checkpoints: 3,
            planes: Vec::new(),
            foxglove: false,
        }
    }
}

/// The whole configuration of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    pub domain: DomainConfig,
    pub fluid: FluidConfig,
    pub time: TimeConfig,
    pub squirmers: SquirmersConfig,
    pub collision: CollisionConfig,
    pub forcing: ForcingConfig,
    pub obstacles: Vec<ObstacleConfig>,
    pub output: OutputConfig,
}

/// The embedded default run (`squirm run` without a file), the same bytes as
/// `runs/quickstart.toml`.
pub const QUICKSTART_TOML: &str = include_str!("../../runs/quickstart.toml");

impl Config {
    /// Parse TOML text, apply `KEY=VALUE` overrides, resolve defaults and validate.
    pub fn from_toml_with_overrides(text: &str, overrides: &[String]) -> Result<Config, ConfigError> {
        let table: toml::Table =
            text.parse().map_err(|error: toml::de::Error| ConfigError::new("", located(text, &error)))?;
        let mut tree = toml::Value::Table(table);
        for assignment in overrides {
            apply_override(&mut tree, assignment)?;
        }
        let mut config: Config = serde_path_to_error::deserialize(tree).map_err(|error| {
            let key = error.path().to_string();
            let key = if key == "." { String::new() } else { key };
            ConfigError::new(key, one_line(&error.into_inner().to_string()))
        })?;
        config.resolve();
        validate(&config)?;
        Ok(config)
    }

    /// Fill in defaults that depend on other keys.
    fn resolve(&mut self) {
        let forcing = &mut self.forcing;
        forcing.point_spacing = Some(forcing.spacing());
        forcing.retraction = Some(forcing.retraction());
        if self.output.planes.is_empty() {
            self.output.planes.push(PlaneConfig {
                name: "mid_z".into(),
                normal: Axis::Z,
                coordinate: 0.5 * self.domain.length[2],
            });
        }
    }

    /// The resolved configuration as TOML, every default written out.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a validated configuration always serializes")
    }

    /// How many squirmers the run asks for: the random count (an `area_fraction` of the x-y
    /// plane turned into one) or the list's length.
    pub fn requested_squirmers(&self) -> usize {
        let squirmers = &self.squirmers;
        let [lx, ly, _] = self.domain.length;
        match &squirmers.random {
            Some(RandomPlacement { count: Some(count), .. }) => *count,
            Some(RandomPlacement { area_fraction: Some(fraction), .. }) => {
                (fraction * lx * ly / (std::f64::consts::PI * squirmers.radius * squirmers.radius)).round() as usize
            }
            Some(_) => 0,
            None => squirmers.list.len(),
        }
    }

    /// Grid spacing (dx = dy = dz after validation).
    pub fn dx(&self) -> f64 {
        self.domain.length[0] / self.domain.cells[0] as f64
    }
}

/// A TOML syntax error with the line and column where it starts.
fn located(text: &str, error: &toml::de::Error) -> String {
    let message = one_line(error.message());
    let Some(before) = error.span().and_then(|span| text.get(..span.start)) else {
        return message;
    };
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |current| current.chars().count()) + 1;
    format!("line {line}, column {column}: {message}")
}

fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// `--set a.b.c=VALUE`: VALUE is read as a TOML value (`1.0`, `[1, 2, 3]`, `"wall"`), or as a bare
/// string when it is not one (`--set domain.boundary=[periodic,periodic,wall]` is not; quote it).
/// A numeric segment indexes an array (`obstacles.0.center`).
fn apply_override(tree: &mut toml::Value, assignment: &str) -> Result<(), ConfigError> {
    let Some((path, raw_value)) = assignment.split_once('=') else {
        return Err(ConfigError::new(assignment, "--set needs KEY=VALUE, e.g. --set fluid.re=0.1"));
    };
    let path = path.trim();
    let value = parse_override_value(raw_value.trim());
    let segments: Vec<&str> = path.split('.').collect();
    if segments.iter().any(|s| s.is_empty()) {
        return Err(ConfigError::new(path, "empty segment in dotted key"));
    }
    let mut node = tree;
    for (depth, segment) in segments.iter().enumerate() {
        let last = depth + 1 == segments.len();
        node = match node {
            toml::Value::Table(table) => {
                if last {
                    table.insert((*segment).to_string(), value);
                    return Ok(());
                }
                table.entry((*segment).to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(array) => {
                let index: usize = segment
                    .parse()
                    .map_err(|_| ConfigError::new(path, format!("`{segment}` must be an array index")))?;
                let length = array.len();
                let Some(element) = array.get_mut(index) else {
                    return Err(ConfigError::new(
                        path,
                        format!("index {index} is past the end of an array of {length}"),
                    ));
                };
                if last {
                    *element = value;
                    return Ok(());
                }
                element
            }
            _ => {
                return Err(ConfigError::new(path, format!("`{segment}` is inside a value that is not a table")));
            }
        };
    }
    Ok(())
}

fn parse_override_value(raw: &str) -> toml::Value {
    let wrapped = format!("value = {raw}");
    match wrapped.parse::<toml::Table>() {
        Ok(mut table) => table.remove("value").unwrap_or(toml::Value::String(raw.to_string())),
        Err(_) => toml::Value::String(raw.to_string()),
    }
}
