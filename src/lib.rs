//! squirm: direct-forcing fictitious-domain simulation of squirmers (Lin & Gao, Phys. Rev. E 100,
//! 013304, 2019), with checkpointed bitwise-reproducible runs and MCAP logs.
//!
//! Modules follow the paper: `geometry` (vectors, quaternions, body shapes, the periodic box: the
//! ground floor), `grid` (the MAC grid and its halo), `spectral` (FFT/tridiagonal solvers and
//! transposes), `fluid` (Eqs. 16-20), `particles` (squirmers, collocation points, delta function,
//! direct forcing, Eqs. 1-3 and 21-29), `coupling` (the implicit particle-fluid coupling),
//! `collisions` (Eq. 4), `rigid_motion` (Eqs. 25-26 and 29 over the collision sub-steps),
//! `reduce` (fixed-order reductions), `ranks` (the MPI processes of a run split into pencils), `simulation` (state, workspace, the step
//! and the run loop), `log` (MCAP), `checkpoint`, `export` (VTK files for ParaView), `replay`
//! (the statistics of Sec. III), `diff` (where two runs part), `config` and `cli`; `random` is
//! the seeded generator of the random placement.

// Index loops mirror the component and axis sums of the equations.
#![allow(clippy::needless_range_loop)]

pub mod checkpoint;
pub mod cli;
pub mod collisions;
pub mod config;
pub mod coupling;
pub mod diff;
pub mod export;
pub mod fluid;
pub mod geometry;
pub mod grid;
pub mod log;
pub mod particles;
pub mod random;
pub mod ranks;
pub mod reduce;
pub mod replay;
pub mod rigid_motion;
pub mod simulation;
pub mod spectral;
