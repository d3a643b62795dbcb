//! The golden tables (DESIGN.md section 5), embedded in the library: every CSV of `golden/`
//! as this build ships it, reachable without a file path and without the `mpfr` feature, with
//! a validated parser that returns typed rows.
//!
//! The files are compiled in with `include_str!` (about 1.7 MB of text, in the binary only
//! when used). [`FILES`] lists them with the paths of `golden/manifest.json`; [`table`] and
//! [`Table::parse`] split any golden CSV (the format guaranteed in `golden/README.md`, "CSV
//! format": ASCII, LF, one header line, no quoting); [`flow_table`], [`ring_table`] and
//! [`parse_flow_rows`] / [`parse_ring_rows`] return typed rows, every hex float read
//! exactly by [`parse_hex_float`] (pure Rust, canonical form only). Decimals and exact
//! fractions stay text (`&str`), as printed: 40 proved digits or an exact value, more than
//! a double holds.
//!
//! A double implementation compares its own value at the inputs `p_f64`, `rho_f64` with the
//! `_at_f64` cells in ulps, with the tolerances derived in `golden/README.md` ("Tolerances
//! of the consumers"):
//!
//! ```
//! use asep_oracle::golden_data::flow_table;
//! use asep_oracle::Model;
//! let rows = flow_table(Model::RandomSequential, "0.9").unwrap();
//! assert_eq!(rows.len(), 111);
//! for row in &rows {
//!     // my own f64 implementation of J = p rho (1 - rho), at the doubles of the row
//!     let mine = row.p_f64 * row.rho_f64 * (1.0 - row.rho_f64);
//!     let want = row.flow_uncal.at_f64;
//!     // 3 roundings (E = 3), plus 1 ulp: golden/README.md, "Tolerances of the consumers"
//!     assert!((mine - want).abs() <= 4.0 * ulp(want), "rho = {}", row.rho);
//! }
//! # fn ulp(x: f64) -> f64 { if x == 0.0 { 0.0 } else { let a = x.abs(); f64::from_bits(a.to_bits() + 1) - a } }
//! ```

use crate::error::Error;
pub use crate::format::parse_hex_float;
use crate::models::{Model, RingRule};

macro_rules! embed {
    ($path:literal) => {
        ($path, include_str!(concat!("../golden/", $path)))
    };
}

/// Every table of `golden/` (all but `manifest.json`, `README.md` and the examples), as
/// `(path relative to golden/, contents)`, in the manifest's order: the flow tables
/// `flow/<model>_p<p>.csv`, then `extrema.csv`, `ring.csv`, `open.csv`, `open_profile.csv`.
/// The contents are the committed files, byte for byte (checked against freshly computed
/// values by `asep-oracle golden --check golden` and the test suite).
pub const FILES: [(&str, &str); 35] = [
    embed!("flow/random-sequential_p0.1.csv"),
    embed!("flow/random-sequential_p0.25.csv"),
    embed!("flow/random-sequential_p0.5.csv"),
    embed!("flow/random-sequential_p0.75.csv"),
    embed!("flow/random-sequential_p0.9.csv"),
    embed!("flow/random-sequential_p1.csv"),
    embed!("flow/parallel_p0.1.csv"),
    embed!("flow/parallel_p0.25.csv"),
    embed!("flow/parallel_p0.5.csv"),
    embed!("flow/parallel_p0.75.csv"),
    embed!("flow/parallel_p0.9.csv"),
    embed!("flow/parallel_p1.csv"),
    embed!("flow/rule-184_p1.csv"),
    embed!("flow/backward-ordered_p0.1.csv"),
    embed!("flow/backward-ordered_p0.25.csv"),
    embed!("flow/backward-ordered_p0.5.csv"),
    embed!("flow/backward-ordered_p0.75.csv"),
    embed!("flow/backward-ordered_p0.9.csv"),
    embed!("flow/backward-ordered_p1.csv"),
    embed!("flow/forward-ordered_p0.1.csv"),
    embed!("flow/forward-ordered_p0.25.csv"),
    embed!("flow/forward-ordered_p0.5.csv"),
    embed!("flow/forward-ordered_p0.75.csv"),
    embed!("flow/forward-ordered_p0.9.csv"),
    embed!("flow/forward-ordered_p1.csv"),
    embed!("flow/sublattice-parallel_p0.1.csv"),
    embed!("flow/sublattice-parallel_p0.25.csv"),
    embed!("flow/sublattice-parallel_p0.5.csv"),
    embed!("flow/sublattice-parallel_p0.75.csv"),
    embed!("flow/sublattice-parallel_p0.9.csv"),
    embed!("flow/sublattice-parallel_p1.csv"),
    embed!("extrema.csv"),
    embed!("ring.csv"),
    embed!("open.csv"),
    embed!("open_profile.csv"),
];

/// The contents of the embedded table at `path` (relative to `golden/`, e.g.
/// `"ring.csv"` or `"flow/parallel_p0.9.csv"`), `None` when there is no such table.
pub fn file(path: &str) -> Option<&'static str> {
    FILES.iter().find(|(p, _)| *p == path).map(|(_, c)| *c)
}

/// A golden CSV split into its header and cells (borrowed from the text).
#[derive(Clone, Debug, PartialEq)]
pub struct Table<'a> {
    /// The column names of line 1.
    pub header: Vec<&'a str>,
    /// The rows, each with exactly `header.len()` cells.
    pub rows: Vec<Vec<&'a str>>,
}

fn data_error(what: &str, reason: String) -> Error {
    Error::Data {
        reason: format!("{what}: {reason}"),
    }
}

impl<'a> Table<'a> {
    /// Splits `text` under the golden format of `golden/README.md` ("CSV format"): ASCII,
    /// LF line endings with a final newline, a non-empty header line, no quoting (no `"`),
    /// every line with the header's number of cells, no empty cell. `what` names the source
    /// (a path) in errors.
    ///
    /// # Errors
    /// [`Error::Data`] naming the line (1-based, the header is line 1) and what is wrong.
    pub fn parse(what: &str, text: &'a str) -> Result<Table<'a>, Error> {
        if !text.is_ascii() {
            return Err(data_error(what, "not ASCII".into()));
        }
        if text.contains('\r') {
            return Err(data_error(
                what,
                "CR (\\r) in the text: the golden tables have LF line endings".into(),
            ));
        }
        if text.contains('"') {
            return Err(data_error(
                what,
                "a quote (\") in the text: the golden tables have no quoting".into(),
            ));
        }
        let Some(body) = text.strip_suffix('\n') else {
            return Err(data_error(what, "empty, or no final newline".into()));
        };
        let mut lines = body.split('\n');
        let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
        if header.iter().any(|h| h.is_empty()) {
            return Err(data_error(what, "line 1: an empty column name".into()));
        }
        let mut rows = Vec::new();
        for (i, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != header.len() {
                return Err(data_error(
                    what,
                    format!(
                        "line {}: {} cells where the header has {}: {line:?}",
                        i + 2,
                        cells.len(),
                        header.len()
                    ),
                ));
            }
            if let Some(j) = cells.iter().position(|c| c.is_empty()) {
                return Err(data_error(
                    what,
                    format!("line {}: column {} is empty", i + 2, header[j]),
                ));
            }
            rows.push(cells);
        }
        Ok(Table { header, rows })
    }

    /// The index of column `name`.
    ///
    /// # Errors
    /// [`Error::Data`] when there is no such column, naming it.
    pub fn column(&self, name: &str) -> Result<usize, Error> {
        self.header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| data_error("golden table", format!("no column {name:?}")))
    }
}

/// The embedded table at `path`, split by [`Table::parse`].
///
/// # Errors
/// [`Error::Data`] when there is no such table (naming the path and listing what there is).
pub fn table(path: &str) -> Result<Table<'static>, Error> {
    let text = file(path).ok_or_else(|| {
        let known: Vec<&str> = FILES.iter().map(|(p, _)| *p).collect();
        data_error(
            path,
            format!("no such golden table (there are: {})", known.join(", ")),
        )
    })?;
    Table::parse(path, text)
}

/// One value of a flow table: the 40-digit (or exact) decimal and its correctly rounded
/// double at the exact decimal inputs, and the correctly rounded double of the exact value
/// at the input doubles `p_f64`, `rho_f64` (`golden/README.md`, "Columns of the flow
/// tables").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Value<'a> {
    /// The decimal, as printed (`0`, `inf`, `0.125`, or 40 significant digits).
    pub decimal: &'a str,
    /// `<col>_f64`: the double nearest the exact value at the exact decimal inputs.
    pub f64: f64,
    /// `<col>_at_f64`: the double nearest the exact value at `p_f64`, `rho_f64`.
    pub at_f64: f64,
}

/// One row of a flow table `flow/<model>_p<p>.csv` (DESIGN.md section 5).
#[derive(Clone, Debug, PartialEq)]
pub struct FlowRow<'a> {
    /// The update rule.
    pub model: Model,
    /// `p`, the exact decimal input.
    pub p: &'a str,
    /// The double nearest `p`.
    pub p_f64: f64,
    /// `rho`, the exact decimal input.
    pub rho: &'a str,
    /// The double nearest `rho`.
    pub rho_f64: f64,
    /// `rho_ca = rho (2 - rho)`.
    pub rho_ca: Value<'a>,
    /// `J(rho)`.
    pub flow_uncal: Value<'a>,
    /// `J(rho)/rho` (its limit at 0).
    pub velocity_uncal: Value<'a>,
    /// `J(rho_ca)`.
    pub flow_cal: Value<'a>,
    /// `v(rho_ca) (2 - rho)`.
    pub velocity_cal: Value<'a>,
    /// Which columns are exact rationals at the decimal inputs (`all`, `none`, or names
    /// joined by `;`).
    pub exact: &'a str,
}

fn model_named(what: &str, name: &str) -> Result<Model, Error> {
    Model::ALL
        .iter()
        .copied()
        .find(|m| m.cli_name() == name)
        .ok_or_else(|| data_error(what, format!("unknown model {name:?}")))
}

fn rule_named(what: &str, name: &str) -> Result<RingRule, Error> {
    RingRule::ALL
        .iter()
        .copied()
        .find(|m| m.cli_name() == name)
        .ok_or_else(|| data_error(what, format!("unknown rule {name:?}")))
}

/// The cell of `row` in column `name` (the header was checked to hold it).
fn cell<'a>(t: &Table<'a>, row: &[&'a str], name: &str) -> Result<&'a str, Error> {
    Ok(row[t.column(name)?])
}

fn hex<'a>(t: &Table<'a>, row: &[&'a str], name: &str) -> Result<f64, Error> {
    parse_hex_float(name, cell(t, row, name)?)
}

/// The typed rows of a flow table's text (the columns of `golden/README.md`, "Columns of
/// the flow tables", found by name), every hex float validated.
///
/// # Errors
/// [`Error::Data`] for a malformed table, a missing column or an unknown model;
/// [`Error::Parse`] for a hex float cell that is not canonical, naming it.
pub fn parse_flow_rows(text: &str) -> Result<Vec<FlowRow<'_>>, Error> {
    let t = Table::parse("flow table", text)?;
    fn value<'a>(t: &Table<'a>, row: &[&'a str], col: &str) -> Result<Value<'a>, Error> {
        Ok(Value {
            decimal: cell(t, row, col)?,
            f64: hex(t, row, &format!("{col}_f64"))?,
            at_f64: hex(t, row, &format!("{col}_at_f64"))?,
        })
    }
    let mut out = Vec::with_capacity(t.rows.len());
    for row in &t.rows {
        out.push(FlowRow {
            model: model_named("flow table", cell(&t, row, "model")?)?,
            p: cell(&t, row, "p")?,
            p_f64: hex(&t, row, "p_f64")?,
            rho: cell(&t, row, "rho")?,
            rho_f64: hex(&t, row, "rho_f64")?,
            rho_ca: value(&t, row, "rho_ca")?,
            flow_uncal: value(&t, row, "flow_uncal")?,
            velocity_uncal: value(&t, row, "velocity_uncal")?,
            flow_cal: value(&t, row, "flow_cal")?,
            velocity_cal: value(&t, row, "velocity_cal")?,
            exact: cell(&t, row, "exact")?,
        });
    }
    Ok(out)
}

/// The embedded flow table of `model` at `p` (as in its file name: `0.1`, `0.25`, `0.5`,
/// `0.75`, `0.9`, `1`; rule-184: `1` only), 111 rows in increasing `rho`.
///
/// # Errors
/// [`Error::Data`] when there is no such table, naming it and listing the tables.
pub fn flow_table(model: Model, p: &str) -> Result<Vec<FlowRow<'static>>, Error> {
    let path = format!("flow/{}_p{p}.csv", model.cli_name());
    let text = file(&path).ok_or_else(|| {
        let known: Vec<&str> = FILES
            .iter()
            .map(|(p, _)| *p)
            .filter(|p| p.starts_with("flow/"))
            .collect();
        data_error(
            &path,
            format!("no such flow table (there are: {})", known.join(", ")),
        )
    })?;
    parse_flow_rows(text)
}

/// One row of `ring.csv`: the exact finite-ring flow `J(L, N, p)` (DESIGN.md section 2.4).
#[derive(Clone, Debug, PartialEq)]
pub struct RingRow<'a> {
    /// The update rule.
    pub rule: RingRule,
    /// The ring length `L`.
    pub l: u64,
    /// The number of particles `N`.
    pub n: u64,
    /// `p`, the exact decimal input.
    pub p: &'a str,
    /// The exact flow, `numerator/denominator` in lowest terms.
    pub flow_exact: &'a str,
    /// Its 40-digit (or exact) decimal.
    pub flow: &'a str,
    /// The double nearest the exact flow.
    pub flow_f64: f64,
    /// The double nearest `p`.
    pub p_f64: f64,
    /// The double nearest the exact `J(L, N, p_f64)`.
    pub flow_at_f64: f64,
}

fn integer(what: &str, text: &str) -> Result<u64, Error> {
    if text.is_empty() || !text.bytes().all(|b| b.is_ascii_digit()) {
        return Err(Error::Parse {
            what: what.into(),
            input: text.into(),
            reason: "not a decimal integer".into(),
        });
    }
    text.parse().map_err(|e| Error::Parse {
        what: what.into(),
        input: text.into(),
        reason: format!("{e}"),
    })
}

/// The typed rows of a `ring.csv` text, every hex float validated.
///
/// # Errors
/// As [`parse_flow_rows`].
pub fn parse_ring_rows(text: &str) -> Result<Vec<RingRow<'_>>, Error> {
    let t = Table::parse("ring table", text)?;
    let mut out = Vec::with_capacity(t.rows.len());
    for row in &t.rows {
        out.push(RingRow {
            rule: rule_named("ring table", cell(&t, row, "model")?)?,
            l: integer("L", cell(&t, row, "L")?)?,
            n: integer("N", cell(&t, row, "N")?)?,
            p: cell(&t, row, "p")?,
            flow_exact: cell(&t, row, "flow_exact")?,
            flow: cell(&t, row, "flow")?,
            flow_f64: hex(&t, row, "flow_f64")?,
            p_f64: hex(&t, row, "p_f64")?,
            flow_at_f64: hex(&t, row, "flow_at_f64")?,
        });
    }
    Ok(out)
}

/// The embedded `ring.csv`: exact finite-ring flows of every rule with finite-ring theory
/// (`golden/README.md`, "Files").
///
/// # Errors
/// Never for the embedded table (it is tested); the `Result` is [`parse_ring_rows`]'s.
pub fn ring_table() -> Result<Vec<RingRow<'static>>, Error> {
    parse_ring_rows(file("ring.csv").unwrap_or(""))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_embedded_table_parses_under_the_stated_format() {
        let mut rows = 0;
        for (path, text) in FILES {
            let t = table(path).unwrap();
            assert!(!t.rows.is_empty(), "{path}");
            rows += t.rows.len();
            // every _f64 cell of every table is a canonical hex float
            for (j, name) in t.header.iter().enumerate() {
                if name.ends_with("_f64") {
                    for row in &t.rows {
                        parse_hex_float(name, row[j]).unwrap();
                    }
                }
            }
            assert!(text.len() > 100, "{path}");
        }
        // 31 flow tables of 111 rows, 93 extrema, 618 ring, 720 open and 927 profile rows
        // (golden/manifest.json's row counts).
        assert_eq!(FILES.len(), 35);
        assert_eq!(rows, 31 * 111 + 93 + 618 + 720 + 927);
    }

    #[test]
    fn flow_rows_are_typed_and_self_consistent() {
        let mut n = 0;
        for (path, text) in FILES.iter().filter(|(p, _)| p.starts_with("flow/")) {
            let rows = parse_flow_rows(text).unwrap();
            assert_eq!(rows.len(), 111, "{path}");
            for r in &rows {
                assert!(path.starts_with(&format!("flow/{}_p{}.csv", r.model.cli_name(), r.p)));
                // the same p on every row, its double included
                assert_eq!(r.p, rows[0].p);
                assert_eq!(r.p_f64, rows[0].p_f64);
                assert!((0.0..=1.0).contains(&r.rho_f64), "{path} {}", r.rho);
                // where p and rho are dyadic (exactly doubles), the value at the doubles is
                // the value at the decimals, in every column
                if ["0.25", "0.5", "0.75", "1"].contains(&r.p)
                    && ["0", "0.25", "0.5", "0.75", "1"].contains(&r.rho)
                {
                    for v in [
                        r.rho_ca,
                        r.flow_uncal,
                        r.velocity_uncal,
                        r.flow_cal,
                        r.velocity_cal,
                    ] {
                        assert_eq!(v.f64, v.at_f64, "{path} {}", r.rho);
                        n += 1;
                    }
                }
            }
        }
        // 5 dyadic rho on 4 dyadic-p tables of each of the five p-dependent models and the
        // one rule-184 table (p = 1): 21 tables, 5 columns
        assert_eq!(n, 21 * 5 * 5);
        let p9 = flow_table(Model::Parallel, "0.9").unwrap();
        // parallel, p = 0.9, rho = 0: J = 0 and v(0) = p (golden/flow/parallel_p0.9.csv, line 2)
        assert_eq!(p9[0].rho, "0");
        assert_eq!(p9[0].flow_uncal.at_f64, 0.0);
        assert_eq!(p9[0].velocity_uncal.at_f64, 0.9);
        assert!(flow_table(Model::Rule184, "0.5").is_err());
    }

    #[test]
    fn ring_rows_are_typed() {
        let rows = ring_table().unwrap();
        assert_eq!(rows.len(), 618);
        // random-sequential, L = 4, N = 1, p = 0.1: J = p N (L-N) / (L (L-1)) = 1/40
        // (DESIGN.md 2.4, by hand), golden/ring.csv line 2.
        let r = &rows[0];
        assert_eq!(
            (r.rule, r.l, r.n, r.p),
            (RingRule::RandomSequential, 4, 1, "0.1")
        );
        assert_eq!(r.flow_exact, "1/40");
        assert_eq!(r.flow_f64, 1.0 / 40.0);
        assert_eq!(r.p_f64, 0.1);
    }

    #[test]
    fn malformed_tables_are_rejected_naming_the_line() {
        let ok = "a,b_f64\nx,0x1p+0\n";
        assert!(Table::parse("t", ok).is_ok());
        for (bad, says) in [
            ("a,b_f64\r\nx,0x1p+0\r\n", "CR"),
            ("a,b\nx,\"y\"\n", "quote"),
            ("a,b\nx,y", "final newline"),
            ("a,b\nx\n", "line 2: 1 cells"),
            ("a,b\nx,\n", "line 2: column b is empty"),
            ("a,,b\nx,y,z\n", "line 1"),
            ("a,b\nx,\u{e9}\n", "not ASCII"),
            ("", "empty"),
        ] {
            let e = Table::parse("t.csv", bad).unwrap_err().to_string();
            assert!(e.contains(says) && e.contains("t.csv"), "{bad:?}: {e}");
        }
        let e = parse_ring_rows("model,L\nparallel,4\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no column \"N\""), "{e}");
        let text =
            file("ring.csv")
                .unwrap()
                .replacen("0x1.999999999999ap-6", "0x1.999999999999Ap-6", 1);
        let e = parse_ring_rows(&text).unwrap_err().to_string();
        assert!(e.contains("0x1.999999999999Ap-6"), "{e}");
        let e = parse_ring_rows(&file("ring.csv").unwrap().replacen(
            "random-sequential",
            "bogus",
            1,
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("bogus"), "{e}");
        // Sizes are plain decimal integers: a sign, which Rust's parse would take, is not.
        for bad in ["random-sequential,+4,1,", "random-sequential,4,1e0,"] {
            let text = file("ring.csv")
                .unwrap()
                .replacen("random-sequential,4,1,", bad, 1);
            let e = parse_ring_rows(&text).unwrap_err().to_string();
            assert!(e.contains("not a decimal integer"), "{bad}: {e}");
        }
        assert!(table("flow/nope.csv")
            .unwrap_err()
            .to_string()
            .contains("flow/nope.csv"));
    }
}
