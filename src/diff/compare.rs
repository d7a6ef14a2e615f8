//! Comparing numbers: bitwise, or within a relative tolerance of each quantity's own scale, and
//! the running summary of one quantity (how many values differ, the first and the largest
//! difference and where).
//!
//! The relative difference is |a - b| / scale, with the scale the magnitude of the quantity the
//! number belongs to: the larger norm of the two vectors for a vector component, the largest
//! magnitude of the array for a field sample (both sides), |a| or |b| for a lone scalar. A
//! per-component scale would call a round-off-sized z force of a confined squirmer or a sample
//! near a zero crossing of u "100% different" across platforms; the quantity's scale is what a
//! reader of the numbers compares against.

use std::fmt;

use serde::Serialize;

/// How two numbers must agree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance(Option<f64>);

impl Tolerance {
    /// Every bit equal.
    pub const BITWISE: Tolerance = Tolerance(None);

    /// |a - b| <= relative * scale. `None` when `relative` is negative or not finite.
    pub fn relative(relative: f64) -> Option<Tolerance> {
        (relative.is_finite() && relative >= 0.0).then_some(Tolerance(Some(relative)))
    }

    /// The relative tolerance, `None` when bitwise.
    pub fn value(self) -> Option<f64> {
        self.0
    }

    /// Do `a` and `b`, of a quantity of magnitude `scale`, disagree beyond the tolerance?
    pub fn exceeded(self, difference: &Difference) -> bool {
        match self.0 {
            None => true,
            // An infinite difference (a NaN or an infinity on one side) exceeds any tolerance.
            Some(relative) => difference.abs.is_infinite() || difference.abs > relative * difference.scale,
        }
    }
}

/// Where a value sits: a body, a plane sample, a grid node, a component. Unused parts are absent.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Site {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body: Option<u64>,
    /// Plane sample (i, j), first in-plane axis first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample: Option<[u64; 2]>,
    /// Grid node (i, j, k) of a checkpoint field.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub node: Option<[u64; 3]>,
    /// Collocation point of a body's lambda.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub point: Option<u64>,
    /// The quantity within a part that holds several (a body's `velocity` in its state).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quantity: Option<&'static str>,
    /// Vector or quaternion component.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub component: Option<u64>,
}

impl Site {
    pub fn body(id: u64) -> Site {
        Site { body: Some(id), ..Site::default() }
    }

    pub fn with_component(mut self, component: usize) -> Site {
        self.component = Some(component as u64);
        self
    }
}

impl fmt::Display for Site {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts = Vec::new();
        if let Some(body) = self.body {
            parts.push(format!("body {body}"));
        }
        if let Some([i, j]) = self.sample {
            parts.push(format!("sample ({i}, {j})"));
        }
        if let Some([i, j, k]) = self.node {
            parts.push(format!("node ({i}, {j}, {k})"));
        }
        if let Some(point) = self.point {
            parts.push(format!("point {point}"));
        }
        if let Some(quantity) = self.quantity {
            parts.push(quantity.to_string());
        }
        if let Some(component) = self.component {
            parts.push(format!("component {component}"));
        }
        write!(f, "{}", parts.join(" "))
    }
}

/// A value on one side: a number, or text (an obstacle's shape, a plane's normal).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Value {
    Number(f64),
    Text(String),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            // Debug is Rust's shortest round-trip form (with an exponent for tiny and huge).
            Value::Number(number) => write!(f, "{number:?}"),
            Value::Text(text) => write!(f, "{text:?}"),
        }
    }
}

/// The difference of two numbers of a quantity of magnitude `scale`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Difference {
    pub abs: f64,
    pub rel: f64,
    pub scale: f64,
}

impl Difference {
    pub fn of(a: f64, b: f64, scale: f64) -> Difference {
        let abs = (a - b).abs();
        // A NaN on one side (never logged, but a checkpoint may be forged) is as far as it gets.
        let abs = if abs.is_nan() { f64::INFINITY } else { abs };
        let scale = scale.max(a.abs()).max(b.abs());
        let rel = if abs == 0.0 { 0.0 } else { abs / scale };
        Difference { abs, rel, scale }
    }
}

/// One difference, with both values and where it is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Instance {
    /// The logged step (the checkpoint's step for a checkpoint part).
    pub step: u64,
    #[serde(flatten)]
    pub site: Site,
    pub a: Value,
    pub b: Value,
    /// |a - b|; absent for text.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub abs: Option<f64>,
    /// |a - b| / scale of the quantity; absent for text.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rel: Option<f64>,
}

impl fmt::Display for Instance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let site = self.site.to_string();
        let site = if site.is_empty() { String::new() } else { format!(" {site}") };
        write!(f, "step {}{site}: {} vs {}", self.step, self.a, self.b)?;
        if let (Some(abs), Some(rel)) = (self.abs, self.rel) {
            write!(f, " (abs {abs:?}, rel {rel:?})")?;
        }
        Ok(())
    }
}

/// The running comparison of one quantity of one channel (or one checkpoint part).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QuantitySummary {
    pub channel: String,
    pub quantity: String,
    /// Values compared.
    pub compared: u64,
    /// Values whose bits differ.
    pub differing: u64,
    /// Values that differ beyond the tolerance (= `differing` when bitwise).
    pub beyond_tolerance: u64,
    /// The first difference beyond the tolerance, in step and then site order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first: Option<Instance>,
    /// The largest relative difference (text mismatches count as the largest).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max: Option<Instance>,
    /// The largest absolute difference, wherever it is (on another scale than `max`'s).
    pub max_abs: f64,
    #[serde(skip)]
    max_rel: f64,
}

impl QuantitySummary {
    pub fn new(channel: &str, quantity: &str) -> QuantitySummary {
        QuantitySummary {
            channel: channel.to_string(),
            quantity: quantity.to_string(),
            compared: 0,
            differing: 0,
            beyond_tolerance: 0,
            first: None,
            max: None,
            max_abs: 0.0,
            max_rel: -1.0,
        }
    }

    /// Does anything differ beyond the tolerance?
    pub fn differs(&self) -> bool {
        self.beyond_tolerance > 0
    }

    /// Compare one number; `site` is built only when the bits differ.
    #[inline]
    pub fn number(&mut self, tolerance: Tolerance, step: u64, a: f64, b: f64, scale: f64, site: impl FnOnce() -> Site) {
        self.compared += 1;
        if a.to_bits() == b.to_bits() {
            return;
        }
        let difference = Difference::of(a, b, scale);
        self.max_abs = self.max_abs.max(difference.abs);
        self.record(tolerance.exceeded(&difference), difference.rel, || Instance {
            step,
            site: site(),
            a: Value::Number(a),
            b: Value::Number(b),
            abs: Some(difference.abs),
            rel: Some(difference.rel),
        });
    }

    /// Compare two 3- or 4-vectors component by component, on the scale of their norms.
    #[inline]
    pub fn vector(&mut self, tolerance: Tolerance, step: u64, a: &[f64], b: &[f64], site: impl Fn() -> Site) {
        self.vector_on_scale(tolerance, step, a, b, 0.0, site);
    }

    /// [`Self::vector`] on the scale of their norms or `floor`, whichever is larger.
    #[inline]
    pub fn vector_on_scale(
        &mut self,
        tolerance: Tolerance,
        step: u64,
        a: &[f64],
        b: &[f64],
        floor: f64,
        site: impl Fn() -> Site,
    ) {
        let same = a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        if same {
            self.compared += a.len() as u64;
            return;
        }
        let scale = norm(a).max(norm(b)).max(floor);
        for (component, (x, y)) in a.iter().zip(b).enumerate() {
            self.number(tolerance, step, *x, *y, scale, || site().with_component(component));
        }
    }

    /// Compare two texts (or structural facts printed as text); a mismatch is always beyond
    /// any tolerance.
    pub fn text(&mut self, step: u64, site: Site, a: &str, b: &str) {
        self.compared += 1;
        if a != b {
            self.record(true, f64::INFINITY, || Instance {
                step,
                site,
                a: Value::Text(a.to_string()),
                b: Value::Text(b.to_string()),
                abs: None,
                rel: None,
            });
        }
    }

    fn record(&mut self, beyond: bool, rel: f64, instance: impl FnOnce() -> Instance) {
        self.differing += 1;
        let first = beyond && self.first.is_none();
        let largest = rel > self.max_rel;
        if !(first || largest) {
            if beyond {
                self.beyond_tolerance += 1;
            }
            return;
        }
        let instance = instance();
        if beyond {
            self.beyond_tolerance += 1;
            if first {
                self.first = Some(instance.clone());
            }
        }
        if largest {
            self.max_rel = rel;
            self.max = Some(instance);
        }
    }
}

pub fn norm(values: &[f64]) -> f64 {
    values.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// The largest magnitude in two arrays: the scale of a field's samples.
pub fn max_magnitude(a: impl Iterator<Item = f64>, b: impl Iterator<Item = f64>) -> f64 {
    a.chain(b).fold(0.0, |largest, value| if value.abs() > largest { value.abs() } else { largest })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_zero_differs_bitwise_but_not_within_any_tolerance() {
        let mut bitwise = QuantitySummary::new("c", "q");
        bitwise.number(Tolerance::BITWISE, 1, 0.0, -0.0, 0.0, Site::default);
        assert!(bitwise.differs());
        let mut zero = QuantitySummary::new("c", "q");
        zero.number(Tolerance::relative(0.0).unwrap(), 1, 0.0, -0.0, 0.0, Site::default);
        assert!(!zero.differs() && zero.differing == 1);
    }

    #[test]
    fn a_vector_component_is_judged_on_the_vector_norm() {
        // A round-off z component of a large in-plane force: 100% apart alone, 1e-16 of |F|.
        let mut summary = QuantitySummary::new("c", "force");
        let tolerance = Tolerance::relative(1e-12).unwrap();
        summary.vector(tolerance, 1, &[3.0, 4.0, 1e-16], &[3.0, 4.0, -4e-16], || Site::body(7));
        assert!(!summary.differs() && summary.differing == 1);
        let max = summary.max.clone().unwrap();
        assert_eq!((max.site.body, max.site.component, max.rel), (Some(7), Some(2), Some(5e-16 / 5.0)));
        summary.vector(tolerance, 2, &[3.0, 4.0, 0.0], &[3.0, 4.0 + 1e-9, 0.0], || Site::body(7));
        assert_eq!(summary.first.unwrap().step, 2);
    }

    #[test]
    fn a_nan_exceeds_every_tolerance() {
        let difference = Difference::of(1.0, f64::NAN, 0.0);
        assert!(Tolerance::relative(1e300).unwrap().exceeded(&difference));
        assert!(Tolerance::relative(-1.0).is_none() && Tolerance::relative(f64::NAN).is_none());
    }
}
