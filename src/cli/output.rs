//! Tabular output: CSV with a header row, or JSON (an array of objects of strings).

use super::Failure;
use std::io::Write;

/// The output format of a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// CSV with a header row.
    Csv,
    /// A JSON array of objects, every value a string.
    Json,
}

/// A table of strings, written in one go once every cell is computed (so that an
/// error leaves stdout empty).
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    pub fn new(header: &[&str]) -> Table {
        Table {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    pub fn push(&mut self, row: Vec<String>) {
        debug_assert_eq!(row.len(), self.header.len());
        self.rows.push(row);
    }

    pub fn render(&self, format: Format) -> String {
        match format {
            Format::Csv => {
                let mut w = csv::Writer::from_writer(Vec::new());
                w.write_record(&self.header).expect("in-memory write");
                for r in &self.rows {
                    w.write_record(r).expect("in-memory write");
                }
                String::from_utf8(w.into_inner().expect("in-memory flush")).expect("utf-8")
            }
            Format::Json => {
                let rows: Vec<serde_json::Map<String, serde_json::Value>> = self
                    .rows
                    .iter()
                    .map(|r| {
                        self.header
                            .iter()
                            .cloned()
                            .zip(r.iter().map(|c| serde_json::Value::String(c.clone())))
                            .collect()
                    })
                    .collect();
                let mut s = serde_json::to_string_pretty(&rows).expect("strings serialise");
                s.push('\n');
                s
            }
        }
    }

    pub fn print(&self, format: Format) -> Result<(), Failure> {
        let mut out = std::io::stdout().lock();
        out.write_all(self.render(format).as_bytes())?;
        Ok(())
    }
}

/// Shortest round-trip decimal of an IEEE value: positional between 1e-5 and 1e16,
/// scientific outside.
pub fn shortest<F: std::fmt::Display + std::fmt::LowerExp + Into<f64> + Copy>(x: F) -> String {
    let v: f64 = x.into();
    if v == 0.0 || !v.is_finite() || (1e-5..1e16).contains(&v.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}
