//! Layout: the curves of a [`FigureSpec`] sampled on the density grid, cut at the
//! rule's jumps (asked of the library), clipped, converted to the axes' units, with the
//! markers, overlays and legend of each panel ([`build`]).

use super::super::Failure;
use super::figure::{
    tick, Curve, Figure, FigureSpec, LegendEntry, Line, Marker, Overlay, OverlayPoint, Panel,
    PanelKind, Swatch, GRID_POINTS,
};
use asep_oracle::calibration::CalibrationFunction;
use asep_oracle::extrema::closed_form;
use asep_oracle::flow::shipped;
use asep_oracle::units::RealWorldUnits;
use asep_oracle::{Calibration, Quantity};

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

/// A curve's samples cut at the rule's jumps.
struct Cut {
    /// The runs of samples drawn as lines.
    runs: Vec<Vec<(f64, f64)>>,
    /// The samples drawn alone, as dots.
    isolated: Vec<(f64, f64)>,
}

/// A curve's polyline cut at the rule's jumps ([`asep_oracle::Model::jumps`], asked of
/// the library), where a grid point whose density `r` is a jump while its
/// neighbours' are not stands alone (a dot in the drawing, not a vertical line to the
/// curve) and the runs between such points are drawn as lines. `r_of(rho)` is the
/// rule's density at the grid's `rho` (`rho` itself, or `rho f(rho)`); `velocity` drops
/// the jump at `r = 0`, where the velocity is the limit (DESIGN.md 2.3, "Endpoints").
fn split_at_jumps(
    points: Vec<(f64, f64)>,
    line: &Line,
    velocity: bool,
    r_of: impl Fn(f64) -> f64,
) -> Cut {
    let jumps: Vec<f64> = line
        .model
        .jumps(line.p)
        .into_iter()
        .filter(|&r| !(velocity && r == 0.0))
        .collect();
    let at_jump: Vec<bool> = points
        .iter()
        .map(|&(rho, _)| jumps.contains(&r_of(rho)))
        .collect();
    let mut runs = vec![Vec::new()];
    let mut isolated = Vec::new();
    for (i, &pt) in points.iter().enumerate() {
        let neighbour_at_jump = |j: Option<usize>| j.and_then(|j| at_jump.get(j)) == Some(&true);
        let alone =
            at_jump[i] && !neighbour_at_jump(i.checked_sub(1)) && !neighbour_at_jump(Some(i + 1));
        if alone && pt.1.is_finite() {
            isolated.push(pt);
            runs.push(Vec::new());
        } else {
            runs.last_mut().expect("one run at least").push(pt);
        }
    }
    runs.retain(|run| !run.is_empty());
    Cut { runs, isolated }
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
        // (colour, dashed, samples in model units cut at the jumps)
        let mut curves = Vec::new();
        for line in &spec.lines {
            let velocity = kind == PanelKind::Velocity;
            let calibrated = |rho: f64| spec.calibration.density(&rho).r;
            let cal = sample(cal_q, line, spec.calibration)?;
            curves.push((
                line.color,
                false,
                split_at_jumps(cal, line, velocity, calibrated),
            ));
            let uncal = sample(uncal_q, line, spec.calibration)?;
            curves.push((
                line.color,
                true,
                split_at_jumps(uncal, line, velocity, |rho| rho),
            ));
        }
        let kept: Vec<Vec<(f64, f64)>> = curves
            .iter()
            .flat_map(|(_, _, cut)| cut.runs.iter().cloned())
            .collect();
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
            .map(|(color, dashed, Cut { runs, isolated })| Curve {
                color,
                dashed,
                pieces: runs
                    .iter()
                    .flat_map(|run| clip(run, top))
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

#[cfg(test)]
mod tests {
    use super::super::figure::BLACK_LINE;
    use super::super::figure::GRAY_LINE;
    use super::super::svg::render_svg;
    use super::*;
    use asep_oracle::Model;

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
    fn the_library_jumps_are_jumps_and_the_others_are_not() {
        // Every rule at p = 1 and p = 0.5: at a jump r, the flow differs from its value a
        // grid step inside by more than 1/2 (it jumps from about 1 to 0); at an endpoint
        // that is not a jump, by less than 1/100. Values from the shipped f64 flow.
        for &model in Model::ALL {
            // rule-184 takes only p = 1.
            for p in [1.0, 0.5].into_iter().filter(|&p| model.check_p(p).is_ok()) {
                let jumps = model.jumps(p);
                // J can only jump at an endpoint (DESIGN.md 2.3, "Endpoints"), so every
                // reported jump is one of the two checked here: none is left unchecked.
                assert!(
                    jumps.iter().all(|&r| r == 0.0 || r == 1.0),
                    "{} p = {p}: {jumps:?}",
                    model.cli_name()
                );
                for (r, inner) in [(0.0, 1e-3), (1.0, 1.0 - 1e-3)] {
                    let j = |x: f64| {
                        shipped(Quantity::FlowUncal, model, Calibration::Identity, x, p).unwrap()
                    };
                    let gap = (j(r) - j(inner)).abs();
                    if jumps.contains(&r) {
                        assert!(gap > 0.5, "{} p = {p} r = {r}: {gap}", model.cli_name());
                    } else {
                        assert!(gap < 1e-2, "{} p = {p} r = {r}: {gap}", model.cli_name());
                    }
                }
            }
        }
        assert_eq!(Model::BackwardOrdered.jumps(1.0), vec![1.0]);
        assert_eq!(Model::ForwardOrdered.jumps(1.0), vec![0.0]);
    }

    #[test]
    fn backward_ordered_at_p_one_has_its_endpoint_alone() {
        // J -> 1 as r -> 1 but J(1) = 0: the point (1, 0) is a dot, not the end of a
        // vertical line, on both the calibrated and the non-calibrated flow.
        let fig = build(&spec(Model::BackwardOrdered, 1.0, None), &[]).unwrap();
        for curve in &fig.panels[0].curves {
            assert_eq!(curve.isolated, vec![(1.0, 0.0)]);
            let last = curve.pieces.last().unwrap().last().unwrap();
            assert!(last.0 < 1.0 && last.1 > 0.9, "{last:?}");
        }
    }
}
