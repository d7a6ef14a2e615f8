//! Field planes: which logged plane is the monolayer plane, and checking one record's layout.
//! Only planes normal to z are used for the in-plane statistics (C_uu, Eq. 30; PDF of u', Fig. 5;
//! mean |u|, Fig. 10): x and y are periodic in every run, so the plane is periodic too, as the
//! FFT autocorrelation of Eq. (30) assumes.

use super::ReplayError;
use crate::config::Config;
use crate::geometry::Axis;
use crate::simulation::records::FieldPlaneRecord;
use std::collections::BTreeMap;

/// One checked z plane: the in-plane velocity components and the solid mask.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneSample<'a> {
    /// Samples along x and along y.
    pub size: [usize; 2],
    /// Sample spacing.
    pub spacing: f64,
    /// u, row-major with x fastest.
    pub u: &'a [f64],
    /// v, same layout.
    pub v: &'a [f64],
    /// Solid mask (1 inside a body), same layout.
    pub solid: &'a [f64],
}

impl PlaneSample<'_> {
    /// Whether sample `index` lies in the fluid (cell centre outside every body).
    pub fn is_fluid(&self, index: usize) -> bool {
        self.solid[index] < 0.5
    }
}

/// The plane used for in-plane statistics: among planes normal to z, the one closest to the
/// monolayer plane z = Lz/2 (where `confine = "monolayer"` holds the squirmers), ties
/// broken by name. `None` when there is none.
pub fn monolayer_plane<'a>(
    config: &Config,
    fields: &'a BTreeMap<String, Vec<FieldPlaneRecord>>,
) -> Option<(&'a str, &'a [FieldPlaneRecord])> {
    let target = 0.5 * config.domain.length[2];
    let mut best: Option<(&str, &[FieldPlaneRecord], f64)> = None;
    for (name, records) in fields {
        let Some(first) = records.first() else {
            continue;
        };
        if first.normal != Axis::Z {
            continue;
        }
        let distance = (first.coordinate - target).abs();
        if best.is_none_or(|(_, _, best_distance)| distance < best_distance) {
            best = Some((name.as_str(), records.as_slice(), distance));
        }
    }
    best.map(|(name, records, _)| (name, records))
}

/// One z-plane record's arrays, checking its layout.
pub fn check_plane(record: &FieldPlaneRecord) -> Result<PlaneSample<'_>, ReplayError> {
    let bad =
        |what: &str| ReplayError::BadData { what: format!("/fields/{} at step {}: {what}", record.name, record.step) };
    if record.normal != Axis::Z {
        return Err(bad(&format!("normal \"{}\" where \"z\" is needed", record.normal)));
    }
    let size = [record.size[0] as usize, record.size[1] as usize];
    let count = size[0] * size[1];
    if count == 0 {
        return Err(bad("empty plane"));
    }
    if !(record.spacing.is_finite() && record.spacing > 0.0) {
        return Err(bad(&format!("spacing {} is not a positive number", record.spacing)));
    }
    let check = |name: &str, values: &'_ [f64]| -> Result<(), ReplayError> {
        if values.len() != count {
            return Err(bad(&format!("`{name}` has {} values, size says {count}", values.len())));
        }
        Ok(())
    };
    check("u", &record.u)?;
    check("v", &record.v)?;
    check("solid", &record.solid)?;
    Ok(PlaneSample { size, spacing: record.spacing, u: &record.u, v: &record.v, solid: &record.solid })
}

/// Any logged plane, checked: its in-plane axes and the velocity along every axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneView<'a> {
    /// The first and second in-plane axes (x,y for a z plane; x,z for a y plane; y,z for x).
    pub axes: [usize; 2],
    /// The normal axis.
    pub normal: usize,
    /// Where the plane was sampled along its normal.
    pub coordinate: f64,
    /// Samples along the two in-plane axes.
    pub size: [usize; 2],
    /// In-plane coordinates of sample (0, 0).
    pub origin: [f64; 2],
    /// Sample spacing.
    pub spacing: f64,
    /// u, v, w, first in-plane axis fastest.
    pub velocity: [&'a [f64]; 3],
    /// Solid mask, same layout.
    pub solid: &'a [f64],
}

impl PlaneView<'_> {
    /// In-plane coordinates of sample `index`.
    pub fn position(&self, index: usize) -> [f64; 2] {
        let (i, j) = (index % self.size[0], index / self.size[0]);
        [self.origin[0] + self.spacing * i as f64, self.origin[1] + self.spacing * j as f64]
    }

    /// The velocity of sample `index`.
    pub fn velocity_at(&self, index: usize) -> [f64; 3] {
        [self.velocity[0][index], self.velocity[1][index], self.velocity[2][index]]
    }

    /// Whether sample `index` lies in the fluid.
    pub fn is_fluid(&self, index: usize) -> bool {
        self.solid[index] < 0.5
    }

    /// Every `stride`-th sample along both axes: its in-plane position and the velocity
    /// components along the two in-plane axes (arrows to draw).
    pub fn arrows(&self, stride: usize) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let (mut tails, mut vectors) = (Vec::new(), Vec::new());
        for j in (0..self.size[1]).step_by(stride.max(1)) {
            for i in (0..self.size[0]).step_by(stride.max(1)) {
                let index = i + self.size[0] * j;
                let velocity = self.velocity_at(index);
                tails.push(self.position(index));
                vectors.push([velocity[self.axes[0]], velocity[self.axes[1]]]);
            }
        }
        (tails, vectors)
    }
}

/// Any plane record's arrays, checking their layout.
pub fn view(record: &FieldPlaneRecord) -> Result<PlaneView<'_>, ReplayError> {
    let bad = |what: String| ReplayError::BadData {
        what: format!("/fields/{} at step {}: {what}", record.name, record.step),
    };
    let size = [record.size[0] as usize, record.size[1] as usize];
    let count = size[0] * size[1];
    if count == 0 {
        return Err(bad("empty plane".into()));
    }
    if !(record.spacing.is_finite() && record.spacing > 0.0) {
        return Err(bad(format!("spacing {} is not a positive number", record.spacing)));
    }
    for (name, values) in [("u", &record.u), ("v", &record.v), ("w", &record.w), ("solid", &record.solid)] {
        if values.len() != count {
            return Err(bad(format!("`{name}` has {} values, size says {count}", values.len())));
        }
    }
    let axes = record.normal.in_plane();
    Ok(PlaneView {
        axes,
        normal: record.normal.index(),
        coordinate: record.coordinate,
        size,
        origin: [record.origin[axes[0]], record.origin[axes[1]]],
        spacing: record.spacing,
        velocity: [&record.u, &record.v, &record.w],
        solid: &record.solid,
    })
}

/// Samples every `stride` along both axes, about `across` of them along the longer side.
pub fn arrow_stride(size: [usize; 2], across: usize) -> usize {
    (size[0].max(size[1]) / across.max(1)).max(1)
}

/// The vertical plane of a monolayer (Fig. 4d, h): among planes normal to x or y, the one closest
/// to the middle of its axis, ties broken by name. `None` when there is none.
pub fn vertical_plane<'a>(
    config: &Config,
    fields: &'a BTreeMap<String, Vec<FieldPlaneRecord>>,
) -> Option<(&'a str, &'a [FieldPlaneRecord])> {
    let mut best: Option<(&str, &[FieldPlaneRecord], f64)> = None;
    for (name, records) in fields {
        let Some(first) = records.first() else {
            continue;
        };
        if first.normal == Axis::Z {
            continue;
        }
        let distance = (first.coordinate - 0.5 * config.domain.length[first.normal.index()]).abs();
        if best.is_none_or(|(_, _, best_distance)| distance < best_distance) {
            best = Some((name.as_str(), records.as_slice(), distance));
        }
    }
    best.map(|(name, records, _)| (name, records))
}
