//! Two resolved configurations (`run.toml`), key by key. Keys are dotted paths as `--set` takes
//! them (`fluid.re`, `obstacles.0.motion`, `domain.length.2`), so a reported key can be set
//! straight back. Floats agree within the tolerance; integers, strings and booleans exactly.

use serde::Serialize;

use super::compare::{Difference, Tolerance};

/// One key whose values differ (or that only one configuration has).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyDiff {
    pub key: String,
    /// The value as TOML text; absent when the key is missing on that side.
    pub a: Option<String>,
    pub b: Option<String>,
    /// Both are floats that agree within the tolerance (the key then does not count as a
    /// difference).
    pub within_tolerance: bool,
}

/// Keys of `a` and `b` that differ, in key order (tables' keys sorted, arrays by index).
pub fn compare_configs(a: &toml::Table, b: &toml::Table, tolerance: Tolerance) -> Vec<KeyDiff> {
    let mut found = Vec::new();
    tables("", a, b, tolerance, &mut found);
    found
}

fn tables(prefix: &str, a: &toml::Table, b: &toml::Table, tolerance: Tolerance, found: &mut Vec<KeyDiff>) {
    let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    for key in keys {
        let path = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        values(&path, a.get(key), b.get(key), tolerance, found);
    }
}

fn values(
    path: &str,
    a: Option<&toml::Value>,
    b: Option<&toml::Value>,
    tolerance: Tolerance,
    found: &mut Vec<KeyDiff>,
) {
    use toml::Value;
    match (a, b) {
        (Some(Value::Table(x)), Some(Value::Table(y))) => tables(path, x, y, tolerance, found),
        (Some(Value::Array(x)), Some(Value::Array(y))) if x.len() == y.len() => {
            for (index, (u, v)) in x.iter().zip(y).enumerate() {
                values(&format!("{path}.{index}"), Some(u), Some(v), tolerance, found);
            }
        }
        (Some(Value::Float(x)), Some(Value::Float(y))) if x.to_bits() != y.to_bits() => {
            let difference = Difference::of(*x, *y, 0.0);
            found.push(KeyDiff {
                key: path.to_string(),
                a: Some(text(a)),
                b: Some(text(b)),
                within_tolerance: !tolerance.exceeded(&difference),
            });
        }
        (Some(Value::Float(_)), Some(Value::Float(_))) => {}
        (x, y) if x != y => found.push(KeyDiff {
            key: path.to_string(),
            a: x.map(|_| text(x)),
            b: y.map(|_| text(y)),
            within_tolerance: false,
        }),
        _ => {}
    }
}

/// A value as one line of TOML (floats in shortest round-trip form, as the toml crate writes).
fn text(value: Option<&toml::Value>) -> String {
    value.map(|v| v.to_string()).unwrap_or_default()
}
