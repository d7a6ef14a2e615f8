//! The periodic box of a run: minimum-image separations along periodic axes, wrapping of
//! positions into the box, and unwrapping of wrapped positions into continuous paths. One
//! definition serves placement, collisions, field sampling and replay (Fig. 11a plots the
//! obstacle's unwrapped centre of mass).

/// Box lengths and which axes wrap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicBox {
    /// Box size along x, y, z.
    pub length: [f64; 3],
    /// Whether each axis is periodic.
    pub periodic: [bool; 3],
}

impl PeriodicBox {
    /// `to - from` with each periodic component taken to its nearest image (|component| <= L/2).
    pub fn separation(&self, from: [f64; 3], to: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|axis| {
            let delta = to[axis] - from[axis];
            let length = self.length[axis];
            if self.periodic[axis] { delta - length * (delta / length).round() } else { delta }
        })
    }

    /// `position` with each periodic component wrapped into [0, L).
    pub fn wrap(&self, position: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|axis| {
            if self.periodic[axis] { position[axis].rem_euclid(self.length[axis]) } else { position[axis] }
        })
    }

    /// Squared minimum-image distance, in the x-y plane when `planar` (a monolayer), else in 3-D.
    pub fn distance_squared(&self, from: [f64; 3], to: [f64; 3], planar: bool) -> f64 {
        let delta = self.separation(from, to);
        let planar_part = delta[0] * delta[0] + delta[1] * delta[1];
        if planar { planar_part } else { planar_part + delta[2] * delta[2] }
    }

    /// Continuous path from positions wrapped into the box: each step is the minimum image of the
    /// wrapped step, so the path is right while a body moves less than half a box between frames.
    pub fn unwrap(&self, wrapped: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut path = Vec::with_capacity(wrapped.len());
        let Some(&first) = wrapped.first() else {
            return path;
        };
        path.push(first);
        for pair in wrapped.windows(2) {
            let step = self.separation(pair[0], pair[1]);
            let last = path[path.len() - 1];
            path.push([last[0] + step[0], last[1] + step[1], last[2] + step[2]]);
        }
        path
    }
}
