//! The fluid sub-problem of the fractional-step scheme (paper Sec. II C, Eqs. 16-20):
//! Crank-Nicolson viscous term, second-order Adams-Bashforth convection, incremental pressure
//! projection, on the MAC grid of `grid`.
//!
//! Stage by stage, one call of [`FluidSolver::advance`]:
//! 1. `momentum_right_hand_side`: u^n + dt [-grad p^n - (3 H^n - H^{n-1})/2 + lap(u^n)/(2 Re) +
//!    f + lambda^n], H = (u . grad) u in divergence form (Eq. 18, right side). On the very first
//!    step there is no H^{n-1}; we take H^{-1} = H^0 (a forward-Euler convection step), the
//!    usual start of AB2, whose O(dt) error enters once.
//! 2. `helmholtz`: (1 - dt/(2 Re) lap) u# = rhs, per component (Eq. 18).
//! 3. `pressure_poisson`: lap(phi) = div(u#)/dt (Eq. 19).
//! 4. `project`: u* = u# - dt grad(phi), p^{n+1} = p^n + phi (Eq. 20).
//!
//! The body-force field (`forcing`, the spread lambda^n of the particle step) and the uniform
//! `fluid.body_force` enter the right-hand side of stage 1.
//!
//! The step is affine in the body force, so [`FluidSolver::respond`] gives what a change of it
//! would have changed (stages 2-4 on dt times the change): the implicit particle-fluid
//! coupling (`crate::coupling`) iterates on that without repeating stage 1.

pub mod diagnostics;
mod operators;

use crate::config::{Config, InitialFlow};
use crate::grid::{Field, Grid, Location, Padded, VELOCITY_LOCATIONS, VectorField, fill_padded};
use crate::spectral::{SpectralSolver, Unknown};
use rayon::prelude::*;

/// Everything of the fluid that the next step needs: the state a restart saves.
#[derive(Debug, Clone, PartialEq)]
pub struct FluidState {
    pub velocity: VectorField,
    pub pressure: Field,
    /// H^{n-1} of the Adams-Bashforth term; `None` before the first step.
    pub previous_convection: Option<VectorField>,
}

impl FluidState {
    /// The initial flow of `fluid.initial`.
    pub fn initial(grid: &Grid, initial: InitialFlow) -> Self {
        let mut velocity = VectorField::zeros(grid);
        if initial == InitialFlow::TaylorGreen {
            let two_pi = 2.0 * std::f64::consts::PI;
            let [lx, ly, _] = grid.length;
            for (component, location) in [(0, Location::FaceX), (1, Location::FaceY)] {
                let field = &mut velocity.components[component];
                let [nx, ny, nz] = field.shape;
                for k in 0..nz {
                    for j in 0..ny {
                        for i in 0..nx {
                            let [x, y, _] = grid.node_position(location, [i, j, k]);
                            let (sx, cx) = (libm::sin(two_pi * x / lx), libm::cos(two_pi * x / lx));
                            let (sy, cy) = (libm::sin(two_pi * y / ly), libm::cos(two_pi * y / ly));
                            let index = field.index(i, j, k);
                            field.data[index] = if component == 0 { sx * cy } else { -cx * sy };
                        }
                    }
                }
            }
        }
        Self { velocity, pressure: Field::zeros(grid.shape(Location::Centre)), previous_convection: None }
    }
}

/// Physical parameters of the fluid step.
#[derive(Debug, Clone, PartialEq)]
pub struct FluidParameters {
    pub reynolds: f64,
    pub dt: f64,
    pub body_force: [f64; 3],
}

impl FluidParameters {
    pub fn from_config(config: &Config) -> Self {
        Self { reynolds: config.fluid.re, dt: config.time.dt, body_force: config.fluid.body_force }
    }
}

/// Solver plans and scratch (never saved: rebuilt from the configuration).
pub struct FluidSolver {
    pub grid: Grid,
    pub parameters: FluidParameters,
    velocity_solvers: [SpectralSolver; 3],
    pressure_solver: SpectralSolver,
    padded: [Padded; 3],
    convection: VectorField,
    pressure_increment: Field,
}

impl FluidSolver {
    pub fn new(grid: &Grid, parameters: FluidParameters) -> Self {
        Self {
            grid: grid.clone(),
            parameters,
            velocity_solvers: VELOCITY_LOCATIONS.map(|location| SpectralSolver::new(grid, Unknown::Velocity(location))),
            pressure_solver: SpectralSolver::new(grid, Unknown::PressureIncrement),
            padded: VELOCITY_LOCATIONS.map(|location| Padded::for_shape(grid.shape(location))),
            convection: VectorField::zeros(grid),
            pressure_increment: Field::zeros(grid.shape(Location::Centre)),
        }
    }

    /// Bytes of workspace held per cell (plans excluded).
    pub fn workspace_bytes(&self) -> usize {
        let fields: usize = self.padded.iter().map(|p| p.data.len()).sum::<usize>()
            + self.convection.components.iter().map(|c| c.data.len()).sum::<usize>()
            + self.pressure_increment.data.len();
        fields * 8
            + self.velocity_solvers.iter().map(SpectralSolver::workspace_bytes).sum::<usize>()
            + self.pressure_solver.workspace_bytes()
    }

    /// Advance u^n, p^n to u*, p^{n+1} (Eqs. 18-20). `forcing` is the Eulerian body force of the
    /// particles (the spread lambda^n), added to the uniform body force.
    pub fn advance(&mut self, state: &mut FluidState, forcing: &VectorField) {
        self.momentum_right_hand_side(state, forcing);
        // H^n becomes the next step's H^{n-1}; the old buffer is reused for the next H.
        match &mut state.previous_convection {
            Some(previous) => std::mem::swap(previous, &mut self.convection),
            None => state.previous_convection = Some(self.convection.clone()),
        }
        self.helmholtz(state);
        self.pressure_poisson(&state.velocity);
        self.project(state);
    }

    /// Add to u*, p^{n+1} (the result of [`Self::advance`]) what `forcing_change` added to the
    /// body force of that step would have added: stages 2-4 applied to dt times it (the
    /// boundary conditions are homogeneous, so the difference obeys them too). The change is
    /// overwritten with scratch.
    pub fn respond(&mut self, state: &mut FluidState, forcing_change: &mut VectorField) {
        let dt = self.parameters.dt;
        for component in &mut forcing_change.components {
            component.data.par_iter_mut().for_each(|value| *value *= dt);
        }
        self.hold_wall_faces(&mut forcing_change.components[2]);
        let coefficient = -0.5 * dt / self.parameters.reynolds;
        for (solver, component) in self.velocity_solvers.iter_mut().zip(forcing_change.components.iter_mut()) {
            solver.solve(component, 1.0, coefficient);
        }
        self.pressure_poisson(forcing_change);
        operators::subtract_gradient(&self.grid, &self.pressure_increment, dt, &mut forcing_change.components);
        for (velocity, change) in state.velocity.components.iter_mut().zip(&forcing_change.components) {
            velocity.data.par_iter_mut().zip(&change.data).for_each(|(u, du)| *u += du);
        }
        state.pressure.data.par_iter_mut().zip(&self.pressure_increment.data).for_each(|(p, phi)| *p += phi);
    }

    /// Stage 1: the right-hand side of Eq. (18), written into `state.velocity`; H^n is left in
    /// `self.convection`.
    fn momentum_right_hand_side(&mut self, state: &mut FluidState, forcing: &VectorField) {
        let grid = &self.grid;
        let FluidParameters { reynolds, dt, body_force } = self.parameters;
        for (component, location) in VELOCITY_LOCATIONS.iter().enumerate() {
            fill_padded(grid, &state.velocity.components[component], *location, &mut self.padded[component]);
        }
        for component in 0..3 {
            operators::convection(grid, &self.padded, component, &mut self.convection.components[component]);
        }
        let previous = state.previous_convection.as_ref().unwrap_or(&self.convection);
        for component in 0..3 {
            let terms = operators::ExplicitTerms {
                padded: &self.padded[component],
                convection_now: &self.convection.components[component].data,
                convection_before: &previous.components[component].data,
                forcing: &forcing.components[component].data,
                uniform_force: body_force[component],
                half_viscosity: 0.5 / reynolds,
                dt,
            };
            operators::add_explicit_terms(grid, &terms, &mut state.velocity.components[component]);
        }
        operators::subtract_gradient(grid, &state.pressure, dt, &mut state.velocity.components);
        self.hold_wall_faces(&mut state.velocity.components[2]);
    }

    /// w stays zero on wall faces (the fixed rows of the w solver).
    fn hold_wall_faces(&self, w: &mut Field) {
        if self.grid.boundary_z == crate::config::Boundary::Wall {
            let plane = w.plane_len();
            let last = w.shape[2] - 1;
            w.data[..plane].fill(0.0);
            w.data[last * plane..].fill(0.0);
        }
    }

    /// Stage 2: Crank-Nicolson Helmholtz solves (Eq. 18), u# in `state.velocity`.
    fn helmholtz(&mut self, state: &mut FluidState) {
        let coefficient = -0.5 * self.parameters.dt / self.parameters.reynolds;
        for (solver, component) in self.velocity_solvers.iter_mut().zip(state.velocity.components.iter_mut()) {
            solver.solve(component, 1.0, coefficient);
        }
    }

    /// Stage 3: lap(phi) = div(u#)/dt (Eq. 19).
    fn pressure_poisson(&mut self, velocity: &VectorField) {
        operators::divergence(&self.grid, &velocity.components, &mut self.pressure_increment);
        let inverse_dt = 1.0 / self.parameters.dt;
        self.pressure_increment.data.iter_mut().for_each(|value| *value *= inverse_dt);
        self.pressure_solver.solve(&mut self.pressure_increment, 0.0, 1.0);
    }

    /// Stage 4: u* = u# - dt grad(phi), p^{n+1} = p^n + phi (Eq. 20).
    fn project(&mut self, state: &mut FluidState) {
        operators::subtract_gradient(
            &self.grid,
            &self.pressure_increment,
            self.parameters.dt,
            &mut state.velocity.components,
        );
        state.pressure.data.iter_mut().zip(&self.pressure_increment.data).for_each(|(p, phi)| *p += phi);
    }
}
