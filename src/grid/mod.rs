//! The uniform staggered (MAC) grid, its fields and their indexing, and the one place where
//! ghost values are filled: from the boundary conditions, and from the neighbouring ranks when
//! the grid is split into z slabs (`decomposition`).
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
//!
//! A grid split over ranks is this rank's slab: its fields hold the rank's planes only (local
//! index k is global plane `slabs.own().start + k`), `cells` stays the whole grid's.

pub mod decomposition;

use rayon::prelude::*;

pub use decomposition::Slabs;

use crate::config::Boundary;
use crate::ranks::Ranks;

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
    /// The z planes this rank holds (all of them on one rank).
    pub slabs: Slabs,
}

impl Grid {
    pub fn new(cells: [usize; 3], length: [f64; 3], boundary_z: Boundary) -> Self {
        Self { cells, length, spacing: length[0] / cells[0] as f64, boundary_z, slabs: Slabs::whole(cells[2]) }
    }

    /// This rank's slab of the whole grid `self`; refused when the planes do not go round.
    pub fn split(&self, ranks: Ranks) -> Result<Self, crate::config::ConfigError> {
        Ok(Self { slabs: Slabs::split(self.cells[2], ranks)?, ..self.clone() })
    }

    /// The whole grid of which `self` may be a slab.
    pub fn whole(&self) -> Self {
        Self { slabs: Slabs::whole(self.cells[2]), ..self.clone() }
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

    /// Array shape of a field at `location` on this rank.
    pub fn shape(&self, location: Location) -> [usize; 3] {
        let [nx, ny, _] = self.cells;
        let planes = self.slabs.field_planes(self.slabs.ranks.rank(), self.whole_shape(location)[2]);
        [nx, ny, planes.len()]
    }

    /// Array shape of a field at `location` on the whole grid.
    pub fn whole_shape(&self, location: Location) -> [usize; 3] {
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

/// Fill `padded` from `field` with ghosts: periodic wrap in x and y; along z the neighbouring
/// ranks' planes (`neighbour_plane`; on one rank the periodic wrap), and at a non-periodic
/// boundary the reflection of `z_ghost_sign`.
pub fn fill_padded(grid: &Grid, field: &Field, location: Location, padded: &mut Padded) {
    let [nx, ny, nz] = field.shape;
    debug_assert_eq!(padded.shape, [nx + 2, ny + 2, nz + 2]);
    let [_, sy, sz] = padded.strides();
    let (from_below, from_above) =
        (neighbour_plane(grid, field, Side::Below), neighbour_plane(grid, field, Side::Above));
    // Along a bounded z, w lives on the boundary faces themselves, so its ghosts mirror about
    // them (k = -1 <- 1).
    let sign = z_ghost_sign(grid.boundary_z);
    let plane = |k: usize| &field.data[k * field.plane_len()..][..field.plane_len()];
    let bounded = !grid.z_periodic();
    let mirror_offset = usize::from(location == Location::FaceZ);
    let below = if bounded && grid.slabs.is_first() { (plane(mirror_offset), sign) } else { (&from_below[..], 1.0) };
    let above =
        if bounded && grid.slabs.is_last() { (plane(nz - 1 - mirror_offset), sign) } else { (&from_above[..], 1.0) };
    padded.data.par_chunks_mut(sz).enumerate().for_each(|(kp, padded_plane)| {
        let (source, plane_sign) = match kp {
            0 => below,
            _ if kp == nz + 1 => above,
            _ => (plane(kp - 1), 1.0),
        };
        for j in 0..ny {
            let row = &source[j * nx..][..nx];
            let out = &mut padded_plane[(j + 1) * sy..][..nx + 2];
            out[1..=nx].iter_mut().zip(row).for_each(|(o, v)| *o = plane_sign * v);
            out[0] = plane_sign * row[nx - 1];
            out[nx + 1] = plane_sign * row[0];
        }
        // y ghost rows: periodic copies of the padded rows.
        padded_plane.copy_within(ny * sy..ny * sy + nx + 2, 0);
        padded_plane.copy_within(sy..sy + nx + 2, (ny + 1) * sy);
    });
}

/// Which neighbour a halo plane comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Below,
    Above,
}

/// The halo exchange: the plane of `field` just below this rank's first plane (the last plane of
/// the rank below) or just above its last (the first plane of the rank above), the ranks taken
/// cyclically, as a periodic z needs. At a bounded z's ends the plane that arrives is not the
/// neighbour of anything and the caller uses the boundary condition instead. Every rank calls
/// it with the same `side` (it is one collective exchange).
pub fn neighbour_plane(grid: &Grid, field: &Field, side: Side) -> Vec<f64> {
    neighbour_planes(grid, field, side, 1)
}

/// [`neighbour_plane`] for the `count` planes next to this rank's (in plane order), as the
/// delta kernel's interpolation needs; `count` is at most [`decomposition::MIN_PLANES_PER_RANK`].
pub fn neighbour_planes(grid: &Grid, field: &Field, side: Side, count: usize) -> Vec<f64> {
    debug_assert!(count <= decomposition::MIN_PLANES_PER_RANK);
    let ranks = grid.slabs.ranks;
    let (rank, size) = (ranks.rank(), ranks.size());
    let (up, down) = ((rank + 1) % size, (rank + size - 1) % size);
    let plane = field.plane_len();
    let planes = field.shape[2];
    let mut incoming = vec![0.0; count * plane];
    match side {
        Side::Below => ranks.exchange(up, &field.data[(planes - count) * plane..], down, &mut incoming),
        Side::Above => ranks.exchange(down, &field.data[..count * plane], up, &mut incoming),
    }
    incoming
}
