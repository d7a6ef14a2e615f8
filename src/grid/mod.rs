//! The uniform staggered (MAC) grid, its fields and their indexing, and the one place where
//! ghost values are filled: from the boundary conditions, and from the neighbouring ranks when
//! the grid is split into pencils (`decomposition`).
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
//! A grid split over ranks is this rank's pencil: its fields hold every x of the rank's rows and
//! planes only (local index (i, j, k) is global node (i, `pencils.own_rows().start + j`,
//! `pencils.own().start + k`)), `cells` stays the whole grid's.

pub mod decomposition;

use rayon::prelude::*;

pub use decomposition::{Pencils, RanksGrid};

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
    /// The rows and planes this rank holds (all of them on one rank).
    pub pencils: Pencils,
}

impl Grid {
    pub fn new(cells: [usize; 3], length: [f64; 3], boundary_z: Boundary) -> Self {
        Self { cells, length, spacing: length[0] / cells[0] as f64, boundary_z, pencils: Pencils::whole(cells) }
    }

    /// This rank's pencil of the whole grid `self` in `layout` (or the one
    /// [`Pencils::split`] picks); refused when the rows and planes do not go round.
    pub fn split(&self, ranks: Ranks, layout: Option<RanksGrid>) -> Result<Self, crate::config::ConfigError> {
        Ok(Self { pencils: Pencils::split(self.cells, ranks, layout)?, ..self.clone() })
    }

    /// The whole grid of which `self` may be a pencil.
    pub fn whole(&self) -> Self {
        Self { pencils: Pencils::whole(self.cells), ..self.clone() }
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
        let pencils = &self.pencils;
        let planes = pencils.field_planes(pencils.layer(), self.whole_shape(location)[2]);
        [self.cells[0], pencils.own_rows().len(), planes.len()]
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

/// Some planes of a field: every one, those a mask marks, or those it does not (planes past the
/// mask's end are unmarked); by the index of the whole grid's planes or of a rank's, as the user
/// says ([`Planes::own_part`] goes from the first to the second).
#[derive(Debug, Clone, Copy)]
pub enum Planes<'a> {
    All,
    Marked(&'a [bool]),
    Unmarked(&'a [bool]),
}

impl<'a> Planes<'a> {
    /// This rank's part of planes of the whole grid (local indices).
    pub fn own_part(self, pencils: &Pencils) -> Planes<'a> {
        match self {
            Planes::All => Planes::All,
            Planes::Marked(mask) => Planes::Marked(pencils.own_planes_of(mask)),
            Planes::Unmarked(mask) => Planes::Unmarked(pencils.own_planes_of(mask)),
        }
    }

    pub fn contains(self, plane: usize) -> bool {
        let marked = |mask: &[bool]| mask.get(plane).copied().unwrap_or(false);
        match self {
            Planes::All => true,
            Planes::Marked(mask) => marked(mask),
            Planes::Unmarked(mask) => !marked(mask),
        }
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

/// Fill `padded` from `field` with ghosts: periodic wrap in x; along y and z the neighbouring
/// ranks' rows and planes (`neighbour_planes`, then the rows of the padded planes, so that the
/// corners the convection stencil reads are filled too; on one rank the periodic wrap), and at
/// a non-periodic z boundary the reflection of `z_ghost_sign`.
pub fn fill_padded(grid: &Grid, field: &Field, location: Location, padded: &mut Padded) {
    let [nx, ny, nz] = field.shape;
    debug_assert_eq!(padded.shape, [nx + 2, ny + 2, nz + 2]);
    let [_, sy, sz] = padded.strides();
    let (from_below, from_above) =
        (neighbour_planes(grid, field, Side::Below, 1), neighbour_planes(grid, field, Side::Above, 1));
    // Along a bounded z, w lives on the boundary faces themselves, so its ghosts mirror about
    // them (k = -1 <- 1).
    let sign = z_ghost_sign(grid.boundary_z);
    let plane = |k: usize| &field.data[k * field.plane_len()..][..field.plane_len()];
    let bounded = !grid.z_periodic();
    let mirror_offset = usize::from(location == Location::FaceZ);
    let pencils = &grid.pencils;
    let below = if bounded && pencils.is_first() { (plane(mirror_offset), sign) } else { (&from_below[..], 1.0) };
    let above =
        if bounded && pencils.is_last() { (plane(nz - 1 - mirror_offset), sign) } else { (&from_above[..], 1.0) };
    let whole_rows = pencils.layout.along_y == 1;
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
        if whole_rows {
            // y ghost rows: periodic copies of the padded rows.
            padded_plane.copy_within(ny * sy..ny * sy + nx + 2, 0);
            padded_plane.copy_within(sy..sy + nx + 2, (ny + 1) * sy);
        }
    });
    if !whole_rows {
        // y ghost rows of every padded plane, z ghosts included: the neighbouring strips'.
        let padded_row = |padded: &Padded, j: usize| -> Vec<f64> {
            padded.data.chunks_exact(sz).flat_map(|plane| plane[j * sy..][..sy].iter().copied()).collect()
        };
        let from_below = exchange_along(grid, Axis::Y, Side::Below, &padded_row(padded, ny));
        let from_above = exchange_along(grid, Axis::Y, Side::Above, &padded_row(padded, 1));
        let rows = from_below.chunks_exact(sy).zip(from_above.chunks_exact(sy));
        for (padded_plane, (below, above)) in padded.data.chunks_exact_mut(sz).zip(rows) {
            padded_plane[..sy].copy_from_slice(below);
            padded_plane[(ny + 1) * sy..].copy_from_slice(above);
        }
    }
}

/// Which neighbour a halo comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Below,
    Above,
}

/// An axis the grid is split along.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    Y,
    Z,
}

/// The halo exchange along `axis`: `outgoing` (this rank's values next to the neighbour on the
/// other side) goes to the neighbour above (for `Side::Below`) or below (for `Side::Above`),
/// the ranks taken cyclically, as a periodic axis needs; what arrives is the neighbour on
/// `side`'s. At a bounded z's ends the values that arrive are not the neighbour of anything
/// and the caller uses the boundary condition instead. Every rank calls it with the same
/// `axis` and `side` (it is one collective exchange).
pub fn exchange_along(grid: &Grid, axis: Axis, side: Side, outgoing: &[f64]) -> Vec<f64> {
    let pencils = &grid.pencils;
    let (layer, strip) = (pencils.layer(), pencils.strip());
    let step = |forward: bool| match (axis, forward) {
        (Axis::Z, true) => pencils.rank_at(layer + 1, strip),
        (Axis::Z, false) => pencils.rank_at(layer + pencils.layout.along_z - 1, strip),
        (Axis::Y, true) => pencils.rank_at(layer, strip + 1),
        (Axis::Y, false) => pencils.rank_at(layer, strip + pencils.layout.along_y - 1),
    };
    let (to, from) = match side {
        Side::Below => (step(true), step(false)),
        Side::Above => (step(false), step(true)),
    };
    let mut incoming = vec![0.0; outgoing.len()];
    pencils.ranks.exchange(to, outgoing, from, &mut incoming);
    incoming
}

/// The `count` planes of `field` just below this rank's first plane (the last planes of the
/// layer below) or just above its last (the first of the layer above), in plane order, over
/// this rank's rows; `count` is at most [`decomposition::MIN_PLANES_PER_RANK`].
pub fn neighbour_planes(grid: &Grid, field: &Field, side: Side, count: usize) -> Vec<f64> {
    debug_assert!(count <= decomposition::MIN_PLANES_PER_RANK);
    let (plane, planes) = (field.plane_len(), field.shape[2]);
    let outgoing = match side {
        Side::Below => &field.data[(planes - count) * plane..],
        Side::Above => &field.data[..count * plane],
    };
    exchange_along(grid, Axis::Z, side, outgoing)
}

/// The `count` rows of `field` just below this rank's first row or just above its last (those
/// of the strip below or above), for each plane of `field`, plane by plane; `count` is at most
/// [`decomposition::MIN_ROWS_PER_RANK`].
pub fn neighbour_rows(grid: &Grid, field: &Field, side: Side, count: usize) -> Vec<f64> {
    debug_assert!(count <= decomposition::MIN_ROWS_PER_RANK);
    let [nx, ny, _] = field.shape;
    let first = match side {
        Side::Below => ny - count,
        Side::Above => 0,
    };
    let outgoing: Vec<f64> =
        field.data.chunks_exact(nx * ny).flat_map(|plane| plane[first * nx..][..count * nx].iter().copied()).collect();
    exchange_along(grid, Axis::Y, side, &outgoing)
}
