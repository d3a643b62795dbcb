//! The figure model (panels of curves, markers and overlay points) and its SVG rendering.
//!
//! A [`FigureSpec`] names what to draw (update rules, p, calibration, units); [`build`]
//! evaluates the curves with the library's shipped `f64` functions (each within 1 ulp of
//! the exact value) on a grid of [`GRID_POINTS`] densities; [`render_svg`] draws the
//! result with plotters' SVG backend into a string. The two steps are separate so that the
//! figure's content can be tested without parsing SVG.

use super::super::Failure;
use asep_oracle::extrema::closed_form;
use asep_oracle::flow::shipped;
use asep_oracle::units::RealWorldUnits;
use asep_oracle::{Calibration, Model, Quantity};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Densities per curve, `rho = i / (GRID_POINTS - 1)`, ends included.
pub const GRID_POINTS: usize = 1001;

/// The solid curve colour of the first rule (the paper's black).
pub const BLACK_LINE: RGBColor = RGBColor(0, 0, 0);
/// The colour of the second rule of Fig. 2 (the paper's gray).
pub const GRAY_LINE: RGBColor = RGBColor(150, 150, 150);
/// Stroke width of every curve, in pixels.
const CURVE_WIDTH: u32 = 2;
/// Dash and gap length of the non-calibrated curves, in pixels.
const DASH: (u32, u32) = (9, 6);

/// Which panel a curve or an overlay belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PanelKind {
    /// Panel (a): flow against density.
    Flow,
    /// Panel (b): velocity against density.
    Velocity,
}

/// One update rule to draw, with its hop probability and its colour.
#[derive(Clone, Debug)]
pub struct Line {
    /// The update rule.
    pub model: Model,
    /// The hop probability (the `f64` nearest to the exact input).
    pub p: f64,
    /// The name in the legend, e.g. `"ASEP (parallel, p = 0.9)"`; empty for a figure of
    /// one rule (the legend then says only "calibrated" / "non-calibrated").
    pub name: String,
    /// The colour of its two curves.
    pub color: RGBColor,
}

/// What to draw.
#[derive(Clone, Debug)]
pub struct FigureSpec {
    /// The title above both panels.
    pub title: String,
    /// The rules, drawn in order (later ones on top).
    pub lines: Vec<Line>,
    /// The calibration of the solid curves `J(rho f(rho))`.
    pub calibration: Calibration,
    /// `Some` for veh/km, veh/h and km/h axes (DESIGN.md 2.7); `None` for the model's own
    /// units (density in [0, 1], flow and velocity per time step).
    pub units: Option<RealWorldUnits>,
    /// Caption lines printed below the legend (what the overlay points and their bars
    /// are); empty for none.
    pub notes: Vec<String>,
}

/// A measured point with its confidence interval, in the model's own units: the
/// real-world density `rho`, the estimate `value` (flow or velocity per time step) and
/// the interval `[lo, hi]`. Units are converted like the curves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OverlayPoint {
    /// Real-world density in [0, 1].
    pub rho: f64,
    /// The estimate.
    pub value: f64,
    /// Lower end of the confidence interval.
    pub lo: f64,
    /// Upper end of the confidence interval.
    pub hi: f64,
}

/// Points drawn on top of one panel's curves, as dots with vertical error bars:
/// `plot --simulate`'s reference-lattice estimates with their confidence intervals.
/// Points above a clipped panel's top are not drawn, and bars are cut at the top.
#[derive(Clone, Debug)]
pub struct Overlay {
    /// The legend entry.
    pub label: String,
    /// The panel it belongs to.
    pub panel: PanelKind,
    /// Its colour.
    pub color: RGBColor,
    /// Filled dots (`true`) or open circles (`false`).
    pub filled: bool,
    /// The points.
    pub points: Vec<OverlayPoint>,
}

/// A curve, in axis units, split where it leaves the plotted range.
#[derive(Clone, Debug)]
pub struct Curve {
    /// The colour.
    pub color: RGBColor,
    /// `true` for the non-calibrated curve `J(rho)` (dashed), `false` for the calibrated
    /// one (solid).
    pub dashed: bool,
    /// The visible pieces, each a polyline of (x, y) in axis units.
    pub pieces: Vec<Vec<(f64, f64)>>,
    /// Endpoint values not joined to the curve (a jump at rho = 0 or 1, DESIGN.md 2.3
    /// "Endpoints"), drawn as dots.
    pub isolated: Vec<(f64, f64)>,
}

/// A vertical line at a special density with its text.
#[derive(Clone, Debug)]
pub struct Marker {
    /// The x position in axis units.
    pub x: f64,
    /// The text beside the line.
    pub text: String,
}

/// One panel, ready to draw.
#[derive(Clone, Debug)]
pub struct Panel {
    /// `"(a) flow-density"` or `"(b) velocity-density"`, with `" (clipped near ρ = 0)"`
    /// appended when a curve runs above `y_max` (a diverging velocity at rho -> 0).
    pub caption: String,
    /// The x-axis description.
    pub x_label: String,
    /// The y-axis description.
    pub y_label: String,
    /// The x range (the density range in axis units).
    pub x_max: f64,
    /// The top of the y range; the bottom is 0.
    pub y_max: f64,
    /// The curves.
    pub curves: Vec<Curve>,
    /// The vertical markers (the densities of maximum flow).
    pub markers: Vec<Marker>,
    /// Overlay points.
    pub overlays: Vec<Overlay>,
}

/// How a legend entry is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Swatch {
    /// A solid line (calibrated curves).
    Solid,
    /// A dashed line (non-calibrated curves).
    Dashed,
    /// A dot with an error bar (overlay points).
    Point,
    /// An open circle with an error bar (overlay points).
    OpenPoint,
}

/// One entry of the legend shared by both panels.
#[derive(Clone, Debug)]
pub struct LegendEntry {
    /// The text.
    pub label: String,
    /// The colour.
    pub color: RGBColor,
    /// The sample drawn before the text.
    pub swatch: Swatch,
}

/// A figure: a title, two panels, (a) flow and (b) velocity, and one legend below them
/// (the same line styles mean the same thing in both panels).
#[derive(Clone, Debug)]
pub struct Figure {
    /// The title.
    pub title: String,
    /// Panel (a) then panel (b).
    pub panels: Vec<Panel>,
    /// The legend, in rows of two: each rule's calibrated and non-calibrated entries, then
    /// the overlays.
    pub legend: Vec<LegendEntry>,
    /// Caption lines below the legend.
    pub notes: Vec<String>,
}

/// Unit conversion of one axis.
fn convert(units: Option<RealWorldUnits>, kind: Option<PanelKind>, v: f64) -> f64 {
    match (units, kind) {
        (None, _) => v,
        (Some(u), None) => u.density_per_km(v),
        (Some(u), Some(PanelKind::Flow)) => u.flow_per_hour(v),
        (Some(u), Some(PanelKind::Velocity)) => u.speed_km_per_h(v),
    }
}

/// The grid `rho_i = i / (GRID_POINTS - 1)`.
fn grid() -> impl Iterator<Item = f64> + Clone {
    let n = (GRID_POINTS - 1) as f64;
    (0..GRID_POINTS).map(move |i| i as f64 / n)
}

/// `(rho, value)` on the grid; non-finite values (the velocity `+inf` of forward-ordered
/// at p = 1 at rho = 0) are kept as they are and dropped when the curve is clipped.
fn sample(
    quantity: Quantity,
    line: &Line,
    calibration: Calibration,
) -> Result<Vec<(f64, f64)>, Failure> {
    grid()
        .map(|rho| {
            Ok((
                rho,
                shipped(quantity, line.model, calibration, rho, line.p)?,
            ))
        })
        .collect()
}

/// Endpoint values that jump away from the curve: the endpoint differs from its grid
/// neighbour by more than a quarter of the curve's finite range. Only the ordered rules
/// at p = 1 do this (DESIGN.md 2.3, "Endpoints"); the test is generic.
fn split_endpoint_jumps(points: &mut Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    let finite: Vec<f64> = points
        .iter()
        .map(|&(_, y)| y)
        .filter(|y| y.is_finite())
        .collect();
    let range = finite.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - finite.iter().cloned().fold(f64::INFINITY, f64::min);
    let jumps = |a: f64, b: f64| a.is_finite() && b.is_finite() && (a - b).abs() > range / 4.0;
    let mut isolated = Vec::new();
    let n = points.len();
    if n >= 3 && jumps(points[n - 1].1, points[n - 2].1) {
        isolated.push(points.pop().unwrap());
    }
    if n >= 3 && jumps(points[0].1, points[1].1) {
        isolated.push(points.remove(0));
    }
    isolated
}

/// The top of the y range: 20% above the largest finite value (room for the marker
/// texts), unless the curves diverge towards rho = 0 (a value infinite, or more than 3
/// times the largest value at rho >= 0.1); then the range is cut at 1.1 times the largest
/// value at rho >= 0.1 and the panel is marked clipped.
fn y_top(curves: &[Vec<(f64, f64)>]) -> (f64, bool) {
    let all = curves.iter().flatten();
    let max_all = all.clone().map(|&(_, y)| y).fold(0.0, f64::max);
    let any_infinite = all.clone().any(|&(_, y)| y.is_infinite());
    let max_tail = all
        .filter(|&&(x, _)| x >= 0.1)
        .map(|&(_, y)| y)
        .fold(0.0, f64::max);
    if any_infinite || max_all > 3.0 * max_tail {
        (1.1 * max_tail, true)
    } else {
        (1.2 * max_all, false)
    }
}

/// Splits a polyline into the pieces inside `y <= top`, ending each piece on the line
/// `y = top` (linear interpolation; vertically when one end is infinite).
fn clip(points: &[(f64, f64)], top: f64) -> Vec<Vec<(f64, f64)>> {
    let inside = |y: f64| y <= top; // false for +inf and NaN
    let crossing = |a: (f64, f64), b: (f64, f64)| {
        let (inner, outer) = if inside(a.1) { (a, b) } else { (b, a) };
        if !outer.1.is_finite() {
            return (inner.0, top);
        }
        let t = (top - inner.1) / (outer.1 - inner.1);
        (inner.0 + t * (outer.0 - inner.0), top)
    };
    let mut pieces = Vec::new();
    let mut piece: Vec<(f64, f64)> = Vec::new();
    for (i, &pt) in points.iter().enumerate() {
        let prev = if i > 0 { Some(points[i - 1]) } else { None };
        match (prev.map(|q| inside(q.1)), inside(pt.1)) {
            (Some(false), true) => {
                piece.push(crossing(prev.unwrap(), pt));
                piece.push(pt);
            }
            (Some(true), false) => {
                piece.push(crossing(prev.unwrap(), pt));
                pieces.push(std::mem::take(&mut piece));
            }
            (_, true) => piece.push(pt),
            (_, false) => {}
        }
    }
    if piece.len() > 1 {
        pieces.push(piece);
    }
    pieces.retain(|p| p.len() > 1);
    pieces
}

/// The legend texts of a rule's calibrated (solid) and non-calibrated (dashed) curves.
fn legend_labels(line: &Line, calibration: Calibration) -> (String, String) {
    let cal = match calibration {
        Calibration::Linear => "calibrated, ρ_CA = ρ f(ρ) with f(ρ) = 2 − ρ".to_string(),
        Calibration::Max => "calibrated, ρ_CA = ρ f(ρ) with f(ρ) = min(2, 1/ρ)".to_string(),
        Calibration::Identity => "f = 1, ρ_CA = ρ (the same as non-calibrated)".to_string(),
        c => format!("calibrated with {}", c.cli_name()),
    };
    let uncal = "non-calibrated, ρ_CA = ρ";
    if line.name.is_empty() {
        (cal.to_string(), uncal.to_string())
    } else {
        (
            format!("{}: {cal}", line.name),
            format!("{}: {uncal}", line.name),
        )
    }
}

/// The text of a marker at density `rho`: the exact forms the paper uses where they
/// apply (`1 - 1/sqrt(2)` and `1/2`), the value to four decimals otherwise.
fn marker_text(rho: f64, what: &str) -> String {
    let rho_star = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
    if (rho - rho_star).abs() < 1e-12 {
        format!("{what} = 1−1/√2")
    } else if (rho - 0.5).abs() < 1e-12 {
        format!("{what} = 1/2")
    } else {
        format!("{what} = {}", tick(&((rho * 1e4).round() / 1e4)))
    }
}

/// The densities of maximum flow of the first rule: the calibrated `rho*` (where
/// `rho f(rho) = r*`) and the non-calibrated `r*` (DESIGN.md 2.5), when attained.
fn markers(spec: &FigureSpec) -> Vec<(f64, String)> {
    let Some(line) = spec.lines.first() else {
        return Vec::new();
    };
    let cal = closed_form(line.model, &spec.calibration, &line.p);
    let uncal = closed_form(line.model, &Calibration::Identity, &line.p);
    if !cal.attained || !cal.rho_star.is_finite() {
        return Vec::new();
    }
    let mut out = vec![(cal.rho_star, marker_text(cal.rho_star, "ρ*"))];
    if (uncal.rho_star - cal.rho_star).abs() > 1e-12 {
        out.push((uncal.rho_star, marker_text(uncal.rho_star, "ρ")));
    }
    out
}

/// Evaluates the curves of `spec` and lays out the two panels, with `overlays` drawn on
/// the panel each names.
///
/// # Errors
/// An input the shipped functions reject (p out of range, rule-184 with p != 1), naming
/// the value.
pub fn build(spec: &FigureSpec, overlays: &[Overlay]) -> Result<Figure, Failure> {
    let units = spec.units;
    let x_label = match units {
        None => "density ρ".to_string(),
        Some(_) => "density (veh/km)".to_string(),
    };
    let markers = markers(spec);
    let mut panels = Vec::new();
    for kind in [PanelKind::Flow, PanelKind::Velocity] {
        let (cal_q, uncal_q) = match kind {
            PanelKind::Flow => (Quantity::FlowCal, Quantity::FlowUncal),
            PanelKind::Velocity => (Quantity::VelocityCal, Quantity::VelocityUncal),
        };
        // (colour, dashed, samples in model units)
        let mut raw = Vec::new();
        for line in &spec.lines {
            raw.push((line.color, false, sample(cal_q, line, spec.calibration)?));
            raw.push((line.color, true, sample(uncal_q, line, spec.calibration)?));
        }
        let mut curves = Vec::new();
        let mut kept = Vec::new();
        for (color, dashed, mut points) in raw {
            let isolated = split_endpoint_jumps(&mut points);
            kept.push(points.clone());
            curves.push((color, dashed, points, isolated));
        }
        let (top, clipped) = y_top(&kept);
        // room for the overlay's confidence intervals (unless the axis is cut anyway)
        let overlay_top = overlays
            .iter()
            .filter(|o| o.panel == kind)
            .flat_map(|o| o.points.iter().map(|q| q.hi))
            .filter(|hi| hi.is_finite())
            .fold(0.0, f64::max);
        let top = if clipped {
            top
        } else {
            top.max(1.05 * overlay_top)
        };
        let to_axes =
            |&(x, y): &(f64, f64)| (convert(units, None, x), convert(units, Some(kind), y));
        let curves = curves
            .into_iter()
            .map(|(color, dashed, points, isolated)| Curve {
                color,
                dashed,
                pieces: clip(&points, top)
                    .iter()
                    .map(|piece| piece.iter().map(to_axes).collect())
                    .collect(),
                isolated: isolated
                    .iter()
                    .filter(|p| p.1 <= top)
                    .map(to_axes)
                    .collect(),
            })
            .collect();
        let (caption, y_label) = match (kind, units) {
            (PanelKind::Flow, None) => ("(a) flow-density", "flow (vehicles per time step)"),
            (PanelKind::Flow, Some(_)) => ("(a) flow-density", "flow (veh/h)"),
            (PanelKind::Velocity, None) => (
                "(b) velocity-density",
                "velocity (vehicle lengths per time step)",
            ),
            (PanelKind::Velocity, Some(_)) => ("(b) velocity-density", "speed (km/h)"),
        };
        panels.push(Panel {
            caption: format!(
                "{caption}{}",
                if clipped {
                    " (clipped near ρ = 0)"
                } else {
                    ""
                }
            ),
            x_label: x_label.clone(),
            y_label: y_label.to_string(),
            x_max: convert(units, None, 1.0),
            y_max: convert(units, Some(kind), top),
            curves,
            markers: markers
                .iter()
                .map(|(rho, text)| Marker {
                    x: convert(units, None, *rho),
                    text: match units {
                        None => text.clone(),
                        Some(u) => format!("{text} ({:.1} veh/km)", u.density_per_km(*rho)),
                    },
                })
                .collect(),
            overlays: overlays
                .iter()
                .filter(|o| o.panel == kind)
                .map(|o| Overlay {
                    points: o
                        .points
                        .iter()
                        .filter(|q| q.value <= top)
                        .map(|q| OverlayPoint {
                            rho: convert(units, None, q.rho),
                            value: convert(units, Some(kind), q.value),
                            lo: convert(units, Some(kind), q.lo.min(top)),
                            hi: convert(units, Some(kind), q.hi.min(top)),
                        })
                        .collect(),
                    ..o.clone()
                })
                .collect(),
        });
    }
    let mut legend = Vec::new();
    for line in &spec.lines {
        let (cal, uncal) = legend_labels(line, spec.calibration);
        for (label, swatch) in [(cal, Swatch::Solid), (uncal, Swatch::Dashed)] {
            legend.push(LegendEntry {
                label,
                color: line.color,
                swatch,
            });
        }
    }
    for o in overlays {
        if !legend.iter().any(|e| e.label == o.label) {
            legend.push(LegendEntry {
                label: o.label.clone(),
                color: o.color,
                swatch: if o.filled {
                    Swatch::Point
                } else {
                    Swatch::OpenPoint
                },
            });
        }
    }
    Ok(Figure {
        title: spec.title.clone(),
        panels,
        legend,
        notes: spec.notes.clone(),
    })
}

/// Width of the SVG, in pixels.
pub const WIDTH: u32 = 1200;
/// Height of the title and the two panels, in pixels; the legend adds [`LEGEND_ROW`] per
/// row below.
pub const PANELS_HEIGHT: u32 = 520;
/// Height of one legend row, in pixels.
pub const LEGEND_ROW: u32 = 24;
/// Height of one caption line below the legend, in pixels.
pub const NOTE_ROW: u32 = 18;

fn drawing_failure<E: std::fmt::Debug>(e: E) -> Failure {
    Failure::BadInput(format!("plot rendering failed: {e:?}"))
}

/// A tick label: the value to at most 6 decimals, trailing zeros removed (`900`, `0.15`).
fn tick(v: &f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// Draws `figure` as an SVG document: the title, panel (a) and panel (b) side by side,
/// then the legend; calibrated curves solid, non-calibrated dashed, markers as dotted
/// vertical lines, overlays as dots with error bars.
///
/// # Errors
/// A plotters drawing error (not expected for the SVG backend writing to a string).
pub fn render_svg(figure: &Figure) -> Result<String, Failure> {
    let rows = figure.legend.len().div_ceil(2) as u32;
    let notes_height = match figure.notes.len() as u32 {
        0 => 0,
        n => n * NOTE_ROW + 8,
    };
    let legend_height = rows * LEGEND_ROW + 16 + notes_height;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, PANELS_HEIGHT + legend_height))
            .into_drawing_area();
        root.fill(&WHITE).map_err(drawing_failure)?;
        let root = root
            .titled(&figure.title, ("sans-serif", 22))
            .map_err(drawing_failure)?;
        let (body, legend) = root.split_vertically(root.dim_in_pixel().1 - legend_height);
        let areas = body.split_evenly((1, figure.panels.len().max(1)));
        for (area, panel) in areas.iter().zip(&figure.panels) {
            draw_panel(area, panel)?;
        }
        draw_legend(&legend, &figure.legend)?;
        draw_notes(&legend, &figure.notes, (rows * LEGEND_ROW + 16) as i32)?;
        root.present().map_err(drawing_failure)?;
    }
    Ok(svg)
}

/// The legend: entries in rows of two columns, each a 40-pixel sample then the text.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[LegendEntry],
) -> Result<(), Failure> {
    let column_x = [90i32, (WIDTH / 2) as i32 + 60];
    for (i, entry) in entries.iter().enumerate() {
        let x = column_x[i % 2];
        let y = (8 + (i / 2) as u32 * LEGEND_ROW + LEGEND_ROW / 2) as i32;
        let style = ShapeStyle::from(&entry.color).stroke_width(CURVE_WIDTH);
        let sample = vec![(x, y), (x + 40, y)];
        match entry.swatch {
            Swatch::Solid => area.draw(&PathElement::new(sample, style)),
            Swatch::Dashed => area.draw(&DashedPathElement::new(sample, DASH.0, DASH.1, style)),
            Swatch::Point | Swatch::OpenPoint => {
                let thin = ShapeStyle::from(&entry.color).stroke_width(1);
                area.draw(&PathElement::new(
                    vec![(x + 20, y - 7), (x + 20, y + 7)],
                    thin,
                ))
                .and_then(|_| {
                    dot_styles(entry.color, entry.swatch == Swatch::Point)
                        .into_iter()
                        .try_for_each(|(r, dot)| area.draw(&Circle::new((x + 20, y), r, dot)))
                })
            }
        }
        .map_err(drawing_failure)?;
        let font = ("sans-serif", 14)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(entry.label.clone(), (x + 52, y), font))
            .map_err(drawing_failure)?;
    }
    Ok(())
}

/// Radius of the overlay dots, in pixels.
const DOT_RADIUS: u32 = 3;

/// An overlay dot, as circles drawn in order: filled, or an open circle (a white disc,
/// hiding the curve and the bar inside it, then the coloured ring). A bar shorter than
/// the dot is hidden by it.
fn dot_styles(color: RGBColor, filled: bool) -> Vec<(u32, ShapeStyle)> {
    if filled {
        vec![(DOT_RADIUS, color.filled())]
    } else {
        vec![
            (DOT_RADIUS, WHITE.filled()),
            (DOT_RADIUS, ShapeStyle::from(&color).stroke_width(1)),
        ]
    }
}

/// The caption lines, left-aligned under the legend starting `top` pixels down.
fn draw_notes<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    notes: &[String],
    top: i32,
) -> Result<(), Failure> {
    for (i, note) in notes.iter().enumerate() {
        let font = ("sans-serif", 13)
            .into_font()
            .color(&RGBColor(60, 60, 60))
            .pos(Pos::new(HPos::Left, VPos::Center));
        let y = top + (i as u32 * NOTE_ROW + NOTE_ROW / 2) as i32;
        area.draw(&Text::new(note.clone(), (30, y), font))
            .map_err(drawing_failure)?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
) -> Result<(), Failure> {
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..panel.x_max, 0.0..panel.y_max)
        .map_err(drawing_failure)?;
    chart
        .configure_mesh()
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(225, 225, 225))
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .axis_desc_style(("sans-serif", 15))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(drawing_failure)?;

    let marker_style = ShapeStyle::from(&RGBColor(110, 110, 110)).stroke_width(1);
    for (i, m) in panel.markers.iter().enumerate() {
        chart
            .draw_series(std::iter::once(DashedPathElement::new(
                vec![(m.x, 0.0), (m.x, panel.y_max)],
                2,
                4,
                marker_style,
            )))
            .map_err(drawing_failure)?;
        chart
            .draw_series(std::iter::once(Text::new(
                m.text.clone(),
                // one text line (about 5% of the height) lower per marker, so that
                // neighbouring texts do not overlap
                (
                    m.x + panel.x_max * 0.01,
                    panel.y_max * (0.985 - 0.05 * i as f64),
                ),
                ("sans-serif", 13).into_font().color(&RGBColor(70, 70, 70)),
            )))
            .map_err(drawing_failure)?;
    }

    for curve in &panel.curves {
        let style = ShapeStyle::from(&curve.color).stroke_width(CURVE_WIDTH);
        chart
            .draw_series(
                curve
                    .isolated
                    .iter()
                    .map(|&p| Circle::new(p, 3, curve.color.filled())),
            )
            .map_err(drawing_failure)?;
        for piece in &curve.pieces {
            if curve.dashed {
                chart.draw_series(DashedLineSeries::new(
                    piece.iter().copied(),
                    DASH.0,
                    DASH.1,
                    style,
                ))
            } else {
                chart.draw_series(LineSeries::new(piece.iter().copied(), style))
            }
            .map_err(drawing_failure)?;
        }
    }

    for overlay in &panel.overlays {
        let color = overlay.color;
        let style = ShapeStyle::from(&color).stroke_width(1);
        let cap = panel.x_max * 0.004;
        // a bar of zero width (a deterministic ring) is not drawn
        let barred = || overlay.points.iter().filter(|q| q.hi > q.lo);
        chart
            .draw_series(
                barred().map(|q| PathElement::new(vec![(q.rho, q.lo), (q.rho, q.hi)], style)),
            )
            .map_err(drawing_failure)?;
        chart
            .draw_series(barred().flat_map(|q| {
                [q.lo, q.hi]
                    .map(|y| PathElement::new(vec![(q.rho - cap, y), (q.rho + cap, y)], style))
            }))
            .map_err(drawing_failure)?;
        for q in &overlay.points {
            for (radius, dot) in dot_styles(color, overlay.filled) {
                chart
                    .draw_series(std::iter::once(Circle::new((q.rho, q.value), radius, dot)))
                    .map_err(drawing_failure)?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const RHO_STAR: f64 = 1.0 - std::f64::consts::FRAC_1_SQRT_2;

    fn spec(model: Model, p: f64, units: Option<RealWorldUnits>) -> FigureSpec {
        FigureSpec {
            title: "test".into(),
            lines: vec![Line {
                model,
                p,
                name: String::new(),
                color: BLACK_LINE,
            }],
            calibration: Calibration::Linear,
            units,
            notes: Vec::new(),
        }
    }

    /// The point of largest y over all pieces of a curve.
    fn peak(curve: &Curve) -> (f64, f64) {
        curve
            .pieces
            .iter()
            .flatten()
            .copied()
            .fold(
                (f64::NAN, f64::NEG_INFINITY),
                |a, b| if b.1 > a.1 { b } else { a },
            )
    }

    #[test]
    fn figure_1_has_the_papers_curves_and_markers() {
        let fig = build(&spec(Model::RandomSequential, 1.0, None), &[]).unwrap();
        assert_eq!(fig.panels.len(), 2);
        for panel in &fig.panels {
            // one solid (calibrated) and one dashed (non-calibrated) curve, each unbroken
            assert_eq!(panel.curves.len(), 2);
            assert_eq!(panel.curves.iter().filter(|c| c.dashed).count(), 1);
            for c in &panel.curves {
                assert_eq!(c.pieces.len(), 1);
                assert_eq!(c.pieces[0].len(), GRID_POINTS);
                assert!(c.isolated.is_empty());
            }
            assert!(!panel.caption.contains("clipped"));
            // markers at rho* = 1 - 1/sqrt(2) and 1/2 (DESIGN.md 2.5)
            let xs: Vec<f64> = panel.markers.iter().map(|m| m.x).collect();
            assert_eq!(xs.len(), 2);
            assert!((xs[0] - RHO_STAR).abs() < 1e-15, "{xs:?}");
            assert_eq!(xs[1], 0.5);
            assert_eq!(panel.markers[0].text, "ρ* = 1−1/√2");
            assert_eq!(panel.markers[1].text, "ρ = 1/2");
        }
        // Flow panel: the calibrated maximum p/4 = 1/4 at the grid point nearest rho*
        // (0.293: Q = r(1-r) with r = 0.293 * 1.707 = 0.500151, so 1/4 - 2.3e-8); the
        // non-calibrated maximum 1/4 at rho = 1/2 exactly (DESIGN.md 2.3, 2.5).
        let flow = &fig.panels[0];
        let (x, y) = peak(&flow.curves[0]);
        assert!(
            (x - RHO_STAR).abs() < 1e-3 && (y - 0.25).abs() < 1e-7,
            "{x} {y}"
        );
        assert_eq!(peak(&flow.curves[1]), (0.5, 0.25));
        // Velocity panel at rho = 0: calibrated 2p = 2, non-calibrated p = 1 (DESIGN.md 2.2).
        let v = &fig.panels[1];
        assert_eq!(v.curves[0].pieces[0][0], (0.0, 2.0));
        assert_eq!(v.curves[1].pieces[0][0], (0.0, 1.0));
        assert!(v.y_max > 2.0 && v.y_max < 2.5);
        // one legend row: calibrated (solid), non-calibrated (dashed)
        let swatches: Vec<Swatch> = fig.legend.iter().map(|e| e.swatch).collect();
        assert_eq!(swatches, [Swatch::Solid, Swatch::Dashed]);
    }

    #[test]
    fn si_units_convert_both_axes() {
        let units = RealWorldUnits::default();
        let fig = build(&spec(Model::RandomSequential, 1.0, Some(units)), &[]).unwrap();
        let flow = &fig.panels[0];
        // rho = 1 is 1000 / 7.5 veh/km; Q = 1/4 per second is 900 veh/h (DESIGN.md 2.7).
        assert_eq!(flow.x_max, 1000.0 / 7.5);
        assert_eq!(peak(&flow.curves[1]), (1000.0 / 7.5 / 2.0, 900.0));
        assert_eq!(flow.y_label, "flow (veh/h)");
        // v_rw(0) = 2 vehicle lengths per second is 3.6 * 2 * 7.5 = 54 km/h.
        assert_eq!(fig.panels[1].curves[0].pieces[0][0], (0.0, 54.0));
        assert_eq!(fig.panels[1].markers[1].text, "ρ = 1/2 (66.7 veh/km)");
    }

    #[test]
    fn forward_ordered_at_p_one_is_clipped_and_keeps_its_endpoint() {
        let fig = build(&spec(Model::ForwardOrdered, 1.0, None), &[]).unwrap();
        // J -> 1 as r -> 0 but J(0) = 0 (DESIGN.md 2.3, "Endpoints"): the endpoint is
        // drawn apart from both flow curves.
        for c in &fig.panels[0].curves {
            assert_eq!(c.isolated, [(0.0, 0.0)]);
            assert!(c.pieces[0][0].1 > 0.99);
        }
        // The velocity is +inf at rho = 0: the axis is cut, every drawn point inside it.
        let v = &fig.panels[1];
        assert!(v.caption.contains("clipped"));
        assert!(v.y_max.is_finite());
        for c in &v.curves {
            let pts: Vec<_> = c.pieces.iter().flatten().collect();
            assert!(pts.iter().all(|p| p.1 <= v.y_max));
            // the first piece starts on the cut line
            assert_eq!(c.pieces[0][0].1, v.y_max);
        }
        // no maximum is attained at p = 1, so no markers (DESIGN.md 2.5)
        assert!(v.markers.is_empty());
    }

    #[test]
    fn clip_cuts_at_the_top_and_splits() {
        let pts = [
            (0.0, f64::INFINITY),
            (1.0, 4.0),
            (2.0, 1.0),
            (3.0, 3.0),
            (4.0, 1.0),
        ];
        let pieces = clip(&pts, 2.0);
        assert_eq!(
            pieces,
            vec![
                // inner (2, 1), outer (1, 4): x = 2 - (2 - 1) / (4 - 1) = 5/3
                vec![(5.0 / 3.0, 2.0), (2.0, 1.0), (2.5, 2.0)],
                vec![(3.5, 2.0), (4.0, 1.0)],
            ]
        );
        // an infinite neighbour gives a vertical cut at the finite point
        assert_eq!(
            clip(&[(0.0, f64::INFINITY), (1.0, 1.0)], 2.0),
            vec![vec![(1.0, 2.0), (1.0, 1.0)]]
        );
    }

    #[test]
    fn overlays_are_drawn_on_their_panel_with_a_legend_entry() {
        let overlay = Overlay {
            label: "reference lattice, 95% CI".into(),
            panel: PanelKind::Flow,
            color: GRAY_LINE,
            filled: true,
            points: vec![
                OverlayPoint {
                    rho: 0.25,
                    value: 0.2,
                    lo: 0.19,
                    hi: 0.21,
                },
                OverlayPoint {
                    rho: 0.75,
                    value: 0.1,
                    lo: 0.09,
                    hi: 0.11,
                },
            ],
        };
        let fig = build(&spec(Model::RandomSequential, 1.0, None), &[overlay]).unwrap();
        assert_eq!(fig.panels[0].overlays.len(), 1);
        assert!(fig.panels[1].overlays.is_empty());
        assert_eq!(fig.legend.last().unwrap().swatch, Swatch::Point);
        let svg = render_svg(&fig).unwrap();
        // two overlay dots plus the legend's dot, all in the overlay's gray
        assert_eq!(svg.matches("<circle").count(), 3);
        assert_eq!(svg.matches(r##"fill="#969696" stroke="none""##).count(), 3);
        // each point's error bar and its two caps, plus the legend's bar: gray, 1 px
        assert_eq!(
            svg.matches(r##"stroke="#969696" stroke-width="1""##)
                .count(),
            2 * 3 + 1
        );
        assert!(svg.contains("reference lattice, 95% CI"));
    }

    #[test]
    fn tick_labels_drop_trailing_zeros() {
        assert_eq!(tick(&900.0), "900");
        assert_eq!(tick(&0.15000000000000002), "0.15");
        assert_eq!(tick(&0.0), "0");
        assert_eq!(tick(&-0.0), "0");
    }
}
