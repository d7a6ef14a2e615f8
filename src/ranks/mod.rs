//! The processes (ranks) one run is spread over, and the few exchanges the domain split needs:
//! a neighbour exchange (the halo rows and planes of `grid`), an all-to-all among a group (the
//! transposes of `spectral`, each among the ranks of one z layer or one y strip of the
//! pencils), a gather to rank 0 (outputs), a gather to every rank (values at
//! collocation points) and the agreement on exact values (maxima, flags).
//!
//! The threaded build has one rank and every exchange is a copy; with the cargo feature `mpi`
//! and `mpirun -n P`, each is one MPI call on `MPI_COMM_WORLD`. No floating-point sum ever
//! crosses ranks here: MPI's reduction order is unspecified, so sums are formed from values
//! gathered in a fixed order by the caller (`reduce`), and only exact operations (max, or) are
//! combined across ranks.

/// This process's place among the ranks of the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ranks {
    rank: usize,
    size: usize,
}

impl Ranks {
    /// One process owning everything: the threaded build, and a run started without `mpirun`.
    pub const SINGLE: Ranks = Ranks { rank: 0, size: 1 };

    /// The ranks of `MPI_COMM_WORLD`; MPI must be initialized (`cli` holds the universe).
    #[cfg(feature = "mpi")]
    pub fn world() -> Self {
        use mpi::topology::Communicator;
        let world = mpi::topology::SimpleCommunicator::world();
        Ranks { rank: world.rank() as usize, size: world.size() as usize }
    }

    /// Rank `rank` of `size`, for tests of the split that need no MPI.
    #[cfg(test)]
    pub(crate) fn for_test(rank: usize, size: usize) -> Self {
        Ranks { rank, size }
    }

    pub fn rank(&self) -> usize {
        self.rank
    }

    pub fn size(&self) -> usize {
        self.size
    }

    /// Rank 0 writes the run folder.
    pub fn is_root(&self) -> bool {
        self.rank == 0
    }

    /// Send `outgoing` to rank `to` while receiving `incoming` from rank `from` (halo rows or
    /// planes).
    pub fn exchange(&self, to: usize, outgoing: &[f64], from: usize, incoming: &mut [f64]) {
        if to == self.rank && from == self.rank {
            incoming.copy_from_slice(outgoing);
        } else {
            backend::exchange(to, outgoing, from, incoming);
        }
    }

    /// Every rank of the group `members` (world ranks in increasing order, this one among them;
    /// every member calls it, and every rank of the world makes the same sequence of calls for
    /// groups of the same kind) sends the consecutive pieces of `outgoing`, `send_counts[m]`
    /// values for member m, and receives member m's piece for it into `incoming`,
    /// consecutively, `receive_counts[m]` values each. Over MPI on a communicator of the members
    /// (`MPI_Comm_split`, made at the group's first use), so that a message goes to each member
    /// only.
    pub fn all_to_all_among(
        &self,
        members: &[usize],
        outgoing: &[f64],
        send_counts: &[usize],
        incoming: &mut [f64],
        receive_counts: &[usize],
    ) {
        debug_assert!(members.contains(&self.rank));
        if members.len() == 1 {
            incoming.copy_from_slice(&outgoing[..send_counts[0]]);
        } else {
            backend::all_to_all_among(members, outgoing, send_counts, incoming, receive_counts);
        }
    }

    /// Rank 0 receives every rank's `outgoing`, in rank order, into `incoming` (`counts[r]`
    /// values from rank r); other ranks' `incoming` is untouched.
    pub fn gather_to_root(&self, outgoing: &[f64], counts: &[usize], incoming: &mut [f64]) {
        if self.size == 1 {
            incoming.copy_from_slice(outgoing);
        } else {
            backend::gather_to_root(self.is_root(), outgoing, counts, incoming);
        }
    }

    /// Every rank's `outgoing` (`counts[r]` values from rank r), consecutively in rank order, on
    /// every rank: the values each rank computed of a list every rank knows (the velocity at the
    /// collocation points whose stencils it owns).
    pub fn all_gather_pieces(&self, outgoing: &[f64], counts: &[usize]) -> Vec<f64> {
        if self.size == 1 {
            return outgoing.to_vec();
        }
        let mut incoming = vec![0.0; counts.iter().sum()];
        backend::all_gather_pieces(outgoing, counts, &mut incoming);
        incoming
    }

    /// Every rank's `value`, in rank order, on every rank (for reductions combined in a fixed
    /// order by the caller).
    pub fn all_gather(&self, value: f64) -> Vec<f64> {
        let mut values = vec![value; self.size];
        if self.size > 1 {
            backend::all_gather(value, &mut values);
        }
        values
    }

    /// Whether any rank says yes (the agreement on a stop).
    pub fn any(&self, flag: bool) -> bool {
        self.all_gather(if flag { 1.0 } else { 0.0 }).iter().any(|&f| f != 0.0)
    }
}

/// End every rank of the job after a panic on this one (`MPI_Abort`), which the others would
/// otherwise wait for at their next exchange; nothing without MPI.
pub fn end_job_after_panic() {
    #[cfg(feature = "mpi")]
    if mpi::environment::is_initialized() && !mpi::environment::is_finalized() {
        use mpi::topology::Communicator;
        mpi::topology::SimpleCommunicator::world().abort(101);
    }
}

/// The exchanges between processes, over `MPI_COMM_WORLD`.
#[cfg(feature = "mpi")]
mod backend {
    use std::cell::RefCell;
    use std::mem::ManuallyDrop;

    use mpi::collective::{CommunicatorCollectives, Root};
    use mpi::datatype::{Partition, PartitionMut};
    use mpi::topology::{Color, Communicator, SimpleCommunicator};

    pub fn exchange(to: usize, outgoing: &[f64], from: usize, incoming: &mut [f64]) {
        let world = SimpleCommunicator::world();
        let (to, from) = (world.process_at_rank(to as i32), world.process_at_rank(from as i32));
        mpi::point_to_point::send_receive_into(outgoing, &to, incoming, &from);
    }

    thread_local! {
        /// The communicator of each group used so far, by its members. Never freed: a group
        /// lives as long as the job, and freeing after `MPI_Finalize` (this thread's locals
        /// are dropped after the universe) is an error.
        static GROUPS: RefCell<Vec<(Vec<usize>, ManuallyDrop<SimpleCommunicator>)>> = const { RefCell::new(Vec::new()) };
    }

    pub fn all_to_all_among(
        members: &[usize],
        outgoing: &[f64],
        send_counts: &[usize],
        incoming: &mut [f64],
        receive_counts: &[usize],
    ) {
        let (send_counts, send_displacements) = counts_and_displacements(send_counts);
        let (receive_counts, receive_displacements) = counts_and_displacements(receive_counts);
        let send = Partition::new(outgoing, send_counts, send_displacements);
        let mut receive = PartitionMut::new(incoming, receive_counts, receive_displacements);
        let world = SimpleCommunicator::world();
        if members.len() == world.size() as usize {
            return world.all_to_all_varcount_into(&send, &mut receive);
        }
        GROUPS.with(|groups| {
            let mut groups = groups.borrow_mut();
            if !groups.iter().any(|(known, _)| known == members) {
                // Every rank of the world meets its first group of this kind here, together:
                // the split is collective. The groups of one kind are disjoint, so the first
                // member names one; ranks keep their world order within it.
                let color = Color::with_value(i32::try_from(members[0]).expect("a rank fits MPI's int"));
                let communicator = world.split_by_color(color).expect("this rank is a member of its group");
                groups.push((members.to_vec(), ManuallyDrop::new(communicator)));
            }
            let (_, communicator) = groups.iter().find(|(known, _)| known == members).expect("made above");
            communicator.all_to_all_varcount_into(&send, &mut receive);
        });
    }

    pub fn gather_to_root(is_root: bool, outgoing: &[f64], counts: &[usize], incoming: &mut [f64]) {
        let world = SimpleCommunicator::world();
        let root = world.process_at_rank(0);
        if is_root {
            let (counts, displacements) = counts_and_displacements(counts);
            let mut receive = PartitionMut::new(incoming, counts, displacements);
            root.gather_varcount_into_root(outgoing, &mut receive);
        } else {
            root.gather_varcount_into(outgoing);
        }
    }

    pub fn all_gather(value: f64, values: &mut [f64]) {
        SimpleCommunicator::world().all_gather_into(&value, values);
    }

    pub fn all_gather_pieces(outgoing: &[f64], counts: &[usize], incoming: &mut [f64]) {
        let (counts, displacements) = counts_and_displacements(counts);
        let mut receive = PartitionMut::new(incoming, counts, displacements);
        SimpleCommunicator::world().all_gather_varcount_into(outgoing, &mut receive);
    }

    /// MPI's counts and displacements of consecutive pieces of `counts` values each.
    fn counts_and_displacements(counts: &[usize]) -> (Vec<i32>, Vec<i32>) {
        let counts: Vec<i32> = counts.iter().map(|&c| i32::try_from(c).expect("a piece fits MPI's count")).collect();
        let displacements = counts
            .iter()
            .scan(0i32, |offset, &count| {
                let start = *offset;
                *offset += count;
                Some(start)
            })
            .collect();
        (counts, displacements)
    }
}

/// Without MPI there is one rank, which never exchanges with another.
#[cfg(not(feature = "mpi"))]
mod backend {
    pub fn exchange(_: usize, _: &[f64], _: usize, _: &mut [f64]) {
        unreachable!("one rank exchanges with itself only")
    }
    pub fn all_to_all_among(_: &[usize], _: &[f64], _: &[usize], _: &mut [f64], _: &[usize]) {
        unreachable!("one rank exchanges with itself only")
    }
    pub fn gather_to_root(_: bool, _: &[f64], _: &[usize], _: &mut [f64]) {
        unreachable!("one rank exchanges with itself only")
    }
    pub fn all_gather(_: f64, _: &mut [f64]) {
        unreachable!("one rank exchanges with itself only")
    }
    pub fn all_gather_pieces(_: &[f64], _: &[usize], _: &mut [f64]) {
        unreachable!("one rank exchanges with itself only")
    }
}
