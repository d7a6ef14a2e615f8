//! The squirmer model (paper Sec. II A): tangential surface slip with two modes (Eq. 2) and
//! the solenoidal interior active velocity u_a that the direct forcing imposes inside the
//! particle (Eq. 3, after Li et al.).

use crate::geometry::{Vector, add, dot, norm, scale, sub};

/// The factors by which a collocation point's lever arm is stretched where the B1 and the B2
/// mode of u_a are evaluated (`crate::particles::Discretization::active_stretch`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveStretch {
    pub b1: f64,
    pub b2: f64,
}

impl ActiveStretch {
    /// Eq. (3) as written.
    pub const NONE: Self = Self { b1: 1.0, b2: 1.0 };
}

/// Parameters shared by all squirmers of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SquirmerModel {
    pub radius: f64,
    pub b1: f64,
    /// B2 = beta * B1.
    pub b2: f64,
    /// Exponent m of Eq. (3).
    pub exponent: i32,
}

impl SquirmerModel {
    /// Free-space Stokes swimming speed U0 = 2 B1 / 3 (Blake 1971).
    pub fn stokes_speed(&self) -> f64 {
        2.0 * self.b1 / 3.0
    }

    /// Eq. (2): u_theta^s = B1 sin(theta) + B2 sin(theta) cos(theta).
    pub fn surface_slip(&self, theta_cos: f64, theta_sin: f64) -> f64 {
        self.b1 * theta_sin + self.b2 * theta_sin * theta_cos
    }

    /// u_a with each mode's lever arm stretched by its own factor: B1's part of Eq. (3) at
    /// `stretch.b1` r, B2's at `stretch.b2` r (Eq. 3 is linear in B1 and B2). Equal factors take
    /// Eq. (3) in one evaluation, so the paper's scheme (both 1) is Eq. (3) as written, bit for bit.
    pub fn stretched_active_velocity(&self, r: Vector, e: Vector, stretch: ActiveStretch) -> Vector {
        if stretch.b1 == stretch.b2 {
            return self.active_velocity(scale(r, stretch.b1), e);
        }
        let b1_mode = Self { b2: 0.0, ..*self };
        let b2_mode = Self { b1: 0.0, ..*self };
        add(b1_mode.active_velocity(scale(r, stretch.b1), e), b2_mode.active_velocity(scale(r, stretch.b2), e))
    }

    /// Eq. (3): u_a at lab offset `r` from the centre of a squirmer swimming along `e`:
    /// [q^m - q^{m+1}] (u_s cot(theta) + du_s/dtheta) e_r + [(m+3) q^{m+1} - (m+2) q^m] u_s e_theta,
    /// q = |r|/a. With u_s = (B1 + B2 cos) sin, u_s cot + du_s/dtheta = 2 B1 cos + B2 (3 cos^2 - 1)
    /// and u_s e_theta = (B1 + B2 cos) (cos e_r - e), so no division by sin(theta) is needed.
    pub fn active_velocity(&self, r: Vector, e: Vector) -> Vector {
        let distance = norm(r);
        if distance == 0.0 {
            return [0.0; 3];
        }
        let q = distance / self.radius;
        let m = self.exponent;
        let q_m = libm::pow(q, f64::from(m));
        let q_m1 = q_m * q;
        let radial_unit = scale(r, 1.0 / distance);
        let cos = dot(radial_unit, e);
        let radial = (q_m - q_m1) * (2.0 * self.b1 * cos + self.b2 * (3.0 * cos * cos - 1.0));
        let tangential = f64::from(m + 3) * q_m1 - f64::from(m + 2) * q_m;
        let slip_along_e_theta = scale(sub(scale(radial_unit, cos), e), self.b1 + self.b2 * cos);
        add(scale(radial_unit, radial), scale(slip_along_e_theta, tangential))
    }
}
