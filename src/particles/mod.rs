//! Rigid bodies of the direct-forcing fictitious domain method (paper Sec. II A-C): squirmers
//! and obstacles share one representation, a rigid-body kinematic state plus Lagrangian
//! collocation points carrying the pseudo body force lambda (Eqs. 21-28).
//!
//! Sub-modules: `squirmer` (surface modes and the interior active field, Eqs. 1-3),
//! `collocation` (point sets filling a body), `delta` (trilinear interpolation and spreading),
//! `forcing` (the particle sub-problem, Eqs. 25-29), `placement` (explicit and seeded random
//! placement).

pub mod collocation;
pub mod delta;
pub mod forcing;
pub mod placement;
pub mod squirmer;

use std::sync::Arc;

pub type Vector = [f64; 3];

pub fn add(a: Vector, b: Vector) -> Vector {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub fn sub(a: Vector, b: Vector) -> Vector {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn scale(a: Vector, s: f64) -> Vector {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub fn dot(a: Vector, b: Vector) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross(a: Vector, b: Vector) -> Vector {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

pub fn norm(a: Vector) -> f64 {
    dot(a, a).sqrt()
}

/// Unit quaternion (w, x, y, z), body to lab.
pub type Quaternion = [f64; 4];

/// Rotate a body-frame vector into the lab frame.
pub fn rotate(q: Quaternion, v: Vector) -> Vector {
    let [w, x, y, z] = q;
    let u = [x, y, z];
    let t = scale(cross(u, v), 2.0);
    add(add(v, scale(t, w)), cross(u, t))
}

/// Lab-frame vector into the body frame.
pub fn rotate_inverse(q: Quaternion, v: Vector) -> Vector {
    rotate([q[0], -q[1], -q[2], -q[3]], v)
}

/// Hamilton product a b: the rotation b, then a.
pub fn quaternion_product(a: Quaternion, b: Quaternion) -> Quaternion {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// Quaternion turned by the lab-frame rotation vector `omega * dt` (exact exponential map,
/// renormalized so that round-off never accumulates).
pub fn integrate_rotation(q: Quaternion, omega: Vector, dt: f64) -> Quaternion {
    let angle = norm(omega) * dt;
    if angle == 0.0 {
        return q;
    }
    let half = 0.5 * angle;
    let axis = scale(omega, 1.0 / norm(omega));
    let s = libm::sin(half);
    let turn = [libm::cos(half), axis[0] * s, axis[1] * s, axis[2] * s];
    let r = quaternion_product(turn, q);
    let length = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]).sqrt();
    [r[0] / length, r[1] / length, r[2] / length, r[3] / length]
}

/// The quaternion of a rotation by `angle` radians about z.
pub fn quaternion_about_z(angle: f64) -> Quaternion {
    [libm::cos(0.5 * angle), 0.0, 0.0, libm::sin(0.5 * angle)]
}

/// The quaternion turning body z onto `direction` (shortest arc).
pub fn quaternion_from_z(direction: Vector) -> Quaternion {
    let e = scale(direction, 1.0 / norm(direction));
    let z = [0.0, 0.0, 1.0];
    let c = dot(z, e);
    if c < -1.0 + 1e-15 {
        return [0.0, 1.0, 0.0, 0.0];
    }
    let axis = cross(z, e);
    let w = 1.0 + c;
    let length = (w * w + dot(axis, axis)).sqrt();
    [w / length, axis[0] / length, axis[1] / length, axis[2] / length]
}

/// Kinematic state of a rigid body: everything Eqs. (25)-(29) advance.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidState {
    /// Centre of mass, wrapped into the box along periodic axes.
    pub position: Vector,
    pub quaternion: Quaternion,
    pub velocity: Vector,
    pub angular_velocity: Vector,
}

/// Forces and torques of the last step, as logged (F_H, T_H of Eqs. 10-11; F_C, T_C of Eq. 4).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Loads {
    pub force_hydro: Vector,
    pub torque_hydro: Vector,
    pub force_collision: Vector,
    pub torque_collision: Vector,
}

/// How a body moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mobility {
    /// Moved by F_H + F_C (+ gravity) in 3-D.
    Free,
    /// Moved in the plane z = const, rotating about z only (monolayer).
    InPlane,
    /// Held in place, turning at its prescribed `spin` (usually zero); its F_H and T_H are the
    /// force and torque that hold it.
    Fixed,
}

/// The collocation points of a body in its own frame, shared by bodies of one shape.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSet {
    pub offsets: Vec<Vector>,
    pub volumes: Vec<f64>,
    /// Sum of the point volumes (= the body's volume).
    pub volume: f64,
    /// Geometric inertia tensor about the centroid, sum of dV (|r|^2 I - r r), body frame.
    pub inertia: [[f64; 3]; 3],
}

impl PointSet {
    /// The point set of `offsets` with their `volumes`, moved so that its volume-weighted
    /// centroid is the body centre (sum r dV = 0; a Fibonacci shell's is not exactly): Eqs.
    /// (25)-(26) and Newton's law for the body assume it.
    pub fn new(offsets: Vec<Vector>, volumes: Vec<f64>) -> Self {
        let volume = crate::reduce::ordered_sum(volumes.iter().copied());
        let mut first_moment = [0.0; 3];
        for (r, dv) in offsets.iter().zip(&volumes) {
            first_moment = add(first_moment, scale(*r, *dv));
        }
        let centroid = scale(first_moment, 1.0 / volume);
        let offsets: Vec<Vector> = offsets.iter().map(|r| sub(*r, centroid)).collect();
        let mut inertia = [[0.0; 3]; 3];
        for (r, dv) in offsets.iter().zip(&volumes) {
            let r2 = dot(*r, *r);
            for a in 0..3 {
                for b in 0..3 {
                    let delta = if a == b { r2 } else { 0.0 };
                    inertia[a][b] += dv * (delta - r[a] * r[b]);
                }
            }
        }
        Self { offsets, volumes, volume, inertia }
    }
}

/// What a body is.
#[derive(Debug, Clone, PartialEq)]
pub enum BodyKind {
    Squirmer,
    /// Index into the configuration's `obstacles`.
    Obstacle {
        index: usize,
    },
}

/// A rigid body with its Lagrangian forcing.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub kind: BodyKind,
    pub mobility: Mobility,
    pub density_ratio: f64,
    pub rigid: RigidState,
    pub points: Arc<PointSet>,
    /// lambda at every collocation point, lab frame: state carried from step to step.
    pub lambda: Vec<Vector>,
    pub loads: Loads,
    /// Prescribed angular velocity of a fixed body (`obstacles.spin`); zero otherwise.
    pub spin: Vector,
}

impl Body {
    /// Swimming direction e: the body z axis in the lab frame.
    pub fn orientation(&self) -> Vector {
        rotate(self.rigid.quaternion, [0.0, 0.0, 1.0])
    }

    pub fn mass(&self) -> f64 {
        self.density_ratio * self.points.volume
    }

    /// Angular velocity change from an angular impulse (torque times time), respecting the
    /// mobility: about z only in plane, J^{-1} L / rho_r in 3-D.
    pub fn angular_response(&self, impulse: Vector) -> Vector {
        let inertia = self.inertia_lab();
        match self.mobility {
            Mobility::Fixed => [0.0; 3],
            Mobility::InPlane => [0.0, 0.0, impulse[2] / (self.density_ratio * inertia[2][2])],
            Mobility::Free => scale(solve_linear(inertia, impulse), 1.0 / self.density_ratio),
        }
    }

    /// Geometric inertia in the lab frame: R J R^T.
    pub fn inertia_lab(&self) -> [[f64; 3]; 3] {
        let q = self.rigid.quaternion;
        let columns: [Vector; 3] = std::array::from_fn(|b| {
            let column = [self.points.inertia[0][b], self.points.inertia[1][b], self.points.inertia[2][b]];
            rotate(q, column)
        });
        // columns[b] = (R J) e_b; R applied to row a of R J gives column a of R J R^T.
        let rows: [Vector; 3] = std::array::from_fn(|a| rotate(q, [columns[0][a], columns[1][a], columns[2][a]]));
        std::array::from_fn(|a| std::array::from_fn(|b| rows[b][a]))
    }
}

/// Solution of a 3x3 linear system (LU with partial pivoting); zero when singular.
pub fn solve_linear(matrix: [[f64; 3]; 3], rhs: Vector) -> Vector {
    let m = nalgebra::Matrix3::from_fn(|a, b| matrix[a][b]);
    match m.lu().solve(&nalgebra::Vector3::new(rhs[0], rhs[1], rhs[2])) {
        Some(x) => [x[0], x[1], x[2]],
        None => [0.0; 3],
    }
}

/// Matrix times vector.
pub fn multiply(matrix: [[f64; 3]; 3], v: Vector) -> Vector {
    std::array::from_fn(|a| matrix[a][0] * v[0] + matrix[a][1] * v[1] + matrix[a][2] * v[2])
}
