//! The split of the grid over ranks: slabs of whole z planes (the P2 = 1 case of a pencil
//! decomposition). Rank r owns the cell planes `first_plane(r)..first_plane(r + 1)`, as even as
//! the count allows (the first nz mod P ranks one plane more); along a bounded z the last w face
//! (plane nz) goes with the last rank. One rank owns everything in the threaded build.
//!
//! The stencils of the fluid step reach one plane up and down, which the halo exchange of
//! `grid::fill_padded` brings from the neighbouring ranks; the z-lines of the spectral solvers
//! are regrouped by `spectral`'s transposes. Outputs see the whole grid: [`Slabs::gather`]
//! collects a field on rank 0 in plane order, [`Slabs::local_part`] cuts a rank's planes out of a
//! whole field (a resumed checkpoint).

use std::ops::Range;

use super::Field;
use crate::config::ConfigError;
use crate::ranks::Ranks;

/// Planes a rank must own: the stencils' halo is one plane, and a bounded z mirrors w about its
/// boundary face from the second plane of the end ranks.
pub const MIN_PLANES_PER_RANK: usize = 2;

/// Which z planes each rank owns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slabs {
    pub ranks: Ranks,
    /// Cell planes of the whole grid (nz).
    pub planes: usize,
}

impl Slabs {
    /// One rank owning all `planes`.
    pub fn whole(planes: usize) -> Self {
        Self { ranks: Ranks::SINGLE, planes }
    }

    /// The split of `planes` over `ranks`, refused (naming the numbers) when a rank would own
    /// fewer than [`MIN_PLANES_PER_RANK`].
    pub fn split(planes: usize, ranks: Ranks) -> Result<Self, ConfigError> {
        if planes < MIN_PLANES_PER_RANK * ranks.size() {
            let message = format!(
                "{planes} z planes cannot be split over {} ranks (each needs at least \
                 {MIN_PLANES_PER_RANK} planes for the stencils' halo); use at most {} ranks or more z cells",
                ranks.size(),
                planes / MIN_PLANES_PER_RANK
            );
            return Err(ConfigError::new("domain.cells", message));
        }
        Ok(Self { ranks, planes })
    }

    /// First cell plane of `rank`.
    pub fn first_plane(&self, rank: usize) -> usize {
        let (base, extra) = (self.planes / self.ranks.size(), self.planes % self.ranks.size());
        rank * base + rank.min(extra)
    }

    /// Cell planes of `rank`.
    pub fn cell_planes(&self, rank: usize) -> Range<usize> {
        self.first_plane(rank)..self.first_plane(rank + 1)
    }

    /// The rank that holds plane `plane` of a field of `total` planes ([`Slabs::field_planes`]).
    pub fn rank_of_plane(&self, plane: usize, total: usize) -> usize {
        debug_assert!(plane < total);
        let (base, extra) = (self.planes / self.ranks.size(), self.planes % self.ranks.size());
        let longer = extra * (base + 1);
        let rank = if plane < longer { plane / (base + 1) } else { extra + (plane - longer) / base };
        rank.min(self.ranks.size() - 1)
    }

    /// Cell planes of this rank.
    pub fn own(&self) -> Range<usize> {
        self.cell_planes(self.ranks.rank())
    }

    pub fn is_first(&self) -> bool {
        self.ranks.rank() == 0
    }

    pub fn is_last(&self) -> bool {
        self.ranks.rank() + 1 == self.ranks.size()
    }

    /// The planes of a field of `total` planes (nz, or nz + 1 for w along a bounded z) that
    /// `rank` holds: its cell planes, and the last rank also those past nz.
    pub fn field_planes(&self, rank: usize, total: usize) -> Range<usize> {
        let cells = self.cell_planes(rank);
        if rank + 1 == self.ranks.size() { cells.start..total } else { cells }
    }

    /// Collect `local` (this rank's planes of a field of `total` planes) into `whole` on rank 0
    /// (which passes it; the others pass `None`), in plane order. Every rank calls it.
    pub fn gather(&self, local: &Field, total: usize, whole: Option<&mut Field>) {
        let plane = local.plane_len();
        let counts: Vec<usize> =
            (0..self.ranks.size()).map(|rank| self.field_planes(rank, total).len() * plane).collect();
        self.ranks.gather_to_root(&local.data, &counts, whole.map_or(&mut [], |whole| &mut whole.data[..]));
    }

    /// This rank's planes of `whole`.
    pub fn local_part(&self, whole: &Field) -> Field {
        let planes = self.field_planes(self.ranks.rank(), whole.shape[2]);
        let plane = whole.plane_len();
        let shape = [whole.shape[0], whole.shape[1], planes.len()];
        Field { shape, data: whole.data[planes.start * plane..planes.end * plane].to_vec() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slabs_cover_every_plane_once_in_order() {
        for size in 1..=5 {
            for planes in 2 * size..40 {
                let ranks: Vec<Slabs> =
                    (0..size).map(|rank| Slabs { ranks: Ranks::for_test(rank, size), planes }).collect();
                let mut next = 0;
                for (rank, slabs) in ranks.iter().enumerate() {
                    let own = slabs.own();
                    assert_eq!(own.start, next, "{planes} planes over {size}: rank {rank} starts where the last ended");
                    assert!(own.len() >= planes / size && own.len() <= planes.div_ceil(size));
                    next = own.end;
                }
                assert_eq!(next, planes);
                for total in [planes, planes + 1] {
                    for plane in 0..total {
                        let rank = ranks[0].rank_of_plane(plane, total);
                        assert!(ranks[0].field_planes(rank, total).contains(&plane), "plane {plane} of {total}");
                    }
                }
                assert_eq!(ranks[size - 1].field_planes(size - 1, planes + 1).end, planes + 1);
            }
        }
    }

    #[test]
    fn too_many_ranks_are_refused() {
        assert!(Slabs::split(8, Ranks::for_test(0, 4)).is_ok());
        let refusal = Slabs::split(7, Ranks::for_test(0, 4)).unwrap_err().to_string();
        assert!(refusal.contains("7 z planes") && refusal.contains("at most 3 ranks"), "{refusal}");
    }
}
