//! The split of the grid over ranks: a 2-D pencil decomposition P = P1 x P2, as CaNS and
//! 2DECOMP&FFT do it, with P1 ranks along z and P2 along y. Each rank owns every x of its block
//! of rows and planes (an x-pencil): rank r sits at layer `r / P2` (its z planes) and strip
//! `r % P2` (its y rows). P2 = 1 is the slab layout: whole z planes, rank r owning layer r.
//! One rank owns everything in the threaded build.
//!
//! Shares: layer l owns the cell planes `first_plane(l)..first_plane(l + 1)`, as even as the
//! count allows (the first nz mod P1 layers one plane more); along a bounded z the last w face
//! (plane nz) goes with the last layer. Strips own rows in pairs (the x transforms pack two real
//! rows into one complex line, `spectral::transforms`): the ny/2 pairs are shared as evenly as
//! the planes.
//!
//! The stencils of the fluid step reach one row and one plane across, which the halo exchange
//! of `grid::fill_padded` brings from the neighbouring ranks; the delta kernel reaches up to two
//! (`particles::delta`). The spectral solvers' lines are regrouped by `spectral`'s transposes
//! (x to y within a layer, y to z within a strip). Outputs see the whole grid:
//! [`Pencils::gather`] collects a field on rank 0, [`Pencils::local_part`] cuts a rank's block
//! out of a whole field (a resumed checkpoint).

use std::ops::Range;

use super::Field;
use crate::config::ConfigError;
use crate::ranks::Ranks;

/// Planes a layer must own: the stencils' halo is one plane, the Roma kernel's two, and a
/// bounded z mirrors w about its boundary face from the second plane of the end layers.
pub const MIN_PLANES_PER_RANK: usize = 2;

/// Rows a strip must own: one pair (the x transforms' unit), which is also the Roma kernel's
/// halo of two rows.
pub const MIN_ROWS_PER_RANK: usize = 2;

/// How many ranks go along z and along y (`--ranks-grid P1xP2`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RanksGrid {
    /// P1: layers of z planes.
    pub along_z: usize,
    /// P2: strips of y rows.
    pub along_y: usize,
}

impl RanksGrid {
    /// The slab layout of `size` ranks.
    pub fn slabs(size: usize) -> Self {
        Self { along_z: size, along_y: 1 }
    }

    /// `P1xP2`, both positive whole numbers; the message says what is wrong.
    pub fn parse(text: &str) -> Result<Self, String> {
        let malformed = || format!("'{text}' is not P1xP2 (two positive whole numbers, e.g. 2x2)");
        let (along_z, along_y) = text.split_once(['x', 'X']).ok_or_else(malformed)?;
        let count = |part: &str| part.trim().parse::<usize>().ok().filter(|&n| n > 0).ok_or_else(malformed);
        Ok(Self { along_z: count(along_z)?, along_y: count(along_y)? })
    }

    pub fn size(&self) -> usize {
        self.along_z * self.along_y
    }
}

impl std::fmt::Display for RanksGrid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}", self.along_z, self.along_y)
    }
}

/// Which rows and planes each rank owns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pencils {
    pub ranks: Ranks,
    pub layout: RanksGrid,
    /// Cell planes of the whole grid (nz).
    pub planes: usize,
    /// Rows of the whole grid (ny, even).
    pub rows: usize,
}

/// `0..count` shared over `parts` as evenly as it goes, the first `count mod parts` parts one
/// more: part `index`'s range.
pub(crate) fn share(count: usize, parts: usize, index: usize) -> Range<usize> {
    let first = |index: usize| index * (count / parts) + index.min(count % parts);
    first(index)..first(index + 1)
}

/// The part of [`share`]'s `parts` that holds `index` (< `count`).
fn part_holding(count: usize, parts: usize, index: usize) -> usize {
    let (base, extra) = (count / parts, count % parts);
    let longer = extra * (base + 1);
    if index < longer { index / (base + 1) } else { extra + (index - longer) / base }
}

impl Pencils {
    /// One rank owning the whole grid of `cells`.
    pub fn whole(cells: [usize; 3]) -> Self {
        Self { ranks: Ranks::SINGLE, layout: RanksGrid::slabs(1), planes: cells[2], rows: cells[1] }
    }

    /// The split of a grid of `cells` over `ranks` in `requested` layout, or, without one, the
    /// slabs if they fit and otherwise the layout with the most layers that does (slabs need one
    /// transpose less). Refused, naming the numbers, when the layout's product is not the rank
    /// count or a rank would own fewer than [`MIN_PLANES_PER_RANK`] planes, fewer than
    /// [`MIN_ROWS_PER_RANK`] rows, or no x wavenumber of the spectral solvers' y-lines.
    pub fn split(cells: [usize; 3], ranks: Ranks, requested: Option<RanksGrid>) -> Result<Self, ConfigError> {
        let size = ranks.size();
        let of = |layout: RanksGrid| Self { ranks, layout, planes: cells[2], rows: cells[1] };
        match requested {
            Some(layout) if layout.size() != size => Err(ConfigError::new(
                "--ranks-grid",
                format!("{layout} is {} ranks, the job has {size}; give P1 x P2 = {size}", layout.size()),
            )),
            Some(layout) => of(layout).fits(cells).map(|()| of(layout)),
            None => {
                let layouts = (1..=size).rev().filter(|along_z| size.is_multiple_of(*along_z));
                let mut candidates = layouts.map(|along_z| of(RanksGrid { along_z, along_y: size / along_z }));
                match candidates.clone().find(|pencils| pencils.fits(cells).is_ok()) {
                    Some(pencils) => Ok(pencils),
                    None => Err(candidates.next().expect("the slabs").fits(cells).unwrap_err()),
                }
            }
        }
    }

    /// Whether every rank gets enough planes, rows and y-lines of the grid of `cells`.
    fn fits(&self, cells: [usize; 3]) -> Result<(), ConfigError> {
        let RanksGrid { along_z, along_y } = self.layout;
        let refuse = |message: String| Err(ConfigError::new("domain.cells", message));
        let axes = [
            ("z", "planes", cells[2], along_z, MIN_PLANES_PER_RANK),
            ("y", "rows", cells[1], along_y, MIN_ROWS_PER_RANK),
        ];
        for (axis, unit, count, ranks, least) in axes {
            if count < least * ranks {
                return refuse(format!(
                    "{count} {axis} {unit} cannot be split over {ranks} ranks along {axis} (each needs at least \
                     {least} {unit} for the stencils' halo); use at most {} ranks along {axis} or more {axis} cells",
                    count / least
                ));
            }
        }
        let wavenumbers = cells[0] / 2 + 1;
        if wavenumbers < along_y {
            return refuse(format!(
                "{} x cells give {wavenumbers} x wavenumbers, fewer than the {along_y} ranks along y that \
                 share them; use at most {wavenumbers} ranks along y",
                cells[0]
            ));
        }
        Ok(())
    }

    /// Layer (z position) and strip (y position) of `rank`.
    pub fn position(&self, rank: usize) -> (usize, usize) {
        (rank / self.layout.along_y, rank % self.layout.along_y)
    }

    /// The rank at `layer` and `strip`, both taken cyclically (neighbours across a periodic axis).
    pub fn rank_at(&self, layer: usize, strip: usize) -> usize {
        let RanksGrid { along_z, along_y } = self.layout;
        (layer % along_z) * along_y + strip % along_y
    }

    /// This rank's layer.
    pub fn layer(&self) -> usize {
        self.position(self.ranks.rank()).0
    }

    /// This rank's strip.
    pub fn strip(&self) -> usize {
        self.position(self.ranks.rank()).1
    }

    /// First cell plane of `layer`.
    pub fn first_plane(&self, layer: usize) -> usize {
        share(self.planes, self.layout.along_z, layer).start
    }

    /// Cell planes of `layer`.
    pub fn cell_planes(&self, layer: usize) -> Range<usize> {
        share(self.planes, self.layout.along_z, layer)
    }

    /// Rows of `strip`: whole pairs.
    pub fn strip_rows(&self, strip: usize) -> Range<usize> {
        let pairs = share(self.rows / 2, self.layout.along_y, strip);
        2 * pairs.start..2 * pairs.end
    }

    /// The layer that holds plane `plane` of a field of `total` planes ([`Pencils::field_planes`]).
    pub fn layer_of_plane(&self, plane: usize, total: usize) -> usize {
        debug_assert!(plane < total);
        // Planes past nz (w along a bounded z) go with the last layer.
        part_holding(self.planes, self.layout.along_z, plane.min(self.planes - 1))
    }

    /// The strip that holds row `row`.
    pub fn strip_of_row(&self, row: usize) -> usize {
        part_holding(self.rows / 2, self.layout.along_y, row / 2)
    }

    /// Cell planes of this rank.
    pub fn own(&self) -> Range<usize> {
        self.cell_planes(self.layer())
    }

    /// This rank's part of a mask of every plane of a field (local indices from 0; the planes
    /// past nz belong to the last layer).
    pub fn own_planes_of<'a>(&self, whole: &'a [bool]) -> &'a [bool] {
        let start = self.own().start.min(whole.len());
        let end = if self.is_last() { whole.len() } else { self.own().end.min(whole.len()) };
        &whole[start..end]
    }

    /// Rows of this rank.
    pub fn own_rows(&self) -> Range<usize> {
        self.strip_rows(self.strip())
    }

    /// Whether this rank's planes begin the grid (a bounded z's lower boundary).
    pub fn is_first(&self) -> bool {
        self.layer() == 0
    }

    /// Whether this rank's planes end the grid.
    pub fn is_last(&self) -> bool {
        self.layer() + 1 == self.layout.along_z
    }

    /// The planes of a field of `total` planes (nz, or nz + 1 for w along a bounded z) that
    /// `layer` holds: its cell planes, and the last layer also those past nz.
    pub fn field_planes(&self, layer: usize, total: usize) -> Range<usize> {
        let cells = self.cell_planes(layer);
        if layer + 1 == self.layout.along_z { cells.start..total } else { cells }
    }

    /// Planes and rows of a field of `total` planes that `rank` holds.
    fn block_of(&self, rank: usize, total: usize) -> (Range<usize>, Range<usize>) {
        let (layer, strip) = self.position(rank);
        (self.field_planes(layer, total), self.strip_rows(strip))
    }

    /// Collect `local` (this rank's block of a field of `total` planes) into `whole` on rank 0
    /// (which passes it; the others pass `None`). Every rank calls it.
    pub fn gather(&self, local: &Field, total: usize, whole: Option<&mut Field>) {
        let row = local.shape[0];
        let blocks: Vec<_> = (0..self.ranks.size()).map(|rank| self.block_of(rank, total)).collect();
        let counts: Vec<usize> = blocks.iter().map(|(planes, rows)| planes.len() * rows.len() * row).collect();
        let Some(whole) = whole else {
            return self.ranks.gather_to_root(&local.data, &counts, &mut []);
        };
        if self.layout.along_y == 1 {
            // Slabs: the blocks are the whole field's planes in rank order.
            return self.ranks.gather_to_root(&local.data, &counts, &mut whole.data);
        }
        let mut gathered = vec![0.0; counts.iter().sum()];
        self.ranks.gather_to_root(&local.data, &counts, &mut gathered);
        let mut values = gathered.chunks_exact(row);
        for (planes, rows) in blocks {
            for k in planes {
                for j in rows.clone() {
                    let start = whole.index(0, j, k);
                    whole.data[start..start + row].copy_from_slice(values.next().expect("a row per block row"));
                }
            }
        }
    }

    /// This rank's block of `whole`.
    pub fn local_part(&self, whole: &Field) -> Field {
        let (planes, rows) = self.block_of(self.ranks.rank(), whole.shape[2]);
        let row = whole.shape[0];
        let shape = [row, rows.len(), planes.len()];
        let mut data = Vec::with_capacity(shape.iter().product());
        for k in planes {
            for j in rows.clone() {
                data.extend_from_slice(&whole.data[whole.index(0, j, k)..][..row]);
            }
        }
        Field { shape, data }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pencils(rank: usize, layout: RanksGrid, cells: [usize; 3]) -> Pencils {
        Pencils { ranks: Ranks::for_test(rank, layout.size()), layout, planes: cells[2], rows: cells[1] }
    }

    #[test]
    fn blocks_cover_every_node_once() {
        for (along_z, along_y) in [(1, 1), (2, 1), (1, 2), (2, 2), (3, 1), (1, 3), (4, 1), (1, 4), (3, 2)] {
            let layout = RanksGrid { along_z, along_y };
            for cells in [[8, 2 * along_y, 2 * along_z], [8, 10, 9], [6, 14, 13]] {
                if pencils(0, layout, cells).fits(cells).is_err() {
                    continue;
                }
                for total in [cells[2], cells[2] + 1] {
                    let mut owner = vec![None; cells[1] * total];
                    for rank in 0..layout.size() {
                        let split = pencils(rank, layout, cells);
                        assert_eq!(split.rank_at(split.layer(), split.strip()), rank);
                        let (planes, rows) = split.block_of(rank, total);
                        assert_eq!(rows.start % 2, 0, "rows in pairs");
                        let own = split.own();
                        assert!(
                            own.len() >= cells[2] / along_z && own.len() <= cells[2].div_ceil(along_z),
                            "even planes"
                        );
                        let pairs = split.own_rows().len() / 2;
                        assert!(
                            pairs >= cells[1] / 2 / along_y && pairs <= (cells[1] / 2).div_ceil(along_y),
                            "even rows"
                        );
                        for k in planes {
                            assert_eq!(split.layer_of_plane(k, total), split.layer());
                            for j in rows.clone() {
                                assert_eq!(split.strip_of_row(j), split.strip());
                                assert_eq!(owner[j + cells[1] * k].replace(rank), None, "{layout} {cells:?}");
                            }
                        }
                    }
                    assert!(owner.iter().all(Option::is_some), "{layout} {cells:?}: every node owned");
                }
            }
        }
    }

    #[test]
    fn local_parts_are_the_whole_fields_blocks() {
        let (cells, layout) = ([4, 6, 5], RanksGrid { along_z: 2, along_y: 3 });
        let shape = [cells[0], cells[1], cells[2] + 1];
        let whole = Field { shape, data: (0..shape.iter().product::<usize>()).map(|n| n as f64).collect() };
        for rank in 0..layout.size() {
            let part = pencils(rank, layout, cells).local_part(&whole);
            let (planes, rows) = pencils(rank, layout, cells).block_of(rank, shape[2]);
            assert_eq!(part.shape, [4, rows.len(), planes.len()]);
            let corner = whole.data[whole.index(0, rows.start, planes.start)];
            assert_eq!(part.data[0], corner);
            assert_eq!(*part.data.last().unwrap(), whole.data[whole.index(3, rows.end - 1, planes.end - 1)]);
        }
    }

    #[test]
    fn the_layout_is_the_slabs_when_they_fit_and_the_request_otherwise() {
        let split = |cells, size, requested| Pencils::split(cells, Ranks::for_test(0, size), requested);
        assert_eq!(split([16, 16, 8], 4, None).unwrap().layout, RanksGrid::slabs(4));
        assert_eq!(split([16, 16, 6], 4, None).unwrap().layout, RanksGrid { along_z: 2, along_y: 2 });
        assert_eq!(split([16, 16, 2], 4, None).unwrap().layout, RanksGrid { along_z: 1, along_y: 4 });
        let square = RanksGrid { along_z: 2, along_y: 2 };
        assert_eq!(split([16, 16, 8], 4, Some(square)).unwrap().layout, square);
        let refusal = split([16, 16, 8], 3, Some(square)).unwrap_err().to_string();
        assert!(refusal.starts_with("--ranks-grid: 2x2 is 4 ranks, the job has 3"), "{refusal}");
        let refusal = split([16, 6, 7], 4, Some(RanksGrid { along_z: 1, along_y: 4 })).unwrap_err().to_string();
        assert!(refusal.contains("6 y rows") && refusal.contains("at most 3 ranks along y"), "{refusal}");
        let refusal = split([2, 16, 7], 4, Some(RanksGrid { along_z: 1, along_y: 4 })).unwrap_err().to_string();
        assert!(refusal.contains("2 x wavenumbers"), "{refusal}");
        let refusal = split([2, 2, 2], 4, None).unwrap_err().to_string();
        assert!(refusal.contains("2 z planes") && refusal.contains("at most 1 ranks along z"), "{refusal}");
    }

    #[test]
    fn ranks_grids_parse() {
        assert_eq!(RanksGrid::parse("2x3"), Ok(RanksGrid { along_z: 2, along_y: 3 }));
        for bad in ["2", "2x", "x2", "0x4", "2x-1", "ax2", "2x2x1", ""] {
            assert!(RanksGrid::parse(bad).unwrap_err().contains("is not P1xP2"), "{bad}");
        }
    }
}
