//! Vectors and 3x3 matrices of the lab or a body frame, stored as arrays and computed with
//! nalgebra. nalgebra's `dot`, `cross` and `norm` of a `Vector3` sum their terms in the order
//! written out component by component (x, then y, then z), so results are bitwise those of the
//! hand-written formulas they replaced.

use nalgebra::{Matrix3, Vector3};

/// A 3-vector (x, y, z).
pub type Vector = [f64; 3];

/// A 3x3 matrix, row by row.
pub type Matrix = [[f64; 3]; 3];

fn column(v: Vector) -> Vector3<f64> {
    Vector3::from(v)
}

pub fn add(a: Vector, b: Vector) -> Vector {
    (column(a) + column(b)).into()
}

pub fn sub(a: Vector, b: Vector) -> Vector {
    (column(a) - column(b)).into()
}

pub fn scale(a: Vector, s: f64) -> Vector {
    (column(a) * s).into()
}

pub fn dot(a: Vector, b: Vector) -> f64 {
    column(a).dot(&column(b))
}

pub fn cross(a: Vector, b: Vector) -> Vector {
    column(a).cross(&column(b)).into()
}

pub fn norm(a: Vector) -> f64 {
    column(a).norm()
}

/// Solution of a 3x3 linear system (LU with partial pivoting); zero when singular.
pub fn solve_linear(matrix: Matrix, rhs: Vector) -> Vector {
    match Matrix3::from_fn(|row, col| matrix[row][col]).lu().solve(&column(rhs)) {
        Some(solution) => solution.into(),
        None => [0.0; 3],
    }
}

/// Matrix times vector, row by row (nalgebra's product accumulates column by column).
pub fn multiply(matrix: Matrix, v: Vector) -> Vector {
    matrix.map(|row| dot(row, v))
}
