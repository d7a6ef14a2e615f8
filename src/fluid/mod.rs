//! The fluid sub-problem of the fractional-step scheme (paper Sec. II C, Eqs. 16-20):
//! Crank-Nicolson viscous term, second-order Adams-Bashforth convection, incremental pressure
//! projection, on the MAC grid of `grid`.
//!
//! Stage by stage, one call of [`FluidSolver::advance`]:
//! 1. `momentum_right_hand_side`: u^n + dt [-grad p^n - (3 H^n - H^{n-1})/2 + lap(u^n)/(2 Re) +
//!    f + lambda^n], H = (u . grad) u in divergence form (Eq. 18, right side). On the very first
//!    step there is no H^{n-1}; we take H^{-1} = H^0 (a forward-Euler convection step), the
//!    usual start of AB2, whose O(dt) error enters once.
//!    Convection, the explicit viscous term and the pressure gradient are one pass per component.
//! 2. Helmholtz: (1 - dt/(2 Re) lap) u# = rhs, per component (Eq. 18).
//! 3. Poisson: lap(phi) = div(u#)/dt (Eq. 19).
//! 4. Projection: u* = u# - dt grad(phi), p^{n+1} = p^n + phi (Eq. 20).
//!
//! Stages 2-4 are one trip through Fourier space (`spectral::Projection`): every operator there
//! is diagonal along x and y (and a periodic z), a tridiagonal solve along a bounded z, so the
//! three solves, the divergence and the gradient happen per z-line between one forward
//! transform per component and one inverse transform per component plus one for phi.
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
use crate::grid::{
    Field, Grid, Location, Padded, Planes, Side, VELOCITY_LOCATIONS, VectorField, fill_padded, neighbour_planes,
    neighbour_rows,
};
use crate::spectral::{Pressure, Projection, Store};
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
                let [nx, ny, _] = field.shape;
                let (first_plane, first_row) = (grid.pencils.own().start, grid.pencils.own_rows().start);
                // Plane by plane in parallel: 256^3 takes 67 M sines and cosines.
                field.data.par_chunks_mut(nx * ny).enumerate().for_each(|(local_k, plane)| {
                    let k = first_plane + local_k;
                    for j in 0..ny {
                        for i in 0..nx {
                            let [x, y, _] = grid.node_position(location, [i, first_row + j, k]);
                            let (sx, cx) = (libm::sin(two_pi * x / lx), libm::cos(two_pi * x / lx));
                            let (sy, cy) = (libm::sin(two_pi * y / ly), libm::cos(two_pi * y / ly));
                            plane[i + nx * j] = if component == 0 { sx * cy } else { -cx * sy };
                        }
                    }
                });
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
    /// Stages 2-4 in Fourier space, with the spectra of u, v, w and phi.
    projection: Projection,
    padded: [Padded; 3],
}

impl FluidSolver {
    pub fn new(grid: &Grid, parameters: FluidParameters) -> Self {
        Self {
            grid: grid.clone(),
            parameters,
            projection: Projection::new(grid),
            padded: VELOCITY_LOCATIONS.map(|location| Padded::for_shape(grid.shape(location))),
        }
    }

    /// Bytes of workspace held per cell (plans excluded).
    pub fn workspace_bytes(&self) -> usize {
        self.padded.iter().map(|p| p.data.len()).sum::<usize>() * 8 + self.projection.workspace_bytes()
    }

    /// Advance u^n, p^n to u*, p^{n+1} (Eqs. 18-20). `forcing` is the Eulerian body force of the
    /// particles (the spread lambda^n), added to the uniform body force.
    pub fn advance(&mut self, state: &mut FluidState, forcing: &VectorField) {
        self.momentum_right_hand_side(state, forcing);
        let coefficient = self.helmholtz_coefficient();
        let (velocity, dt) = (&state.velocity.components, self.parameters.dt);
        self.projection.solve(velocity, Planes::All, Planes::All, Pressure::Keep, coefficient, dt);
        self.projection.write_velocity(&mut state.velocity.components, Planes::All, Store::Overwrite);
        self.projection.add_pressure_increment(&mut state.pressure);
    }

    /// Add to u*, p^{n+1} (the result of [`Self::advance`]) what `forcing_change` added to the
    /// body force of that step would have added: stages 2-4 applied to dt times it (the
    /// boundary conditions are homogeneous, so the difference obeys them too). The change is
    /// overwritten with scratch.
    pub fn respond(&mut self, state: &mut FluidState, forcing_change: &mut VectorField) {
        self.scale_forcing_change(forcing_change, Planes::All);
        let (coefficient, dt) = (self.helmholtz_coefficient(), self.parameters.dt);
        self.projection.solve(&forcing_change.components, Planes::All, Planes::All, Pressure::Keep, coefficient, dt);
        self.projection.write_velocity(&mut state.velocity.components, Planes::All, Store::Add);
        self.projection.add_pressure_increment(&mut state.pressure);
    }

    /// [`Self::advance`] for the implicit coupling, in two parts: this one leaves u* on the
    /// planes `near` marks (every plane of the grid that the points' kernels reach, the same mask
    /// on every rank), and p and the other planes of u for [`Self::finish_step`], which ends the
    /// step as if its body force had been `forcing` plus a change on `near`. Between the two,
    /// u is u* on `near` and holds nothing meaningful elsewhere, and only [`Self::respond_near`]
    /// may be called. The point of the split: the other planes of u, and p, are transformed back
    /// once a step, after the coupling has found its body force, not once for u* and again for
    /// the response to the coupling's change.
    pub fn advance_near(&mut self, state: &mut FluidState, forcing: &VectorField, near: &[bool]) {
        self.momentum_right_hand_side(state, forcing);
        let coefficient = self.helmholtz_coefficient();
        let (velocity, dt) = (&state.velocity.components, self.parameters.dt);
        self.projection.solve_keeping(velocity, near, coefficient, dt);
        self.projection.write_velocity(&mut state.velocity.components, Planes::Marked(near), Store::Overwrite);
    }

    /// [`Self::respond`] to a change that is zero outside the planes `near` marks (every plane
    /// of the grid, the same mask on every rank), added to u* on those planes only; p and the
    /// other planes are left as they are. The cost when the marked planes are few: the x and y
    /// transforms of the other planes are skipped; along a periodic z the window's convolutions
    /// over the marked planes replace the z stage (`spectral::window`, where it is worth it);
    /// otherwise the z stage reads and writes the marked planes only, though its transforms or
    /// solves along z still run on every line.
    pub fn respond_near(&mut self, state: &mut FluidState, forcing_change: &mut VectorField, near: &[bool]) {
        if !near.contains(&true) {
            return;
        }
        self.scale_forcing_change(forcing_change, Planes::Marked(near));
        let (coefficient, dt) = (self.helmholtz_coefficient(), self.parameters.dt);
        self.projection.solve_near(&forcing_change.components, near, coefficient, dt);
        self.projection.write_velocity(&mut state.velocity.components, Planes::Marked(near), Store::Add);
    }

    /// The end of the step [`Self::advance_near`] began, its body force plus `forcing_change`
    /// (zero off the planes `near`; overwritten with scratch): u* on every plane and p^{n+1}, as
    /// [`Self::advance`] with that body force gives them to round-off.
    pub fn finish_step(&mut self, state: &mut FluidState, forcing_change: &mut VectorField, near: &[bool]) {
        self.scale_forcing_change(forcing_change, Planes::Marked(near));
        let (coefficient, dt) = (self.helmholtz_coefficient(), self.parameters.dt);
        self.projection.finish(&forcing_change.components, near, coefficient, dt);
        self.projection.write_velocity(&mut state.velocity.components, Planes::All, Store::Overwrite);
        self.projection.add_pressure_increment(&mut state.pressure);
    }

    /// A change of the body force made the right-hand side of stages 2-4: times dt on the planes
    /// `forced` (the whole grid's), w held on wall faces.
    fn scale_forcing_change(&self, forcing_change: &mut VectorField, forced: Planes) {
        let (dt, forced) = (self.parameters.dt, forced.own_part(&self.grid.pencils));
        for component in &mut forcing_change.components {
            let plane_len = component.plane_len();
            component.data.par_chunks_mut(plane_len).enumerate().for_each(|(plane, values)| {
                if forced.contains(plane) {
                    values.iter_mut().for_each(|value| *value *= dt);
                }
            });
        }
        self.hold_wall_faces(&mut forcing_change.components[2]);
    }

    /// The Crank-Nicolson operator of Eq. (18) is 1 + coefficient L.
    fn helmholtz_coefficient(&self) -> f64 {
        -0.5 * self.parameters.dt / self.parameters.reynolds
    }

    /// Stage 1: the right-hand side of Eq. (18), written into `state.velocity`; H^n replaces
    /// H^{n-1} in `state.previous_convection`.
    fn momentum_right_hand_side(&mut self, state: &mut FluidState, forcing: &VectorField) {
        let grid = &self.grid;
        let FluidParameters { reynolds, dt, body_force } = self.parameters;
        for (component, location) in VELOCITY_LOCATIONS.iter().enumerate() {
            fill_padded(grid, &state.velocity.components[component], *location, &mut self.padded[component]);
        }
        let pressure_below = neighbour_planes(grid, &state.pressure, Side::Below, 1);
        let pressure_south = neighbour_rows(grid, &state.pressure, Side::Below, 1);
        let first_step = state.previous_convection.is_none();
        let convection = state.previous_convection.get_or_insert_with(|| VectorField::zeros(grid));
        for component in 0..3 {
            let terms = operators::ExplicitTerms {
                padded: &self.padded,
                pressure: &state.pressure,
                pressure_below: &pressure_below,
                pressure_south: &pressure_south,
                forcing: &forcing.components[component],
                uniform_force: body_force[component],
                half_viscosity: 0.5 / reynolds,
                dt,
                first_step,
            };
            operators::momentum_right_hand_side(
                grid,
                &terms,
                component,
                &mut convection.components[component],
                &mut state.velocity.components[component],
            );
        }
        self.hold_wall_faces(&mut state.velocity.components[2]);
    }

    /// w stays zero on wall faces (the fixed rows of the w solver), held by the ranks that own
    /// them.
    fn hold_wall_faces(&self, w: &mut Field) {
        if self.grid.boundary_z == crate::config::Boundary::Wall {
            let plane = w.plane_len();
            let last = w.shape[2] - 1;
            if self.grid.pencils.is_first() {
                w.data[..plane].fill(0.0);
            }
            if self.grid.pencils.is_last() {
                w.data[last * plane..].fill(0.0);
            }
        }
    }
}
