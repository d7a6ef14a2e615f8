//! The vocabulary every floor shares, on the ground floor: vectors and 3x3 matrices (`vector`),
//! unit quaternions (`quaternion`), body shapes with their signed distances, volumes and surface
//! elements (`shape`), the periodic box (`periodic`) and the coordinate axes (`axis`). It imports no other module of the
//! crate; configuration, particles, collisions, the log, export and replay import it.
//!
//! Vectors are stored as `[f64; 3]` (quaternions as `[f64; 4]`, w first), the form the state,
//! the checkpoint and the log records carry; the arithmetic is nalgebra's (`Vector3`,
//! `Quaternion`, `Matrix3`), in the operation order the golden hashes were blessed with.

mod axis;
mod periodic;
mod quaternion;
mod shape;
mod vector;

pub use axis::Axis;
pub use periodic::PeriodicBox;
pub use quaternion::{
    Quaternion, integrate_rotation, quaternion_about_z, quaternion_from_z, quaternion_product, rotate, rotate_inverse,
};
pub use shape::{BodyShape, SurfaceSample};
pub use vector::{Matrix, Vector, add, cross, dot, multiply, norm, scale, solve_linear, sub};
