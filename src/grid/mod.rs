//! The uniform staggered (MAC) grid, its fields and their indexing, and the one place where
//! boundary ghost values are filled (the halo exchange point a domain split would replace).
//!
//! Arrangement: pressure and the solid fraction at cell centres; u on x-faces, v on y-faces, w
//! on z-faces (Harlow & Welch's marker-and-cell grid). We use the MAC grid rather than the
//! paper's half-staggered arrangement because the discrete divergence of a discrete gradient is
//! then exactly the compact 7-point Laplacian, which the FFT/tridiagonal solvers invert
//! exactly: the projected velocity is divergence-free to round-off and no pressure
//! checkerboard can appear.
//!
//! Storage is x fastest: `index = i + nx * (j + ny * k)`. x and y are always periodic. Along z,
//! a periodic axis stores `nz` planes of every component; a `wall` or `far-field` axis stores
//! `nz + 1` planes of w (faces k = 0..=nz, the two boundary faces included) and `nz` of the rest.
//! Cell (i, j, k) spans [i dx, (i+1) dx) x [j dx, (j+1) dx) x [k dx, (k+1) dx).

use rayon::prelude::*;

use crate::config::Boundary;

/// Where a component lives on the staggered grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    Centre,
    FaceX,
    FaceY,
    FaceZ,
}

/// Velocity component index with its staggered location.
pub const VELOCITY_LOCATIONS: [Location; 3] = [Location::FaceX, Location::FaceY, Location::FaceZ];

/// Geometry and boundary kinds of the uniform grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub cells: [usize; 3],
    pub length: [f64; 3],
    /// dx = dy = dz.
    pub spacing: f64,
    /// Boundary kind of the z axis (x and y are periodic).
    pub boundary_z: Boundary,
}

impl Grid {
    pub fn new(cells: [usize; 3], length: [f64; 3], boundary_z: Boundary) -> Self {
        Self { cells, length, spacing: length[0] / cells[0] as f64, boundary_z }
    }

    pub fn cell_count(&self) -> usize {
        self.cells.iter().product()
    }

    pub fn cell_volume(&self) -> f64 {
        self.spacing * self.spacing * self.spacing
    }

    pub fn z_periodic(&self) -> bool {
        self.boundary_z == Boundary::Periodic
    }

    /// Array shape of a field at `location`.
    pub fn shape(&self, location: Location) -> [usize; 3] {
        let [nx, ny, nz] = self.cells;
        match location {
            Location::FaceZ if !self.z_periodic() => [nx, ny, nz + 1],
            _ => [nx, ny, nz],
        }
    }

    /// Physical coordinates of the node (i, j, k) of a field at `location`.
    pub fn node_position(&self, location: Location, index: [usize; 3]) -> [f64; 3] {
        let offset = location_offset(location);
        std::array::from_fn(|axis| (index[axis] as f64 + offset[axis]) * self.spacing)
    }
}

/// Offset of a location's nodes from the cell corner, in cells.
pub fn location_offset(location: Location) -> [f64; 3] {
    match location {
        Location::Centre => [0.5, 0.5, 0.5],
        Location::FaceX => [0.0, 0.5, 0.5],
        Location::FaceY => [0.5, 0.0, 0.5],
        Location::FaceZ => [0.5, 0.5, 0.0],
    }
}

/// A scalar array on the grid at one location.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    pub shape: [usize; 3],
    pub data: Vec<f64>,
}

impl Field {
    pub fn zeros(shape: [usize; 3]) -> Self {
        Self { shape, data: vec![0.0; shape.iter().product()] }
    }

    #[inline]
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.shape[0] * (j + self.shape[1] * k)
    }

    /// Number of values in one z plane.
    pub fn plane_len(&self) -> usize {
        self.shape[0] * self.shape[1]
    }

    pub fn fill(&mut self, value: f64) {
        self.data.fill(value);
    }
}

/// The three staggered velocity (or force) components.
#[derive(Debug, Clone, PartialEq)]
pub struct VectorField {
    pub components: [Field; 3],
}

impl VectorField {
    pub fn zeros(grid: &Grid) -> Self {
        Self { components: VELOCITY_LOCATIONS.map(|location| Field::zeros(grid.shape(location))) }
    }
}

/// A copy of a field with one ghost layer on every side, the ghosts filled from the boundary
/// conditions. Stencils read it without branches.
#[derive(Debug, Clone)]
pub struct Padded {
    /// Shape including ghosts (interior shape + 2).
    pub shape: [usize; 3],
    pub data: Vec<f64>,
}

impl Padded {
    pub fn for_shape(interior: [usize; 3]) -> Self {
        let shape = interior.map(|n| n + 2);
        Self { shape, data: vec![0.0; shape.iter().product()] }
    }

    /// Index in the padded array of interior node (i, j, k).
    #[inline]
    pub fn at(&self, i: usize, j: usize, k: usize) -> usize {
        (i + 1) + self.shape[0] * ((j + 1) + self.shape[1] * (k + 1))
    }

    /// Strides of the padded array along x, y, z.
    #[inline]
    pub fn strides(&self) -> [usize; 3] {
        [1, self.shape[0], self.shape[0] * self.shape[1]]
    }
}

/// How a velocity component's z ghosts are reflected across a non-periodic z boundary.
/// No-slip makes the ghost the negative of its mirror image (for u, v the wall is half a cell
/// out; for w, odd about the wall face where w = 0); zero gradient copies it.
fn z_ghost_sign(boundary: Boundary) -> f64 {
    match boundary {
        Boundary::Wall => -1.0,
        Boundary::FarField | Boundary::Periodic => 1.0,
    }
}

/// Fill `padded` from `field` with ghosts: periodic wrap in x and y (and z when periodic), the
/// boundary reflection of `z_ghost_sign` otherwise. This is the halo exchange point: with the
/// grid split over ranks, the wraps become messages.
pub fn fill_padded(grid: &Grid, field: &Field, location: Location, padded: &mut Padded) {
    let [nx, ny, nz] = field.shape;
    debug_assert_eq!(padded.shape, [nx + 2, ny + 2, nz + 2]);
    let [_, sy, sz] = padded.strides();
    // Which stored plane each padded plane copies, and with which sign. Along a bounded z, w lives
    // on the boundary faces themselves, so its ghosts mirror about them (k = -1 <- 1).
    let sign = if grid.z_periodic() { 1.0 } else { z_ghost_sign(grid.boundary_z) };
    let (below, above) = match (grid.z_periodic(), location) {
        (true, _) => (nz - 1, 0),
        (false, Location::FaceZ) => (1, nz - 2),
        (false, _) => (0, nz - 1),
    };
    padded.data.par_chunks_mut(sz).enumerate().for_each(|(kp, plane)| {
        let (source_k, plane_sign) = match kp {
            0 => (below, sign),
            _ if kp == nz + 1 => (above, sign),
            _ => (kp - 1, 1.0),
        };
        for j in 0..ny {
            let row = &field.data[field.index(0, j, source_k)..][..nx];
            let out = &mut plane[(j + 1) * sy..][..nx + 2];
            out[1..=nx].iter_mut().zip(row).for_each(|(o, v)| *o = plane_sign * v);
            out[0] = plane_sign * row[nx - 1];
            out[nx + 1] = plane_sign * row[0];
        }
        // y ghost rows: periodic copies of the padded rows.
        plane.copy_within(ny * sy..ny * sy + nx + 2, 0);
        plane.copy_within(sy..sy + nx + 2, (ny + 1) * sy);
    });
}
