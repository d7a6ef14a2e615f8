//! Rigid obstacles (Sec. III C of Lin & Gao 2019): the short circular cylinder, the wedge-like
//! cylinder, and spheres.

pub mod geometry;
