//! `table`: flows and velocities, calibrated and not, on a density grid.

use super::{Failure, Format, Table};
use asep_oracle::format::exact_rational;
use asep_oracle::proved::{
    check_digits, check_exact_inputs, nearest_f32, nearest_f64, prove_many_row_decimals, RowAt,
};
use asep_oracle::scalar::Ieee;
use asep_oracle::{flow, Calibration, Model, Quantity};
use rug::Rational;

/// Flows and velocities, calibrated and not, at exact inputs.
///
/// Columns: model,p,rho,rho_ca,flow_uncal,velocity_uncal,flow_cal,velocity_cal, where
/// flow_uncal = J(rho) (the paper's dashed curve) and flow_cal = J(rho f(rho)) (solid).
///
/// Example: asep-oracle table --model parallel --p 0.9 --rho 0,0.25,1/3 --digits 40
///
/// Exact inputs have at most --max-input-digits significant digits and a decimal
/// exponent within +-that (default 4000; a fraction or leading zeros count too):
///
/// Example: asep-oracle table --model parallel --rho 1e-5000 --max-input-digits 6000
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Update rule: random-sequential, parallel, rule-184, backward-ordered,
    /// forward-ordered, sublattice-parallel.
    #[arg(long)]
    model: String,
    /// Hop probability in (0, 1], an exact decimal or fraction (rule-184: 1 only).
    #[arg(long, default_value = "1", allow_hyphen_values = true)]
    p: String,
    /// Calibration: linear (f = 2 - rho, the paper's), identity, max (f = min(2, 1/rho)).
    #[arg(long, default_value = "linear")]
    calibration: String,
    /// Comma-separated real-world densities in [0, 1] (exact decimals or fractions).
    #[arg(long, conflicts_with = "points", allow_hyphen_values = true)]
    rho: Option<String>,
    /// Number of equally spaced densities from 0 to 1 (at least 2).
    #[arg(long, default_value_t = 11)]
    points: usize,
    /// Significant digits of the mpfr scalar (1 to 1000), every one proved.
    #[arg(long, default_value_t = 17)]
    digits: usize,
    /// Scalar type: mpfr (proved digits), f64 or f32 (inputs rounded to the type, the
    /// type's shipped result printed as the shortest round-trip decimal).
    #[arg(long, value_enum, default_value_t = Scalar::Mpfr)]
    scalar: Scalar,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    format: Format,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Scalar {
    Mpfr,
    F64,
    F32,
}

pub const COLUMNS: [&str; 8] = [
    "model",
    "p",
    "rho",
    "rho_ca",
    "flow_uncal",
    "velocity_uncal",
    "flow_cal",
    "velocity_cal",
];

fn densities(args: &Args) -> Result<Vec<Rational>, Failure> {
    match &args.rho {
        Some(list) => list.split(',').map(|t| super::exact("rho", t)).collect(),
        None => {
            if args.points < 2 || args.points > 1_000_000 {
                return Err(Failure::BadInput(format!(
                    "points = {} is outside [2, 1000000]",
                    args.points
                )));
            }
            let n = (args.points - 1) as u64;
            Ok((0..=n).map(|i| Rational::from((i, n))).collect())
        }
    }
}

pub fn run(args: Args) -> Result<(), Failure> {
    let model = super::model(&args.model)?;
    let calibration = super::calibration(&args.calibration)?;
    let p = super::exact("p", &args.p)?;
    check_digits(args.digits)?;
    let rhos = densities(&args)?;
    for rho in &rhos {
        check_exact_inputs(model, rho, &p)?;
    }
    // The table is held until every cell is proved (so that an error leaves stdout
    // empty): its size is checked against the memory the process may use first.
    let digits = match args.scalar {
        Scalar::Mpfr => args.digits as u64,
        Scalar::F64 | Scalar::F32 => 25,
    };
    let rows = rhos.len() as u64;
    let bytes = rows.saturating_mul(COLUMNS.len() as u64 * (digits + 32) * 2);
    asep_oracle::memory::check_fits(
        &format!(
            "table: {rows} rows of {} cells of {digits} digits",
            COLUMNS.len()
        ),
        bytes,
    )?;
    if args.scalar == Scalar::Mpfr && rows.saturating_mul(digits + 20) >= 20_000_000 {
        super::note(&format!(
            "asep-oracle: table: proving {rows} rows of 6 cells to {digits} digits (about {:.1e} bytes of output)",
            bytes as f64 / 2.0
        ));
    }
    let mut table = Table::new(&COLUMNS);
    match args.scalar {
        Scalar::Mpfr => {
            for rows in rhos.chunks(PROVED_ROWS_PER_BATCH) {
                for row in proved_rows(model, calibration, rows, &p, args.digits)? {
                    table.push(row);
                }
            }
        }
        Scalar::F64 => {
            for rho in &rhos {
                table.push(ieee_row(
                    model,
                    calibration,
                    nearest_f64(rho),
                    nearest_f64(&p),
                )?);
            }
        }
        Scalar::F32 => {
            for rho in &rhos {
                table.push(ieee_row(
                    model,
                    calibration,
                    nearest_f32(rho),
                    nearest_f32(&p),
                )?);
            }
        }
    }
    table.print(args.format)
}

/// Rows proved per call of [`prove_many_row_decimals`] (all cores share each batch).
const PROVED_ROWS_PER_BATCH: usize = 256;

/// Rows with every digit proved, one per `rho`: each cell by the path of
/// [`asep_oracle::proved::prove_decimal`] (one enclosure where it settles the digits,
/// the exact evaluation where they could be an exact terminating value, Ziv's loop
/// otherwise; the same strings as the full `prove`), the first enclosure of a row's
/// cells evaluated together ([`prove_many_row_decimals`]), the rows on all cores.
pub fn proved_rows(
    model: Model,
    calibration: Calibration,
    rhos: &[Rational],
    p: &Rational,
    digits: usize,
) -> Result<Vec<Vec<String>>, Failure> {
    let rows: Vec<RowAt> = rhos
        .iter()
        .map(|rho| RowAt {
            model,
            calibration,
            rho: rho.clone(),
            p: p.clone(),
        })
        .collect();
    let decimals = prove_many_row_decimals(&rows, digits)?;
    let p_text = exact_rational(p);
    Ok(rhos
        .iter()
        .zip(decimals)
        .map(|(rho, cells)| {
            let mut row = vec![
                model.cli_name().to_string(),
                p_text.clone(),
                exact_rational(rho),
            ];
            row.extend(cells);
            row
        })
        .collect())
}

fn ieee_row<F: Ieee + Into<f64>>(
    model: Model,
    calibration: Calibration,
    rho: F,
    p: F,
) -> Result<Vec<String>, Failure> {
    let mut row = vec![
        model.cli_name().to_string(),
        super::output::shortest(p),
        super::output::shortest(rho),
    ];
    for quantity in Quantity::TABLE {
        let v = flow::shipped(quantity, model, calibration, rho, p)?;
        row.push(super::output::shortest(v));
    }
    Ok(row)
}
