//! squirm: direct-forcing fictitious-domain simulation of squirmers (Lin & Gao, Phys. Rev. E 100,
//! 013304, 2019), with checkpointed bitwise-reproducible runs and MCAP logs.

pub mod config;
pub mod log;
pub mod obstacles;
pub mod replay;
