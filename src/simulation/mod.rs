//! The model: [`State`] (everything a restart needs, and nothing else) and [`Simulation`]
//! (the state plus the workspace of plans and scratch, rebuilt from the configuration). One
//! call of [`Simulation::step`] is one time step of the paper's scheme, stage by stage:
//!
//! 1. spread lambda^n onto the grid (the body force of Eq. 18);
//! 2. fluid sub-problem, Eqs. (18)-(20): u*, p^{n+1}; with `forcing.coupling = "implicit"`,
//!    then u*, p^{n+1} and lambda iterated to the coupled solution of the step
//!    (`crate::coupling`);
//! 3. rigid motion, Eqs. (25)-(26): U^{n+1}, omega^{n+1} (`crate::rigid_motion`);
//! 4. collision sub-steps: the forces of Eq. (4) (`crate::collisions`) and the move of Eq. (29)
//!    (`crate::rigid_motion`): F_C, X^{n+1}, orientation;
//! 5. direct forcing, Eqs. (27)-(28): lambda^{n+1}, u^{n+1}; loads F_H, T_H (Eqs. 10-11).
//!
//! The simulation never does I/O: outputs are fired by the run loop (`run_loop`) through the
//! [`Observer`] trait, at the steps the output schedule (`outputs`) names.

pub mod observe;
pub mod outputs;
pub mod records;
pub mod serialize;
pub mod split;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use crate::collisions::CollisionModel;
use crate::config::{Boundary, Config, ConfigError, Coupling};
use crate::coupling::response::PointResponse;
use crate::coupling::{self, CouplingReport, CouplingSettings};
use crate::fluid::{FluidParameters, FluidSolver, FluidState, diagnostics};
use crate::grid::{Grid, RanksGrid, VectorField};
use crate::particles::forcing::{self, ForcingParameters};
use crate::particles::placement::initial_bodies;
use crate::particles::squirmer::SquirmerModel;
use crate::particles::{Body, BodyKind, Discretization, delta};
use crate::ranks::Ranks;
use crate::reduce::{max_abs, max_across};
use crate::rigid_motion;

/// The complete solver state: fields, history terms, bodies with their Lagrangian forcing,
/// step and time.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    pub step: u64,
    pub time: f64,
    pub fluid: FluidState,
    /// Squirmers first (ids 0..), then obstacles in configuration order.
    pub bodies: Vec<Body>,
    /// Contacts at the end of the last step.
    pub contacts: u64,
    /// What the implicit coupling's iteration learnt in the last steps (empty in the explicit
    /// coupling).
    pub coupling_history: coupling::History,
}

/// Wall time of the stages of one step.
#[derive(Debug, Clone, Copy, Default)]
pub struct StageTimes {
    /// Spreading lambda^n, the implicit coupling, Eqs. (25)-(26) and Eqs. (27)-(28).
    pub particles: std::time::Duration,
    /// Eqs. (18)-(20).
    pub fluid: std::time::Duration,
    /// Collision sub-steps with Eq. (29).
    pub collisions: std::time::Duration,
    /// Blow-up checks.
    pub health: std::time::Duration,
}

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq)]
pub struct BlowUp {
    pub step: u64,
    pub quantity: String,
    pub value: f64,
}

impl std::fmt::Display for BlowUp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the run blew up at step {}: {} = {}", self.step, self.quantity, self.value)
    }
}

/// Receives the simulation after every step (outputs, checkpoints, progress).
pub trait Observer {
    type Error;
    fn after_step(&mut self, simulation: &Simulation) -> Result<(), Self::Error>;
}

/// State plus workspace.
pub struct Simulation {
    pub config: Config,
    pub grid: Grid,
    pub state: State,
    pub squirmer: SquirmerModel,
    fluid_solver: FluidSolver,
    forcing_field: VectorField,
    forcing_parameters: ForcingParameters,
    pub(crate) collision_model: CollisionModel,
    /// What the implicit coupling of the last step did (zero iterations in the explicit
    /// scheme); workspace, not state: every step recomputes it.
    pub coupling: CouplingReport,
    /// Per body, the implicit coupling's measured point response (empty in the explicit
    /// scheme); workspace, rebuilt from the configuration.
    point_responses: Vec<Option<Arc<PointResponse>>>,
}

impl Simulation {
    /// The state at t = 0 of a validated configuration.
    pub fn new(config: &Config) -> Result<Self, ConfigError> {
        Self::on_ranks(config, Ranks::SINGLE, None)
    }

    /// This rank's part of the state at t = 0: its pencil of the fields (`grid::decomposition`,
    /// in `layout` or the one it picks; all of them on one rank) and every body. Refused when
    /// the layout is not the rank count or the rows and planes do not go round the ranks.
    pub fn on_ranks(config: &Config, ranks: Ranks, layout: Option<RanksGrid>) -> Result<Self, ConfigError> {
        let whole = ranks.size() == 1 && layout.is_none();
        let grid = if whole { grid_of(config) } else { grid_of(config).split(ranks, layout)? };
        let initial = initial_bodies(config)?;
        let state = State {
            step: 0,
            time: 0.0,
            fluid: FluidState::initial(&grid, config.fluid.initial),
            bodies: initial.bodies,
            contacts: 0,
            coupling_history: coupling::History::default(),
        };
        let squirmers = &config.squirmers;
        let squirmer = SquirmerModel {
            radius: squirmers.radius,
            b1: squirmers.b1,
            b2: squirmers.beta * squirmers.b1,
            exponent: squirmers.active_exponent as i32,
        };
        let squirmer_mass = squirmers.density_ratio * 4.0 / 3.0 * std::f64::consts::PI * squirmers.radius.powi(3);
        let walls_z = (config.domain.boundary[2] == Boundary::Wall).then_some((0.0, config.domain.length[2]));
        let collision_model = CollisionModel {
            squirmer_radius: squirmers.radius,
            force_at_contact: config.collision.stiffness * squirmer_mass,
            range: config.collision.range * grid.spacing,
            substeps: config.time.collision_substeps,
            periodic_box: config.domain.periodic_box(),
            walls_z,
            obstacle_shapes: initial.obstacle_shapes,
        };
        let discretization = Discretization::of(config.forcing.coupling);
        let point_responses = if config.forcing.coupling == Coupling::Implicit {
            coupling::measure_responses(
                &state.bodies,
                discretization.kernel,
                grid.spacing,
                &FluidParameters::from_config(config),
            )
        } else {
            Vec::new()
        };
        let outermost = squirmers.radius - config.forcing.retraction() * grid.spacing;
        Ok(Self {
            config: config.clone(),
            point_responses,
            fluid_solver: FluidSolver::new(&grid, FluidParameters::from_config(config)),
            forcing_field: VectorField::zeros(&grid),
            forcing_parameters: ForcingParameters {
                dt: config.time.dt,
                gravity: squirmers.gravity,
                squirmer,
                kernel: discretization.kernel,
                active_stretch: discretization.active_stretch(squirmers.radius, outermost, grid.spacing),
            },
            collision_model,
            coupling: CouplingReport::default(),
            squirmer,
            grid,
            state,
        })
    }

    /// One time step (stages as in the module documentation).
    pub fn step(&mut self) -> Result<(), BlowUp> {
        self.step_timed().map(|_| ())
    }

    /// One time step, returning the wall time of each stage (for benchmarks; the clock never
    /// touches the state).
    pub fn step_timed(&mut self) -> Result<StageTimes, BlowUp> {
        let dt = self.config.time.dt;
        let state = &mut self.state;
        let clock = std::time::Instant::now();
        forcing::spread_lambda(&self.grid, self.forcing_parameters.kernel, &state.bodies, &mut self.forcing_field);
        let spread = clock.elapsed();
        let samples = forcing::sample_points(&state.bodies, &self.forcing_parameters);
        let settings = &self.config.forcing;
        let (fluid, coupled) = if settings.coupling == Coupling::Implicit && !state.bodies.is_empty() {
            let kernel = self.forcing_parameters.kernel;
            let near = delta::reached_planes(&self.grid, kernel, samples.iter().flat_map(|sample| &sample.positions));
            self.fluid_solver.advance_near(&mut state.fluid, &self.forcing_field, &near);
            let advanced = clock.elapsed();
            self.coupling = coupling::solve_implicit(
                &mut self.fluid_solver,
                &mut state.fluid,
                &mut state.bodies,
                &samples,
                &near,
                &self.forcing_parameters,
                &CouplingSettings {
                    tolerance: settings.tolerance,
                    max_iterations: settings.max_iterations,
                    responses: &self.point_responses,
                },
                &mut state.coupling_history,
                &mut self.forcing_field,
            );
            let coupled = clock.elapsed();
            self.fluid_solver.finish_step(&mut state.fluid, &mut self.forcing_field, &near);
            let finished = clock.elapsed();
            // The fluid stage is the step's own (begun, then finished); the coupling's
            // iterations count with the particles.
            (advanced + (finished - coupled) - spread, coupled - advanced)
        } else {
            self.fluid_solver.advance(&mut state.fluid, &self.forcing_field);
            (clock.elapsed() - spread, Duration::ZERO)
        };
        let after_fluid = clock.elapsed();
        rigid_motion::update_velocities(
            &self.grid,
            &state.fluid.velocity,
            &mut state.bodies,
            &samples,
            &self.forcing_parameters,
        );
        let rigid = clock.elapsed();
        state.contacts = rigid_motion::collision_substeps(&self.collision_model, &mut state.bodies, dt);
        let collided = clock.elapsed();
        forcing::correct_velocity(
            &self.grid,
            self.forcing_parameters.kernel,
            &mut state.fluid.velocity,
            &mut state.bodies,
            &samples,
            dt,
            self.config.forcing.sweeps,
        );
        let corrected = clock.elapsed();
        state.step += 1;
        state.time = state.step as f64 * dt;
        self.check_health()?;
        Ok(StageTimes {
            particles: spread + coupled + (rigid - after_fluid) + (corrected - collided),
            fluid,
            collisions: collided - rigid,
            health: clock.elapsed() - corrected,
        })
    }

    /// Bytes held by the state and the workspace, for memory-per-cell figures.
    pub fn memory_bytes(&self) -> usize {
        // Velocity and H^{n-1}.
        let fields: usize = self.state.fluid.velocity.components.iter().map(|c| c.data.len()).sum::<usize>() * 2
            + self.state.fluid.pressure.data.len()
            + self.forcing_field.components.iter().map(|c| c.data.len()).sum::<usize>();
        fields * 8 + self.fluid_solver.workspace_bytes()
    }

    /// Stop on a non-finite value or a CFL number above `time.cfl_limit`.
    fn check_health(&self) -> Result<(), BlowUp> {
        let step = self.state.step;
        let mut speed_sum = 0.0;
        for (name, component) in ["u", "v", "w"].iter().zip(&self.state.fluid.velocity.components) {
            let max = max_across(self.grid.pencils.ranks, max_abs(&component.data));
            if !max.is_finite() {
                return Err(BlowUp { step, quantity: format!("max |{name}|"), value: max });
            }
            speed_sum += max;
        }
        let cfl = self.config.time.dt * speed_sum / self.grid.spacing;
        if cfl > self.config.time.cfl_limit {
            return Err(BlowUp {
                step,
                quantity: format!("CFL number (limit time.cfl_limit = {})", self.config.time.cfl_limit),
                value: cfl,
            });
        }
        for (index, body) in self.state.bodies.iter().enumerate() {
            let values = body.rigid.position.iter().chain(&body.rigid.velocity).chain(&body.rigid.angular_velocity);
            if values.clone().any(|v| !v.is_finite()) {
                return Err(BlowUp { step, quantity: format!("state of body {index}"), value: f64::NAN });
            }
        }
        Ok(())
    }

    pub fn flow_diagnostics(&self) -> diagnostics::FlowDiagnostics {
        diagnostics::measure(&self.grid, &self.state.fluid, self.config.time.dt)
    }

    pub fn squirmers(&self) -> impl Iterator<Item = &Body> {
        self.state.bodies.iter().filter(|b| b.kind == BodyKind::Squirmer)
    }
}

/// Advance until `end_step` or until `stop` is raised (checked between steps, and agreed by
/// every rank, so that all stop after the same step), calling the observer after every step.
pub fn run_loop<O: Observer>(
    simulation: &mut Simulation,
    end_step: u64,
    observer: &mut O,
    stop: &AtomicBool,
) -> Result<RunEnd, RunFailure<O::Error>> {
    while simulation.state.step < end_step {
        if simulation.grid.pencils.ranks.any(stop.load(Ordering::Relaxed)) {
            return Ok(RunEnd::Interrupted);
        }
        simulation.step().map_err(RunFailure::BlowUp)?;
        observer.after_step(simulation).map_err(RunFailure::Output)?;
    }
    Ok(RunEnd::Completed)
}

/// How a run loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunEnd {
    Completed,
    Interrupted,
}

/// A failed run loop.
#[derive(Debug)]
pub enum RunFailure<E> {
    BlowUp(BlowUp),
    Output(E),
}

/// The grid of a configuration.
pub fn grid_of(config: &Config) -> Grid {
    Grid::new(config.domain.cells, config.domain.length, config.domain.boundary[2])
}
