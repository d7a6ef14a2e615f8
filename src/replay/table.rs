//! Tables written as CSV: a header line, then one line per row. Numbers use a fixed, shortest
//! round-trip notation (Rust's `Display` in the ordinary range, `{:e}` outside it), so the bytes
//! depend only on the values and a replay run twice writes identical files.

use super::ReplayError;
use std::path::Path;

/// A table of named columns; every cell is already formatted text.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Column names, written as the header line.
    pub columns: Vec<String>,
    /// Rows of cells, each as long as `columns`.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// An empty table with these column names.
    pub fn new(columns: &[&str]) -> Table {
        Table { columns: columns.iter().map(|c| c.to_string()).collect(), rows: Vec::new() }
    }

    /// Append a row of numbers.
    pub fn push_numbers(&mut self, values: &[f64]) {
        self.rows.push(values.iter().map(|v| number(*v)).collect());
    }

    /// The CSV text: header line first, `\n` line ends.
    pub fn to_csv(&self) -> String {
        let mut text = self.columns.join(",");
        text.push('\n');
        for row in &self.rows {
            text.push_str(&row.join(","));
            text.push('\n');
        }
        text
    }

    /// Write the CSV text to `path`.
    pub fn write(&self, path: &Path) -> Result<(), ReplayError> {
        std::fs::write(path, self.to_csv()).map_err(|source| ReplayError::Io { path: path.to_path_buf(), source })
    }
}

/// Shortest round-trip text of a number: plain decimal for 1e-4 <= |x| < 1e15 and zero,
/// scientific otherwise, `nan`/`inf`/`-inf` for the non-finite.
pub fn number(value: f64) -> String {
    if value.is_nan() {
        "nan".to_string()
    } else if value.is_infinite() {
        if value > 0.0 { "inf".to_string() } else { "-inf".to_string() }
    } else if value == 0.0 || (1e-4..1e15).contains(&value.abs()) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}
