//! Unit quaternions (w, x, y, z) turning body-frame vectors into the lab frame, and their update
//! by an angular velocity (the orientation part of Eq. 29 of Lin & Gao 2019).
//!
//! Products are nalgebra's `Quaternion` product, whose terms are summed in the order of the
//! Hamilton product written out. Two things are written here rather than taken from nalgebra,
//! because nalgebra sums their terms in another order and would move the last bits of every state
//! hash: the rotation of a vector (`UnitQuaternion * Vector3` adds v + w t + u x t from the other
//! end) and the normalization (nalgebra's quaternion norm sums x, y, z, then w). Angles go
//! through `libm`, so trigonometry is the same on every platform.

use nalgebra::Vector3;

use super::vector::Vector;

/// Unit quaternion (w, x, y, z), body to lab.
pub type Quaternion = [f64; 4];

fn quaternion(q: Quaternion) -> nalgebra::Quaternion<f64> {
    nalgebra::Quaternion::new(q[0], q[1], q[2], q[3])
}

fn components(q: nalgebra::Quaternion<f64>) -> Quaternion {
    [q.w, q.i, q.j, q.k]
}

/// Rotate a body-frame vector into the lab frame: v + w t + u x t with t = 2 u x v, u the vector
/// part of `q`.
pub fn rotate(q: Quaternion, v: Vector) -> Vector {
    let [w, x, y, z] = q;
    let u = Vector3::new(x, y, z);
    let v = Vector3::from(v);
    let t = u.cross(&v) * 2.0;
    (v + t * w + u.cross(&t)).into()
}

/// Lab-frame vector into the body frame.
pub fn rotate_inverse(q: Quaternion, v: Vector) -> Vector {
    rotate([q[0], -q[1], -q[2], -q[3]], v)
}

/// Hamilton product a b: the rotation b, then a.
pub fn quaternion_product(a: Quaternion, b: Quaternion) -> Quaternion {
    components(quaternion(a) * quaternion(b))
}

/// Quaternion turned by the lab-frame rotation vector `omega * dt` (exact exponential map,
/// renormalized so that round-off never accumulates).
pub fn integrate_rotation(q: Quaternion, omega: Vector, dt: f64) -> Quaternion {
    let omega = Vector3::from(omega);
    let angle = omega.norm() * dt;
    if angle == 0.0 {
        return q;
    }
    let half = 0.5 * angle;
    let axis = omega * (1.0 / omega.norm());
    let s = libm::sin(half);
    let turn = [libm::cos(half), axis[0] * s, axis[1] * s, axis[2] * s];
    let [w, x, y, z] = quaternion_product(turn, q);
    let length = (w * w + x * x + y * y + z * z).sqrt();
    [w / length, x / length, y / length, z / length]
}

/// The quaternion of a rotation by `angle` radians about z.
pub fn quaternion_about_z(angle: f64) -> Quaternion {
    [libm::cos(0.5 * angle), 0.0, 0.0, libm::sin(0.5 * angle)]
}

/// The quaternion turning body z onto `direction` (shortest arc).
pub fn quaternion_from_z(direction: Vector) -> Quaternion {
    let direction = Vector3::from(direction);
    let e = direction * (1.0 / direction.norm());
    let z = Vector3::z();
    let c = z.dot(&e);
    if c < -1.0 + 1e-15 {
        return [0.0, 1.0, 0.0, 0.0];
    }
    let axis = z.cross(&e);
    let w = 1.0 + c;
    let length = (w * w + axis.dot(&axis)).sqrt();
    [w / length, axis[0] / length, axis[1] / length, axis[2] / length]
}
