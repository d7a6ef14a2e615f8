//! A simulation split over ranks (`grid::decomposition`: pencils) as the outside world sees it: the
//! whole state gathered on rank 0, whose outputs (log records, field planes, checkpoints) are
//! then made from it by the same code as on one process, and a rank's part cut from a whole
//! state (a resumed checkpoint). On one rank the simulation is whole and nothing is gathered.
//!
//! Bodies, the clock, the contact count and the coupling's history are the same on every rank; only the fields are
//! gathered, block by block in rank order, so the gathered state is bit for bit the state one
//! process computes (the split changes no arithmetic).

use super::outputs::OutputSchedule;
use super::{Observer, Simulation, State};
use crate::fluid::FluidState;
use crate::grid::{Field, Location, VELOCITY_LOCATIONS, VectorField};

/// Collect every rank's fields into `whole` (rank 0's whole simulation; `None` on the others),
/// with the clock, bodies and contacts of `local`. Every rank calls it.
pub fn gather(local: &Simulation, mut whole: Option<&mut Simulation>) {
    let (grid, pencils, fluid) = (&local.grid, local.grid.pencils, &local.state.fluid);
    let total = |location: Location| grid.whole_shape(location)[2];
    for (c, location) in VELOCITY_LOCATIONS.into_iter().enumerate() {
        let target = whole.as_deref_mut().map(|w| &mut w.state.fluid.velocity.components[c]);
        pencils.gather(&fluid.velocity.components[c], total(location), target);
    }
    let target = whole.as_deref_mut().map(|w| &mut w.state.fluid.pressure);
    pencils.gather(&fluid.pressure, total(Location::Centre), target);
    if let Some(convection) = &fluid.previous_convection {
        for (c, location) in VELOCITY_LOCATIONS.into_iter().enumerate() {
            let target = whole.as_deref_mut().map(|w| {
                let whole_grid = w.grid.clone();
                &mut w.state.fluid.previous_convection.get_or_insert_with(|| VectorField::zeros(&whole_grid)).components
                    [c]
            });
            pencils.gather(&convection.components[c], total(location), target);
        }
    }
    if let Some(whole) = whole {
        let (state, source) = (&mut whole.state, &local.state);
        if source.fluid.previous_convection.is_none() {
            state.fluid.previous_convection = None;
        }
        (state.step, state.time, state.contacts) = (source.step, source.time, source.contacts);
        state.bodies.clone_from(&source.bodies);
        state.coupling_history.clone_from(&source.coupling_history);
        whole.coupling = local.coupling;
    }
}

/// This rank's part of `whole` (every rank read it, from the same checkpoint), for `local`'s
/// pencil.
pub fn local_part(whole: &State, local: &Simulation) -> State {
    let pencils = local.grid.pencils;
    let cut = |field: &Field| pencils.local_part(field);
    let cut_vector = |vector: &VectorField| VectorField { components: vector.components.each_ref().map(cut) };
    State {
        step: whole.step,
        time: whole.time,
        fluid: FluidState {
            velocity: cut_vector(&whole.fluid.velocity),
            pressure: cut(&whole.fluid.pressure),
            previous_convection: whole.fluid.previous_convection.as_ref().map(cut_vector),
        },
        bodies: whole.bodies.clone(),
        contacts: whole.contacts,
        coupling_history: whole.coupling_history.clone(),
    }
}

/// The observer of the run loop on every rank. After each step that the output schedule reads
/// the state at (records, field planes, a checkpoint), the ranks gather it into rank 0's whole
/// simulation; rank 0's own observer (the run session) is then called with it after every
/// step, as it would be on one process: between gathers only the clock and the bodies of the
/// whole copy are current, and the schedule reads nothing else then.
pub struct Gathered<O> {
    role: Role<O>,
    schedule: OutputSchedule,
}

enum Role<O> {
    /// Rank 0, with the whole simulation when the run is split (`None` on one rank, where the
    /// local simulation is whole).
    Root { whole: Option<Box<Simulation>>, observer: O },
    /// Another rank: it takes part in the gathers.
    Follower,
}

impl<O> Gathered<O> {
    /// Rank 0's outputs, made by `observer`; `whole` is the whole simulation of a split run.
    pub fn root(schedule: OutputSchedule, whole: Option<Simulation>, observer: O) -> Self {
        Self { role: Role::Root { whole: whole.map(Box::new), observer }, schedule }
    }

    /// Another rank's part in the outputs.
    pub fn follower(schedule: OutputSchedule) -> Self {
        Self { role: Role::Follower, schedule }
    }

    /// Gather the current state (every rank calls it) and hand back rank 0's observer and its
    /// whole simulation (`None` for the whole on one rank: the local one is it).
    pub fn finish(self, local: &Simulation) -> Option<(Option<Simulation>, O)> {
        match self.role {
            Role::Root { mut whole, observer } => {
                if let Some(whole) = whole.as_deref_mut() {
                    gather(local, Some(whole));
                }
                Some((whole.map(|whole| *whole), observer))
            }
            Role::Follower => {
                gather(local, None);
                None
            }
        }
    }
}

impl<O: Observer> Observer for Gathered<O> {
    type Error = O::Error;

    fn after_step(&mut self, local: &Simulation) -> Result<(), O::Error> {
        let step = local.state.step;
        let due = self.schedule.reads_state(step);
        match &mut self.role {
            Role::Root { whole: None, observer } => observer.after_step(local),
            Role::Root { whole: Some(whole), observer } => {
                if due {
                    gather(local, Some(whole));
                } else {
                    let state = &mut whole.state;
                    (state.step, state.time, state.contacts) = (step, local.state.time, local.state.contacts);
                    state.bodies.clone_from(&local.state.bodies);
                }
                observer.after_step(whole)
            }
            Role::Follower => {
                if due {
                    gather(local, None);
                }
                Ok(())
            }
        }
    }
}
