//! The discrete delta functions that map between the Lagrangian collocation points and the
//! Eulerian staggered grid (paper Sec. II C, after Eq. 28). Each velocity component is
//! interpolated from, and spread onto, its own staggered nodes. x and y wrap periodically; along
//! a periodic z too, while along a bounded z the weights of nodes outside the stored planes are
//! dropped (those nodes do not exist).
//!
//! Two kernels, each a product of one-dimensional weights phi(r), r the distance to a node in
//! cells:
//! - [`Kernel::Trilinear`], the paper's: phi = 1 - |r| on two nodes per axis;
//! - [`Kernel::Roma`], the three-point function of Roma, Peskin & Berger (J. Comput. Phys. 153,
//!   509, 1999): phi = (1 + sqrt(1 - 3 r^2))/3 for |r| <= 1/2, (5 - 3|r| - sqrt(1 - 3 (1 -
//!   |r|)^2))/6 for 1/2 <= |r| <= 3/2. Besides sum phi = 1 and sum r phi = 0 it keeps sum phi^2 =
//!   1/2 wherever the point sits within its cell, so the response of the grid to a point force
//!   hardly depends on the point's sub-cell position; the trilinear kernel's sum phi^2 runs from 1
//!   (on a node) to 1/2 (mid-cell). The implicit coupling needs that (`crate::coupling`).
//!
//! On a grid split into pencils (`grid::decomposition`) every rank knows every point:
//! [`interpolate_points`] has each value computed by the rank holding its stencil's first row
//! and first plane, which reads the kernel's halo (width - 1 planes and rows) from the ranks
//! above and beyond (and the corner between them, through the planes above), and gathers the
//! values in point order; [`spread`] writes only the rank's own nodes. Both do the one-process
//! arithmetic in the one-process order, so the split changes no bit.

use std::ops::Range;

use rayon::prelude::*;

use crate::grid::{
    Field, Grid, Side, VELOCITY_LOCATIONS, VectorField, location_offset, neighbour_planes, neighbour_rows,
};

use crate::geometry::Vector;

/// The delta kernel of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    Trilinear,
    Roma,
}

impl Kernel {
    /// Nodes per axis.
    pub fn width(self) -> usize {
        match self {
            Kernel::Trilinear => 2,
            Kernel::Roma => 3,
        }
    }

    /// The first node (index along the axis) and the weights of the `width` nodes from it, for a
    /// point at `s` in node units.
    fn weights(self, s: f64) -> (i64, [f64; 3]) {
        match self {
            Kernel::Trilinear => {
                let floor = s.floor();
                let fraction = s - floor;
                (floor as i64, [1.0 - fraction, fraction, 0.0])
            }
            Kernel::Roma => {
                let nearest = (s + 0.5).floor();
                let weights = [-1.0, 0.0, 1.0].map(|step| {
                    let r = (s - (nearest + step)).abs();
                    if r <= 0.5 {
                        (1.0 + (1.0 - 3.0 * r * r).sqrt()) / 3.0
                    } else {
                        (5.0 - 3.0 * r - (1.0 - 3.0 * (1.0 - r) * (1.0 - r)).max(0.0).sqrt()) / 6.0
                    }
                });
                (nearest as i64 - 1, weights)
            }
        }
    }
}

/// The first node along each axis of a point's stencil for one component, and the
/// one-dimensional weights from it.
fn axis_weights(grid: &Grid, kernel: Kernel, component: usize, point: Vector) -> ([i64; 3], [[f64; 3]; 3]) {
    let offset = location_offset(VELOCITY_LOCATIONS[component]);
    let mut first = [0i64; 3];
    let mut weights = [[0.0; 3]; 3];
    for axis in 0..3 {
        (first[axis], weights[axis]) = kernel.weights(point[axis] / grid.spacing - offset[axis]);
    }
    (first, weights)
}

/// The nodes of a point's stencil for one component, each as its z plane and its y row of the
/// whole grid and its x index, and their weights: the first `count` entries. A node past a
/// bounded z has weight zero and stands at plane 0.
struct Stencil {
    planes: [usize; 27],
    rows: [usize; 27],
    columns: [usize; 27],
    weights: [f64; 27],
    count: usize,
}

/// The stencil of `kernel` at `point` on the nodes of component `component`.
fn stencil(grid: &Grid, kernel: Kernel, component: usize, point: Vector) -> Stencil {
    let (first, axis_weights) = axis_weights(grid, kernel, component, point);
    let width = kernel.width();
    let [nx, ny, planes] = grid.whole_shape(VELOCITY_LOCATIONS[component]).map(|n| n as i64);
    let periodic_z = grid.z_periodic();
    let count = width * width * width;
    // The wrapped indices along each axis, once per axis (not per node).
    let columns: [usize; 3] = std::array::from_fn(|step| wrap(first[0] + step as i64, nx));
    let rows: [usize; 3] = std::array::from_fn(|step| wrap(first[1] + step as i64, ny));
    let node_planes: [(usize, bool); 3] =
        std::array::from_fn(|step| node_plane(periodic_z, planes, first[2] + step as i64));
    let mut stencil = Stencil { planes: [0; 27], rows: [0; 27], columns: [0; 27], weights: [0.0; 27], count };
    // Corner x + width (y + width z): nested loops, not a division by the width per corner
    // (which cost most of the stencil).
    let mut corner = 0;
    for (&(k, exists), z_weight) in node_planes.iter().zip(axis_weights[2]).take(width) {
        for (&row, y_weight) in rows.iter().zip(axis_weights[1]).take(width) {
            for (&column, x_weight) in columns.iter().zip(axis_weights[0]).take(width) {
                let weight = x_weight * y_weight * z_weight;
                stencil.planes[corner] = k;
                stencil.rows[corner] = row;
                stencil.columns[corner] = column;
                stencil.weights[corner] = if exists { weight } else { 0.0 };
                corner += 1;
            }
        }
    }
    stencil
}

/// `index` wrapped into 0..n: a comparison where it is at most one period out, as a stencil's
/// nodes are (an integer division per node cost more than the weights).
fn wrap(index: i64, n: i64) -> usize {
    let wrapped = if index < 0 {
        index + n
    } else if index >= n {
        index - n
    } else {
        index
    };
    if (0..n).contains(&wrapped) { wrapped as usize } else { index.rem_euclid(n) as usize }
}

/// The z plane of the whole grid of a stencil's node `k` planes up (of a field of `planes`
/// planes), and whether the node exists: wrapped along a periodic z; past a bounded z it does
/// not, and stands at plane 0.
fn node_plane(periodic: bool, planes: i64, k: i64) -> (usize, bool) {
    if periodic {
        (wrap(k, planes), true)
    } else if (0..planes).contains(&k) {
        (k as usize, true)
    } else {
        (0, false)
    }
}

/// The planes of the whole grid (as many as its largest velocity component has) that the
/// stencil of any velocity component at any of `points` reaches: the only planes where spreading
/// at them writes and where interpolating at them reads. The same on every rank
/// ([`crate::grid::Pencils::own_planes_of`] gives a rank's part).
pub fn reached_planes<'a>(grid: &Grid, kernel: Kernel, points: impl IntoIterator<Item = &'a Vector>) -> Vec<bool> {
    let planes = VELOCITY_LOCATIONS.iter().map(|location| grid.whole_shape(*location)[2]).max().unwrap_or(0);
    let mut reached = vec![false; planes];
    for point in points {
        for component in 0..3 {
            for (plane, exists) in stencil_planes(grid, kernel, component, *point) {
                if exists && plane < planes {
                    reached[plane] = true;
                }
            }
        }
    }
    reached
}

/// The z planes of the whole grid of the stencil of component `component` at `point`, in
/// order, each with whether its node exists ([`node_plane`]): the z part of [`stencil`].
fn stencil_planes(grid: &Grid, kernel: Kernel, component: usize, point: Vector) -> impl Iterator<Item = (usize, bool)> {
    let first = first_row_and_plane(grid, kernel, component, point)[1];
    let planes = grid.whole_shape(VELOCITY_LOCATIONS[component])[2] as i64;
    let periodic = grid.z_periodic();
    (0..kernel.width() as i64).map(move |step| node_plane(periodic, planes, first + step))
}

/// Whether the stencil of component `component` at `point` has a node in this rank's planes
/// and rows: the y and z parts of [`stencil`] alone, so that a rank skips the points of other
/// pencils cheaply.
fn reaches_own_nodes(grid: &Grid, kernel: Kernel, component: usize, point: Vector, own_planes: Range<usize>) -> bool {
    let first_row = first_row_and_plane(grid, kernel, component, point)[0];
    let rows = grid.whole_shape(VELOCITY_LOCATIONS[component])[1] as i64;
    let own_rows = grid.pencils.own_rows();
    stencil_planes(grid, kernel, component, point).any(|(plane, _)| own_planes.contains(&plane))
        && (0..kernel.width() as i64).any(|step| own_rows.contains(&((first_row + step).rem_euclid(rows) as usize)))
}

/// The first y and z nodes of the stencil of component `component` at `point` (as
/// [`axis_weights`] finds them, before any wrap).
fn first_row_and_plane(grid: &Grid, kernel: Kernel, component: usize, point: Vector) -> [i64; 2] {
    let offset = location_offset(VELOCITY_LOCATIONS[component]);
    [1, 2].map(|axis| kernel.weights(point[axis] / grid.spacing - offset[axis]).0)
}

/// The rank that interpolates component `component` at `point`: the one holding the first y
/// row and the first z plane of its stencil (the nearest plane inside a bounded z), whose own
/// rows and planes with the kernel's halo above them hold every node of the stencil.
fn interpolating_rank(grid: &Grid, kernel: Kernel, component: usize, point: Vector) -> usize {
    let [_, rows, total] = grid.whole_shape(VELOCITY_LOCATIONS[component]);
    let [first_row, first] = first_row_and_plane(grid, kernel, component, point);
    let plane = if grid.z_periodic() { first.rem_euclid(total as i64) } else { first.clamp(0, total as i64 - 1) };
    let pencils = &grid.pencils;
    let strip = pencils.strip_of_row(first_row.rem_euclid(rows as i64) as usize);
    pencils.rank_at(pencils.layer_of_plane(plane as usize, total), strip)
}

/// The nodes of one component that a rank reads: its own, from plane `first` and row
/// `first_row` of the whole grid; `above`, the planes that follow them over its rows (on the
/// next layer, cyclically along a periodic z); and `beyond`, the rows that follow its rows
/// (on the next strip, cyclically), over its planes and those of `above`.
struct Readable<'a> {
    field: &'a Field,
    first: usize,
    first_row: usize,
    above: Vec<f64>,
    beyond: Vec<f64>,
    halo: usize,
    total: usize,
    rows: usize,
    periodic: bool,
}

impl<'a> Readable<'a> {
    /// A field of the whole grid (one rank).
    fn whole(grid: &Grid, field: &'a Field) -> Self {
        debug_assert_eq!(grid.pencils.ranks.size(), 1, "a split field is read through interpolate_points");
        let (above, beyond) = (Vec::new(), Vec::new());
        let (total, rows, periodic) = (field.shape[2], field.shape[1], grid.z_periodic());
        Self { field, first: 0, first_row: 0, above, beyond, halo: 0, total, rows, periodic }
    }

    /// This rank's nodes of component `component` with the `halo` planes above them and the
    /// `halo` rows beyond them (exchanges that every rank makes, along each axis the grid is
    /// split along).
    fn with_halo(grid: &Grid, field: &'a Field, component: usize, halo: usize) -> Self {
        let pencils = &grid.pencils;
        let above =
            if pencils.layout.along_z > 1 { neighbour_planes(grid, field, Side::Above, halo) } else { Vec::new() };
        let beyond = if pencils.layout.along_y > 1 {
            let [nx, ny, _] = field.shape;
            let planes_above = Field { shape: [nx, ny, above.len() / (nx * ny)], data: above.clone() };
            let mut beyond = neighbour_rows(grid, field, Side::Above, halo);
            beyond.extend(neighbour_rows(grid, &planes_above, Side::Above, halo));
            beyond
        } else {
            Vec::new()
        };
        let [_, rows, total] = grid.whole_shape(VELOCITY_LOCATIONS[component]);
        let (first, first_row) = (pencils.own().start, pencils.own_rows().start);
        Self { field, first, first_row, above, beyond, halo, total, rows, periodic: grid.z_periodic() }
    }

    /// The value at column `column` of row `row` of plane `plane` of the whole grid, if this
    /// rank reads that node.
    fn value(&self, plane: usize, row: usize, column: usize) -> Option<f64> {
        let past_first = if plane >= self.first {
            plane - self.first
        } else if self.periodic {
            plane + self.total - self.first
        } else {
            return None;
        };
        // row and first_row are rows of the whole grid, so the difference is within a period.
        let past_first_row =
            if row >= self.first_row { row - self.first_row } else { row + self.rows - self.first_row };
        let [nx, own_rows, own] = self.field.shape;
        if past_first_row < own_rows {
            let in_plane = column + nx * past_first_row;
            if past_first < own {
                Some(self.field.data[past_first * nx * own_rows + in_plane])
            } else {
                self.above.get((past_first - own) * nx * own_rows + in_plane).copied()
            }
        } else if past_first_row < own_rows + self.halo && past_first < own + self.halo {
            self.beyond.get((past_first * self.halo + past_first_row - own_rows) * nx + column).copied()
        } else {
            None
        }
    }
}

/// Component `component` of the field of `readable` at `point`: the weighted sum over the
/// stencil in corner order. A node this rank does not read lies past a bounded z (weight zero).
fn interpolate_component(grid: &Grid, kernel: Kernel, readable: &Readable, component: usize, point: Vector) -> f64 {
    let s = stencil(grid, kernel, component, point);
    let mut value = 0.0;
    for corner in 0..s.count {
        match readable.value(s.planes[corner], s.rows[corner], s.columns[corner]) {
            Some(node) => value += s.weights[corner] * node,
            None => debug_assert_eq!(s.weights[corner], 0.0, "a stencil node outside the rank's planes"),
        }
    }
    value
}

/// Interpolate the three staggered components at `point` (a field of the whole grid).
pub fn interpolate(grid: &Grid, kernel: Kernel, field: &VectorField, point: Vector) -> Vector {
    std::array::from_fn(|component| {
        interpolate_component(grid, kernel, &Readable::whole(grid, &field.components[component]), component, point)
    })
}

/// The three components of `field` at every one of `points` (the same list on every rank),
/// on every rank. On a split grid each value is computed whole by one rank
/// ([`interpolating_rank`], reading the kernel's halo planes) and the values are gathered in
/// point order, so each is the one-process value bit for bit. Every rank calls it.
pub fn interpolate_points(grid: &Grid, kernel: Kernel, field: &VectorField, points: &[Vector]) -> Vec<Vector> {
    let ranks = grid.pencils.ranks;
    if ranks.size() == 1 {
        return points.par_iter().map(|point| interpolate(grid, kernel, field, *point)).collect();
    }
    if points.is_empty() {
        return Vec::new();
    }
    let readable: [Readable; 3] = std::array::from_fn(|component| {
        Readable::with_halo(grid, &field.components[component], component, kernel.width() - 1)
    });
    let owners: Vec<[usize; 3]> = points
        .par_iter()
        .map(|point| std::array::from_fn(|component| interpolating_rank(grid, kernel, component, *point)))
        .collect();
    let mine: Vec<(usize, usize)> =
        (0..points.len() * 3).map(|n| (n / 3, n % 3)).filter(|&(l, c)| owners[l][c] == ranks.rank()).collect();
    let values: Vec<f64> = mine
        .par_iter()
        .map(|&(l, component)| interpolate_component(grid, kernel, &readable[component], component, points[l]))
        .collect();
    let mut counts = vec![0; ranks.size()];
    owners.iter().flatten().for_each(|&owner| counts[owner] += 1);
    let gathered = ranks.all_gather_pieces(&values, &counts);
    let mut next: Vec<usize> = counts
        .iter()
        .scan(0, |start, &count| {
            *start += count;
            Some(*start - count)
        })
        .collect();
    owners
        .iter()
        .map(|owner| {
            std::array::from_fn(|component| {
                let value = gathered[next[owner[component]]];
                next[owner[component]] += 1;
                value
            })
        })
        .collect()
}

/// Add `amount` (a vector) times the delta kernel at `point` to `field`: the node values grow by
/// amount * weight / dx^3, so the grid integral of what is spread equals `amount`. On a split
/// grid every rank spreads every point whose stencil reaches its rows and planes and writes its
/// own nodes only: called for the points in one order, each node then receives the one-process
/// sequence of additions.
pub fn spread(grid: &Grid, kernel: Kernel, field: &mut VectorField, point: Vector, amount: Vector) {
    for (component, data) in field.components.iter_mut().enumerate() {
        spread_component(grid, kernel, component, data, point, amount[component]);
    }
}

/// [`spread`] of every (point, amount) of `spreads`, in their order, the three components on
/// threads of their own: each node receives the sequence of additions that one [`spread`] after
/// the other gives, whatever the thread count.
pub fn spread_points(grid: &Grid, kernel: Kernel, field: &mut VectorField, spreads: &[(Vector, Vector)]) {
    field.components.par_iter_mut().enumerate().for_each(|(component, data)| {
        for (point, amount) in spreads {
            spread_component(grid, kernel, component, data, *point, amount[component]);
        }
    });
}

/// [`spread`] of one component, `amount` its share.
fn spread_component(grid: &Grid, kernel: Kernel, component: usize, data: &mut Field, point: Vector, amount: f64) {
    let inverse_volume = 1.0 / grid.cell_volume();
    let (first, rows) = (grid.pencils.own().start, grid.pencils.own_rows());
    let split = grid.pencils.ranks.size() > 1;
    let [nx, own_rows, own] = data.shape;
    if split && !reaches_own_nodes(grid, kernel, component, point, first..first + own) {
        return;
    }
    let s = stencil(grid, kernel, component, point);
    for corner in 0..s.count {
        let plane = s.planes[corner].checked_sub(first).filter(|&k| k < own);
        let row = s.rows[corner].checked_sub(rows.start).filter(|&j| j < own_rows);
        if let (Some(k), Some(j)) = (plane, row) {
            data.data[s.columns[corner] + nx * (j + own_rows * k)] += amount * s.weights[corner] * inverse_volume;
        }
    }
}
