//! Replica data read from CSV (the `certify` CLI's input), in the units people have:
//! raw counts (`hops`, `steps`), flows (`flow`) or velocities (`velocity`), issue 11
//! section 4.
//!
//! Every reader goes through the same guard: a line longer than [`MAX_LINE_BYTES`] or
//! a file longer than [`MAX_INPUT_BYTES`] is an error (so `--input /dev/zero` fails at
//! once, without growing memory), and so is a blank line (never silently skipped). A
//! header naming a column twice is an error, and a number that underflows (`1e-400`,
//! read as 0) or is subnormal is an error naming its line.

use crate::error::Error;
use std::io::Read;

/// The longest line (bytes, newline excluded) a CSV reader accepts.
pub const MAX_LINE_BYTES: usize = 1 << 16;
/// The most bytes a CSV reader reads from one input (1 GiB; a replica file is about 50
/// bytes per replica, a hop series about 3 to 10 bytes per step).
pub const MAX_INPUT_BYTES: u64 = 1 << 30;
/// The most replica rows [`read_replicas`] and [`read_replica_flows`] accept.
pub const MAX_REPLICA_ROWS: usize = 10_000_000;
/// Relative tolerance within which the columns of a row that are not used (`flow` or
/// `velocity` beside `hops,steps`; `velocity` beside `flow`) must agree with the one that
/// is. Reason: a simulator printing `hops / (L T)` or `v = J L / N` with round-trip
/// precision differs from the exact ratio by rounding only (a few ulps, ~1e-15); a value
/// printed with too few digits, or a different quantity, differs by far more.
pub const AGREEMENT_TOLERANCE: f64 = 1e-12;

/// The limits of the input guard (the constants above; smaller in unit tests).
#[derive(Clone, Copy, Debug)]
pub(super) struct Limits {
    pub(super) line_bytes: usize,
    pub(super) input_bytes: u64,
}

pub(super) const LIMITS: Limits = Limits {
    line_bytes: MAX_LINE_BYTES,
    input_bytes: MAX_INPUT_BYTES,
};

/// A reader that enforces [`Limits`] and refuses blank lines, numbering lines from 1.
pub(super) struct Guard<R> {
    inner: R,
    limits: Limits,
    line: u64,
    line_len: usize,
    only_cr: bool,
    total: u64,
}

impl<R: Read> Guard<R> {
    pub(super) fn new(inner: R, limits: Limits) -> Guard<R> {
        Guard {
            inner,
            limits,
            line: 1,
            line_len: 0,
            only_cr: true,
            total: 0,
        }
    }
}

impl<R: Read> Read for Guard<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        let bad = |m: String| std::io::Error::new(std::io::ErrorKind::InvalidData, m);
        self.total += n as u64;
        if self.total > self.limits.input_bytes {
            return Err(bad(format!(
                "the input is longer than {} bytes (the reader's cap); is it the right file?",
                self.limits.input_bytes
            )));
        }
        for &b in &buf[..n] {
            if b == b'\n' {
                if self.only_cr {
                    return Err(bad(format!(
                        "line {} is blank (blank lines are not skipped: remove them)",
                        self.line
                    )));
                }
                self.line += 1;
                self.line_len = 0;
                self.only_cr = true;
            } else {
                self.line_len += 1;
                self.only_cr &= b == b'\r';
                if self.line_len > self.limits.line_bytes {
                    return Err(bad(format!(
                        "line {} is longer than {} bytes (the reader's cap); is it a CSV file?",
                        self.line, self.limits.line_bytes
                    )));
                }
            }
        }
        Ok(n)
    }
}

/// The header of a guarded CSV reader, checked: not empty, no name twice.
pub(super) fn checked_header<R: Read>(
    r: &mut csv::Reader<Guard<R>>,
    expected: &str,
) -> Result<Vec<String>, Error> {
    let bad = |reason: String| Error::Data { reason };
    let header: Vec<String> = r
        .headers()
        .map_err(|e| bad(format!("cannot read the CSV header: {e}")))?
        .iter()
        .map(str::to_string)
        .collect();
    // (`all` is also true of a header with no column at all.)
    if header.iter().all(|h| h.is_empty()) {
        return Err(bad(format!(
            "the file is empty (expected a header with {expected})"
        )));
    }
    for (i, h) in header.iter().enumerate() {
        if !h.is_empty() && header[..i].contains(h) {
            return Err(bad(format!(
                "line 1: the column `{h}` appears twice in the header ({})",
                header.join(",")
            )));
        }
    }
    Ok(header)
}

/// A guarded, trimming CSV reader.
pub(super) fn csv_reader<R: Read>(reader: R, limits: Limits) -> csv::Reader<Guard<R>> {
    csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(Guard::new(reader, limits))
}

/// Parses a finite decimal cell, refusing values that underflow to 0 or are subnormal.
pub(super) fn parse_real(cell: &str, what: &str, line: u64) -> Result<f64, Error> {
    let bad = |reason: String| Error::Data { reason };
    let v: f64 = cell
        .parse()
        .map_err(|_| bad(format!("line {line}: {what} {cell:?} is not a number")))?;
    if !v.is_finite() {
        return Err(bad(format!("line {line}: {what} {cell:?} is not finite")));
    }
    let mantissa = cell.split(['e', 'E']).next().unwrap_or("");
    if v == 0.0 && mantissa.bytes().any(|b| (b'1'..=b'9').contains(&b)) {
        return Err(bad(format!(
            "line {line}: {what} {cell:?} underflows to 0 in f64 (is it in the right units?)"
        )));
    }
    if v != 0.0 && !v.is_normal() {
        return Err(bad(format!(
            "line {line}: {what} {cell:?} is below the smallest normal f64 (2.2e-308): precision is lost (is it in the right units?)"
        )));
    }
    Ok(v)
}

/// Parses a non-negative integer cell: digits, or a decimal whose value is an integer
/// below `2^53` (as `np.savetxt` writes `1.200000000000000000e+01`).
pub(super) fn parse_count(cell: &str, what: &str, line: u64) -> Result<u64, Error> {
    if let Ok(k) = cell.parse::<u64>() {
        return Ok(k);
    }
    let bad = || Error::Data {
        reason: format!("line {line}: {what} {cell:?} is not a non-negative integer"),
    };
    let v: f64 = cell.parse().map_err(|_| bad())?;
    if v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v < 9_007_199_254_740_992.0 {
        Ok(v as u64)
    } else {
        Err(bad())
    }
}

/// The `f64` nearest to `hops / (l steps)` (rounded once).
///
/// # Errors
/// [`Error::Data`] when `l steps` overflows 128 bits (not a real run).
pub fn exact_flow_of_counts(hops: u64, l: u64, steps: u64) -> Result<f64, Error> {
    let cells = u128::from(l) * u128::from(steps);
    const EXACT: u128 = 1 << 53;
    if u128::from(hops) <= EXACT && cells <= EXACT {
        // Both operands exact in f64: IEEE division rounds the quotient once.
        return Ok(hops as f64 / cells as f64);
    }
    #[cfg(feature = "mpfr")]
    {
        let q = rug::Rational::from((rug::Integer::from(hops), rug::Integer::from(cells)));
        Ok(crate::scalar::nearest_f64(&q))
    }
    #[cfg(not(feature = "mpfr"))]
    {
        Err(Error::Data {
            reason: format!(
                "hops = {hops} over L T = {cells}: beyond 2^53, an exact ratio needs the `mpfr` feature"
            ),
        })
    }
}

/// Reads replica flows from CSV: a header row with a `flow` column (other columns are
/// ignored), then one row per independent replica. For raw counts and velocities, and
/// the checks between columns, see [`read_replicas`].
///
/// # Errors
/// [`Error::Data`] naming the problem and its line: unreadable CSV, no header, no `flow`
/// column, a column named twice, no rows, a blank line, a line or file beyond the caps
/// ([`MAX_LINE_BYTES`], [`MAX_INPUT_BYTES`], [`MAX_REPLICA_ROWS`]), a cell that is not a
/// finite decimal number or underflows.
pub fn read_replica_flows<R: Read>(reader: R) -> Result<Vec<f64>, Error> {
    read_flows_with(reader, LIMITS)
}

fn read_flows_with<R: Read>(reader: R, limits: Limits) -> Result<Vec<f64>, Error> {
    let mut r = csv_reader(reader, limits);
    let bad = |reason: String| Error::Data { reason };
    let header = checked_header(&mut r, "a `flow` column")?;
    let col = header.iter().position(|h| h == "flow").ok_or_else(|| {
        bad(format!(
            "no `flow` column in the header ({})",
            header.join(",")
        ))
    })?;
    let mut flows = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| bad(record_reason(&e)))?;
        let line = rec.position().map_or(0, |p| p.line());
        if flows.len() == MAX_REPLICA_ROWS {
            return Err(bad(format!(
                "line {line}: more than {MAX_REPLICA_ROWS} replica rows (the reader's cap)"
            )));
        }
        let cell = rec
            .get(col)
            .ok_or_else(|| bad(format!("line {line}: no `flow` cell")))?;
        flows.push(parse_real(cell, "flow", line)?);
    }
    if flows.is_empty() {
        return Err(bad("no replica rows after the header".into()));
    }
    Ok(flows)
}

/// A csv record error, with its line where csv knows it. (csv prints an i/o error, the
/// guard's among them, as that error's own message, and gives it no position.)
pub(super) fn record_reason(e: &csv::Error) -> String {
    match e.position() {
        Some(p) => format!("line {}: {e}", p.line()),
        None => e.to_string(),
    }
}

/// Which column a replica's flow was taken from ([`read_replicas`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum FlowSource {
    /// `hops / (L T)` from the `hops` column and the `steps` column (or the given steps),
    /// rounded once to the nearest `f64`: the exact flow of the counts.
    Counts,
    /// The `flow` column.
    Flow,
    /// The `velocity` column, `J = v N / L`.
    Velocity,
}

/// Replica rows read by [`read_replicas`].
#[derive(Clone, Debug, PartialEq)]
pub struct ReplicaRows {
    /// One flow per replica, in file order.
    pub flows: Vec<f64>,
    /// Where the flows came from.
    pub source: FlowSource,
    /// The counted steps `T`, when every row has the same (the `steps` column, or the
    /// given steps).
    pub steps: Option<u64>,
    /// What the reader did that the certificate should say.
    pub notes: Vec<String>,
}

/// Reads replicas of a ring of `l` cells and `n` particles from CSV, in the units a
/// simulator has (issue 11 section 4). Recognised columns (others are ignored):
/// - `hops` and `steps` (non-negative integers, `steps >= 1`): the exact flow
///   `hops / (L T)`, rounded once; `steps` may instead be given (`steps`, the CLI's
///   `--steps`), and must then agree with a `steps` column where both are present;
/// - `flow`: `J = hops / (L T)`;
/// - `velocity`: the mean speed `v = J L / N`, so `J = v N / L`.
///
/// Precedence: `hops` (with steps) over `flow` over `velocity`. The columns present but
/// not used must agree with the used one within [`AGREEMENT_TOLERANCE`] relative, row by
/// row. A `steps` column alone (beside `flow` or `velocity`) still tells the counted
/// steps. The physical range is checked by [`certify_checkpoints`](super::certify_checkpoints)
/// (within [`RANGE_TOLERANCE`](super::RANGE_TOLERANCE)).
///
/// # Errors
/// [`Error::Data`] naming the line and the cell as written: everything
/// [`read_replica_flows`] refuses, none of the columns above, `hops` without steps and
/// no other column, a count that is not a non-negative integer, `steps = 0`, columns
/// that disagree, a `steps` column different from the given steps.
pub fn read_replicas<R: Read>(
    reader: R,
    l: u64,
    n: u64,
    steps: Option<u64>,
) -> Result<ReplicaRows, Error> {
    read_replicas_with(reader, l, n, steps, LIMITS)
}

fn read_replicas_with<R: Read>(
    reader: R,
    l: u64,
    n: u64,
    given_steps: Option<u64>,
    limits: Limits,
) -> Result<ReplicaRows, Error> {
    let bad = |reason: String| Error::Data { reason };
    if l == 0 || n == 0 {
        return Err(bad(format!(
            "L = {l}, N = {n}: velocities and counts need L >= 1 and N >= 1"
        )));
    }
    if given_steps == Some(0) {
        return Err(Error::out_of_range("steps", 0, "[1, inf)"));
    }
    let mut r = csv_reader(reader, limits);
    let header = checked_header(&mut r, "a `hops` and `steps`, `flow` or `velocity` column")?;
    let find = |name: &str| header.iter().position(|h| h == name);
    let (hops_col, steps_col, flow_col, vel_col) =
        (find("hops"), find("steps"), find("flow"), find("velocity"));
    let counts = hops_col.is_some() && (steps_col.is_some() || given_steps.is_some());
    let source = if counts {
        FlowSource::Counts
    } else if flow_col.is_some() {
        FlowSource::Flow
    } else if vel_col.is_some() {
        FlowSource::Velocity
    } else if hops_col.is_some() {
        return Err(bad(
            "a `hops` column needs the counted steps: a `steps` column or --steps".into(),
        ));
    } else {
        return Err(bad(format!(
            "no `hops,steps`, `flow` or `velocity` column in the header ({})",
            header.join(",")
        )));
    };
    let mut notes = Vec::new();
    if hops_col.is_some() && !counts {
        notes.push("the `hops` column was not used: no `steps` column and no --steps".to_string());
    }
    if source == FlowSource::Velocity {
        notes.push(format!(
            "flows from the `velocity` column: J = v N / L = v {n} / {l}"
        ));
    }
    let (lf, nf) = (l as f64, n as f64);
    let mut flows = Vec::new();
    let mut common_steps: Option<Option<u64>> = None;
    for rec in r.records() {
        let rec = rec.map_err(|e| bad(record_reason(&e)))?;
        let line = rec.position().map_or(0, |p| p.line());
        if flows.len() == MAX_REPLICA_ROWS {
            return Err(bad(format!(
                "line {line}: more than {MAX_REPLICA_ROWS} replica rows (the reader's cap)"
            )));
        }
        let cell = |col: usize, name: &str| {
            rec.get(col)
                .ok_or_else(|| bad(format!("line {line}: no `{name}` cell")))
        };
        let row_steps = match steps_col {
            Some(c) => {
                let text = cell(c, "steps")?;
                let t = parse_count(text, "steps", line)?;
                if t == 0 {
                    return Err(bad(format!(
                        "line {line}: steps {text:?}: at least one counted step is needed"
                    )));
                }
                if let Some(g) = given_steps {
                    if g != t {
                        return Err(bad(format!(
                            "line {line}: steps {text:?} differs from the given steps {g}"
                        )));
                    }
                }
                Some(t)
            }
            None => given_steps,
        };
        common_steps = match common_steps {
            None => Some(row_steps),
            Some(s) if s == row_steps => Some(s),
            Some(_) => Some(None),
        };
        // Both present is exactly `counts` (`row_steps` is the column's or the given).
        let from_counts = match (hops_col, row_steps) {
            (Some(c), Some(t)) => {
                let text = cell(c, "hops")?;
                let h = parse_count(text, "hops", line)?;
                Some((
                    exact_flow_of_counts(h, l, t)?,
                    format!("hops/(L T) = {text}/({l} {t})"),
                ))
            }
            _ => None,
        };
        let flow = match flow_col {
            Some(c) => {
                let text = cell(c, "flow")?;
                Some((parse_real(text, "flow", line)?, format!("flow {text}")))
            }
            None => None,
        };
        let velocity = match vel_col {
            Some(c) => {
                let text = cell(c, "velocity")?;
                let v = parse_real(text, "velocity", line)?;
                Some((v * nf / lf, format!("velocity {text} (J = v N / L)")))
            }
            None => None,
        };
        let mut present = [from_counts, flow, velocity].into_iter().flatten();
        let (used, used_text) = present.next().expect("the source column is present");
        for (other, other_text) in present {
            let scale = used.abs().max(other.abs());
            if (other - used).abs() > AGREEMENT_TOLERANCE * scale {
                return Err(bad(format!(
                    "line {line}: {other_text} = {other:e} disagrees with {used_text} = {used:e} (relative {:.1e}, tolerance {AGREEMENT_TOLERANCE:e})",
                    (other - used).abs() / scale
                )));
            }
        }
        flows.push(used);
    }
    if flows.is_empty() {
        return Err(bad("no replica rows after the header".into()));
    }
    Ok(ReplicaRows {
        flows,
        source,
        steps: common_steps.flatten(),
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_reader_takes_the_flow_column_and_names_bad_cells() {
        let ok = "replica,seed,steps,hops,flow\n0,1,10,30,0.3\n1,2,10,31, 0.31\n";
        assert_eq!(read_replica_flows(ok.as_bytes()).unwrap(), vec![0.3, 0.31]);
        let cases = [
            ("", "empty"),
            (",\n0.3,0.4\n", "the file is empty"),
            ("flow\n", "no replica rows"),
            ("hops\n3\n", "no `flow` column"),
            ("flow\n0.3\nabc\n", "line 3: flow \"abc\" is not a number"),
            ("flow\n0.3\nNaN\n", "line 3: flow \"NaN\" is not finite"),
            ("flow\n0.3\ninf\n", "not finite"),
            ("a,flow\n1\n", "line 2"),
            ("flow\n0.3\n\n0.3\n", "line 3 is blank"),
            ("flow\r\n0.3\r\n\r\n0.3\r\n", "line 3 is blank"),
            ("\nflow\n0.3\n", "line 1 is blank"),
            (
                "flow\n0.3\n1e-400\n",
                "line 3: flow \"1e-400\" underflows to 0",
            ),
            (
                "flow\n0.3\n1e-310\n",
                "line 3: flow \"1e-310\" is below the smallest normal",
            ),
            (
                "flow,flow\n0.3,0.4\n",
                "line 1: the column `flow` appears twice",
            ),
        ];
        for (text, needle) in cases {
            let err = read_replica_flows(text.as_bytes()).unwrap_err().to_string();
            assert!(err.contains(needle), "{text:?}: {err}");
        }
        // Zero written as zero is a value, not an underflow.
        assert_eq!(
            read_replica_flows("flow\n0\n0.0e-400\n".as_bytes()).unwrap(),
            vec![0.0, 0.0]
        );
    }

    #[test]
    fn the_guard_caps_lines_and_files() {
        let small = Limits {
            line_bytes: 16,
            input_bytes: 64,
        };
        let long = format!("flow\n{}\n", "1".repeat(17));
        let err = read_flows_with(long.as_bytes(), small)
            .unwrap_err()
            .to_string();
        assert!(err.contains("line 2 is longer than 16 bytes"), "{err}");
        let big = format!("flow\n{}", "0.3\n".repeat(20));
        let err = read_flows_with(big.as_bytes(), small)
            .unwrap_err()
            .to_string();
        assert!(err.contains("longer than 64 bytes"), "{err}");
        // An endless stream without newlines stops at the line cap (the real cap).
        let err = read_replica_flows(std::io::repeat(0))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(&format!("longer than {MAX_LINE_BYTES} bytes")),
            "{err}"
        );
        let err = read_replicas(std::io::repeat(b'1'), 10, 3, None)
            .unwrap_err()
            .to_string();
        assert!(err.contains("line 1 is longer"), "{err}");
    }

    #[test]
    fn counts_flows_and_velocities_with_precedence_and_agreement() {
        // L = 10, N = 4: hops 30 over T = 10 steps is J = 0.3, v = J L / N = 0.75.
        let rows = read_replicas("hops,steps\n30,10\n31,10\n".as_bytes(), 10, 4, None).unwrap();
        assert_eq!(rows.flows, vec![0.3, 0.31]);
        assert_eq!((rows.source, rows.steps), (FlowSource::Counts, Some(10)));
        // hops with --steps.
        let rows = read_replicas("hops\n30\n".as_bytes(), 10, 4, Some(10)).unwrap();
        assert_eq!(rows.flows, vec![0.3]);
        // Velocity alone: J = v N / L.
        let rows = read_replicas("velocity\n0.75\n".as_bytes(), 10, 4, None).unwrap();
        assert_eq!(rows.source, FlowSource::Velocity);
        assert!((rows.flows[0] - 0.3).abs() < 1e-16);
        assert_eq!(rows.steps, None);
        // All three, agreeing: the counts are used (exact 1/3 from 10/(10 3)).
        let text = "hops,steps,flow,velocity\n10,3,0.3333333333333333,0.8333333333333333\n";
        let rows = read_replicas(text.as_bytes(), 10, 4, None).unwrap();
        assert_eq!(rows.flows, vec![1.0 / 3.0]);
        // Different step counts: no common T.
        let rows = read_replicas("steps,flow\n10,0.3\n20,0.3\n".as_bytes(), 10, 4, None).unwrap();
        assert_eq!((rows.source, rows.steps), (FlowSource::Flow, None));
        // np.savetxt's float counts are read when they are integers.
        let rows = read_replicas(
            "hops,steps\n3.000000000000000000e+01,1e1\n".as_bytes(),
            10,
            4,
            None,
        )
        .unwrap();
        assert_eq!(rows.flows, vec![0.3]);
        let cases = [
            (
                "hops,steps,flow\n30,10,0.3\n31,10,0.3\n",
                None,
                "line 3: flow 0.3 = 3e-1 disagrees with hops/(L T) = 31/(10 10)",
            ),
            (
                "flow,velocity\n0.3,0.76\n",
                None,
                "line 2: velocity 0.76 (J = v N / L) = 3.04e-1 disagrees with flow 0.3",
            ),
            // Six printed digits of 1/3 are not the exact flow of the counts.
            ("hops,steps,flow\n10,3,0.333333\n", None, "disagrees"),
            ("hops\n30\n", None, "needs the counted steps"),
            (
                "hops,steps\n30,0\n",
                None,
                "line 2: steps \"0\": at least one",
            ),
            (
                "hops,steps\n-3,10\n",
                None,
                "line 2: hops \"-3\" is not a non-negative integer",
            ),
            (
                "hops,steps\n3.5,10\n",
                None,
                "hops \"3.5\" is not a non-negative integer",
            ),
            (
                "hops,steps\n30,10\n",
                Some(20),
                "line 2: steps \"10\" differs from the given steps 20",
            ),
            (
                "replica,seed\n1,2\n",
                None,
                "no `hops,steps`, `flow` or `velocity` column",
            ),
            (
                "hops,hops,steps\n1,2,3\n",
                None,
                "the column `hops` appears twice",
            ),
            (
                "velocity\n1e-400\n",
                None,
                "line 2: velocity \"1e-400\" underflows",
            ),
            ("hops,steps\n30,10\n\n", None, "line 3 is blank"),
        ];
        for (text, steps, needle) in cases {
            let err = read_replicas(text.as_bytes(), 10, 4, steps)
                .unwrap_err()
                .to_string();
            assert!(err.contains(needle), "{text:?}: {err}");
        }
        // A note when hops cannot be used.
        let rows = read_replicas("hops,flow\n30,0.3\n".as_bytes(), 10, 4, None).unwrap();
        assert_eq!(rows.source, FlowSource::Flow);
        assert!(rows.notes[0].contains("`hops` column was not used"));
    }

    #[test]
    fn the_flow_of_counts_is_rounded_once() {
        // 1/3 correctly rounded; beyond 2^53 the exact path (mpfr) agrees with f64
        // division of values that are exact.
        assert_eq!(exact_flow_of_counts(1, 3, 1).unwrap(), 1.0 / 3.0);
        if cfg!(not(feature = "mpfr")) {
            assert!(exact_flow_of_counts(1 << 60, 1 << 10, 1 << 52).is_err());
            return;
        }
        let big = (1u64 << 60) + 1;
        let got = exact_flow_of_counts(big, 1 << 10, 1 << 52).unwrap();
        // (2^60 + 1) / 2^62 = 0.25 + 2^-62, nearest f64 is 0.25 (the 2^-62 is below half
        // an ulp of 0.25, 2^-55).
        assert_eq!(got, 0.25);
    }

    #[test]
    fn the_guard_takes_lines_and_files_up_to_their_caps() {
        // The caps are the longest line and the largest input that are accepted: a line
        // of exactly `line_bytes` bytes and an input of exactly `input_bytes` bytes are
        // read, one byte more is refused (the_guard_caps_lines_and_files checks beyond).
        let small = Limits {
            line_bytes: 16,
            input_bytes: 64,
        };
        let line = "0.30000000000000"; // 16 bytes
        assert_eq!(line.len(), 16);
        let text = format!("flow\n{line}\n");
        assert_eq!(read_flows_with(text.as_bytes(), small).unwrap(), vec![0.3]);
        let text = format!("flow\n{line}0\n");
        let err = read_flows_with(text.as_bytes(), small)
            .unwrap_err()
            .to_string();
        assert!(err.contains("line 2 is longer than 16 bytes"), "{err}");
        // 5 + 13 * 4 + 7 = 64 bytes.
        let text = format!("flow\n{}0.1234\n", "0.3\n".repeat(13));
        assert_eq!(text.len(), 64);
        assert_eq!(read_flows_with(text.as_bytes(), small).unwrap().len(), 14);
        let text = format!("flow\n{}0.12345\n", "0.3\n".repeat(13));
        let err = read_flows_with(text.as_bytes(), small)
            .unwrap_err()
            .to_string();
        assert!(err.contains("longer than 64 bytes"), "{err}");
    }

    #[test]
    fn a_count_written_as_a_float_is_read_only_below_two_to_the_53() {
        // np.savetxt writes counts as floats. Below 2^53 every integer is an f64, so the
        // value read is the count written; from 2^53 on it need not be: 2^53 + 1 written
        // as "9007199254740993.0" reads as the f64 2^53 (round to even), a silently wrong
        // count, so it is refused. (2^53 = 9007199254740992, by hand.)
        let rows = read_replicas(
            "hops,steps\n9007199254740991.0,9007199254740991\n".as_bytes(),
            1,
            1,
            None,
        )
        .unwrap();
        assert_eq!(rows.flows, vec![1.0]);
        for hops in [
            "9007199254740993.0",
            "9007199254740992.0",
            "9.007199254740992e15",
        ] {
            let text = format!("hops,steps\n{hops},9007199254740991\n");
            let err = read_replicas(text.as_bytes(), 1, 1, None)
                .unwrap_err()
                .to_string();
            assert!(
                err.contains(&format!(
                    "line 2: hops {hops:?} is not a non-negative integer"
                )),
                "{hops}: {err}"
            );
        }
        // Written as digits, a count is read exactly at any size up to u64::MAX.
        assert_eq!(
            parse_count("9007199254740993", "hops", 2).unwrap(),
            9_007_199_254_740_993
        );
    }

    #[test]
    fn the_flow_of_counts_is_the_nearest_f64_when_l_t_is_beyond_two_to_the_53() {
        // hops = 2^53 - 1 (an f64) over L T = 2 (2^53 + 1) = 2^54 + 2 (not an f64: it
        // rounds to 2^54). Exact nearest f64 of the ratio: 0.5 - 2^-53 (Python
        // fractions: float(Fraction(2**53 - 1, 2**54 + 2)), correctly rounded); dividing
        // the rounded operands would give 0.5 - 2^-54, one ulp off.
        let got = exact_flow_of_counts((1 << 53) - 1, 2, (1 << 53) + 1);
        if cfg!(not(feature = "mpfr")) {
            assert!(got.is_err());
            return;
        }
        assert_eq!(got.unwrap(), 0.5 - 2f64.powi(-53));
        // The other side: hops = 2^53 + 1 (not an f64: it rounds to 2^53) over
        // L T = 3 2^50 (L = 3072, T = 2^40), a flow of 8/3 (a multi-hop rule). Exact
        // nearest: 0x1.5555555555556p+1, bits 0x4005555555555556 (Python fractions, as
        // above); 2^53 / (3 2^50) would give the f64 below it.
        let got = exact_flow_of_counts((1 << 53) + 1, 3 << 10, 1 << 40).unwrap();
        assert_eq!(got.to_bits(), 0x4005_5555_5555_5556);
    }

    #[test]
    fn an_empty_ring_or_ring_without_particles_is_refused() {
        // J = v N / L and hops / (L T) need L >= 1 and N >= 1 (a velocity is per
        // particle): refused naming both, before the file is read.
        for (l, n) in [(0, 4), (10, 0), (0, 0)] {
            let err = read_replicas("flow\n0.3\n".as_bytes(), l, n, None)
                .unwrap_err()
                .to_string();
            assert!(err.contains(&format!("L = {l}, N = {n}")), "{err}");
        }
        let err = read_replicas("flow\n0.3\n".as_bytes(), 10, 4, Some(0))
            .unwrap_err()
            .to_string();
        assert!(err.contains("steps = 0"), "{err}");
    }

    #[test]
    fn the_notes_say_what_the_reader_did_and_nothing_else() {
        // Counts and flows used as given: no note. Velocities: the conversion, with the
        // ring's N and L. An unused `hops` column: said so.
        for text in ["hops,steps\n30,10\n", "flow\n0.3\n", "steps,flow\n10,0.3\n"] {
            let rows = read_replicas(text.as_bytes(), 10, 4, None).unwrap();
            assert!(rows.notes.is_empty(), "{text:?}: {:?}", rows.notes);
        }
        let rows = read_replicas("velocity\n0.75\n".as_bytes(), 10, 4, None).unwrap();
        assert_eq!(
            rows.notes,
            vec!["flows from the `velocity` column: J = v N / L = v 4 / 10".to_string()]
        );
        let rows = read_replicas("hops,velocity\n30,0.75\n".as_bytes(), 10, 4, None).unwrap();
        assert_eq!(rows.notes.len(), 2, "{:?}", rows.notes);
        assert!(rows.notes[0].contains("`hops` column was not used"));
    }

    #[test]
    fn agreement_between_columns_is_relative_to_the_flow() {
        // AGREEMENT_TOLERANCE (1e-12) is relative: beside the counts 1 / (10 100) = 1e-3,
        // a flow printed to 8 digits, 0.0010000001 (1e-7 relative off, 1e-10 absolute),
        // disagrees; the round-trip print 0.001 agrees.
        let rows = read_replicas("hops,steps,flow\n1,100,0.001\n".as_bytes(), 10, 4, None).unwrap();
        assert_eq!(rows.flows, vec![1e-3]);
        let err = read_replicas(
            "hops,steps,flow\n1,100,0.0010000001\n".as_bytes(),
            10,
            4,
            None,
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains(
                "line 2: flow 0.0010000001 = 1.0000001e-3 disagrees with hops/(L T) = 1/(10 100)"
            ),
            "{err}"
        );
    }

    proptest::proptest! {
        /// Arbitrary bytes never panic the readers: a value list or a typed error.
        #[test]
        fn csv_reader_never_panics(bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..200)) {
            let _ = read_replica_flows(&bytes[..]);
            let _ = read_replicas(&bytes[..], 10, 3, Some(7));
        }

        /// Any list of finite normal flows written as CSV reads back exactly.
        #[test]
        fn csv_reader_round_trips(flows in proptest::collection::vec(-1e300..1e300f64, 1..50)) {
            let flows: Vec<f64> = flows.into_iter().map(|f| if f.is_normal() { f } else { 0.0 }).collect();
            let mut text = String::from("flow\n");
            for f in &flows {
                text.push_str(&format!("{f:?}\n"));
            }
            proptest::prop_assert_eq!(read_replica_flows(text.as_bytes()).unwrap(), flows);
        }
    }
}
