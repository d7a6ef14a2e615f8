//! squirm: direct-forcing fictitious-domain simulation of squirmers (Lin & Gao, Phys. Rev. E 100,
//! 013304, 2019), with checkpointed bitwise-reproducible runs and MCAP logs.

pub mod config;
pub mod fluid;
pub mod grid;
pub mod log;
pub mod reduce;
pub mod spectral;
pub mod collisions;
pub mod obstacles;
pub mod particles;
pub mod simulation;
pub mod checkpoint;
pub mod cli;
