//! Figures of curves: the curve panel (curve, control polygon, control
//! points, knots) and the basis panel (every `N_{i,p}`, and `R_{i,p}` for a
//! rational curve) that the `armature gallery` draws, and [`curve_figure`],
//! the two stacked into one SVG document (what the studio exports).
//!
//! Basis functions are computed with [`basis_recursive`] (the readable
//! Cox–de Boor reference), not the fast triangular scheme the curves evaluate
//! with, so the two plots cross-check each other.

use crate::plot::{
    palette, Anchor, Figure, LegendKey, Marker, Plot, Shape, Stroke, TextStyle, GREY, INK,
};
use armature::curve::{basis_recursive, KnotVector, NurbsCurve};
use armature::ControlPoint;
use glam::DVec2;

/// Width of a gallery figure, in pixels.
pub const WIDTH: f64 = 760.0;
/// Height of a curve panel.
pub const CURVE_H: f64 = 440.0;
/// Height of a basis-function panel.
pub const BASIS_H: f64 = 250.0;
/// Curve samples per figure (plus every knot).
pub const SAMPLES: usize = 600;

/// One 2-D curve as an SVG document: the curve panel titled `title` (curve,
/// control polygon, control points `P_i`, knots `C(u_j)`) above its basis
/// panel (`N_{i,p}`, with the rational `R_{i,p}` dashed when some weight
/// differs from 1), [`WIDTH`] pixels wide.
///
/// ```
/// use armature::curve::NurbsCurve2;
/// use glam::DVec2;
/// let c = NurbsCurve2::clamped_uniform(2, vec![DVec2::ZERO, DVec2::new(1.0, 2.0), DVec2::new(2.0, 0.0)])?;
/// let svg = armature_plot::curve::curve_figure(&c, "A parabola");
/// assert!(svg.starts_with("<svg") && svg.contains("<path d=\"M"));
/// # Ok::<(), armature::CurveError>(())
/// ```
#[must_use]
pub fn curve_figure(curve: &NurbsCurve<DVec2>, title: &str) -> String {
    let p = curve.degree();
    let rational = curve.is_rational();
    let mut fig = Figure::new(WIDTH).title(title);
    fig.panel(curve_panel(title, curve, xy2), CURVE_H);
    let basis_title = if rational {
        format!("Basis functions N_{{i,{p}}}(u), solid, and rational basis R_{{i,{p}}}(u), dashed")
    } else {
        format!("Basis functions N_{{i,{p}}}(u)")
    };
    let weights = curve.to_weights();
    fig.panel(
        basis_panel(&basis_title, curve.knot_vector(), rational.then_some(weights.as_slice()), "u"),
        BASIS_H,
    );
    fig.to_svg()
}

/// The style of a small annotation in `color`.
#[must_use]
pub fn label(color: &str) -> TextStyle {
    TextStyle::new(color, 11.5)
}

/// The dashed grey stroke of a control polygon.
#[must_use]
pub fn polygon_stroke() -> Stroke {
    Stroke::dashed(GREY, 1.3, "5 4")
}

/// A 2-D point as plot coordinates.
#[must_use]
pub fn xy2(p: DVec2) -> [f64; 2] {
    [p.x, p.y]
}

/// Parameters for drawing: evenly spaced plus every distinct knot, sorted.
pub fn params(kv: &KnotVector) -> Vec<f64> {
    let (a, b) = kv.domain();
    let mut u: Vec<f64> = (0..=SAMPLES).map(|i| a + (b - a) * i as f64 / SAMPLES as f64).collect();
    u.extend(kv.distinct().map(|(k, _)| k).filter(|k| *k >= a && *k <= b));
    u.sort_by(f64::total_cmp);
    u.dedup();
    u
}

/// The curve at [`params`]: what the panels draw.
#[must_use]
pub fn sample<P: ControlPoint>(curve: &NurbsCurve<P>) -> Vec<P> {
    params(curve.knot_vector()).into_iter().map(|u| curve.point(u)).collect()
}

/// Control points as coloured discs labelled `P_i` (coincident points share one disc and label).
pub fn control_points<P: ControlPoint>(plot: &mut Plot, pts: &[P], proj: fn(P) -> [f64; 2]) {
    let xy: Vec<[f64; 2]> = pts.iter().map(|p| proj(*p)).collect();
    let mut done = vec![false; xy.len()];
    for i in 0..xy.len() {
        if done[i] {
            continue;
        }
        let same: Vec<usize> = (i..xy.len()).filter(|&j| xy[j] == xy[i]).collect();
        for &j in &same {
            done[j] = true;
        }
        plot.points(&[xy[i]], Marker::new(Shape::Circle, 4.5, palette(i)));
        let text = same.iter().map(|j| format!("P_{{{j}}}")).collect::<Vec<_>>().join(" = ");
        plot.label(xy[i], &text, label(palette(i)).offset(7.0, -7.0));
    }
    plot.legend(
        "control points P_{i}",
        LegendKey::Marker(Marker::new(Shape::Circle, 4.5, palette(0))),
    );
}

/// The curve, its control polygon, control points and knots.
pub fn curve_panel<P: ControlPoint>(
    title: &str,
    curve: &NurbsCurve<P>,
    proj: fn(P) -> [f64; 2],
) -> Plot {
    let mut plot = Plot::new(title).equal_aspect(true).x_label("x").y_label("y");
    let cps = curve.to_control_points();
    let poly: Vec<[f64; 2]> = cps.iter().map(|p| proj(*p)).collect();
    plot.polyline(&poly, polygon_stroke());
    plot.legend("control polygon", LegendKey::Line(polygon_stroke()));
    let line: Vec<[f64; 2]> = sample(curve).into_iter().map(proj).collect();
    plot.polyline(&line, Stroke::solid(INK, 2.4));
    plot.legend(
        &format!("curve, degree {}", curve.degree()),
        LegendKey::Line(Stroke::solid(INK, 2.4)),
    );
    let kv = curve.knot_vector();
    let (a, b) = kv.domain();
    let knots: Vec<[f64; 2]> = kv
        .distinct()
        .filter(|(k, _)| *k >= a && *k <= b)
        .map(|(k, _)| proj(curve.point(k)))
        .collect();
    control_points(&mut plot, &cps, proj);
    let km = Marker::hollow(Shape::Diamond, 5.0, INK);
    plot.points(&knots, km.clone());
    plot.legend("knots C(u_{j})", LegendKey::Marker(km));
    plot
}

/// An empty basis panel over the domain with knot ticks and guides.
///
/// Ticks sit at the distinct knots; interior multiplicities above one are
/// shown on the tick, or once in the axis label when all interior knots share it.
pub fn basis_frame(title: &str, kv: &KnotVector, var: &str) -> Plot {
    let (a, b) = kv.domain();
    let knots: Vec<(f64, usize)> = kv.distinct().filter(|(k, _)| *k >= a && *k <= b).collect();
    let interior: Vec<usize> =
        knots.iter().filter(|(k, _)| *k > a && *k < b).map(|(_, m)| *m).collect();
    let common = interior.first().copied().filter(|m| interior.iter().all(|x| x == m));
    let ticks: Vec<(f64, String)> = knots
        .iter()
        .map(|&(k, m)| {
            let on_tick = m > 1 && k > a && k < b && common.is_none();
            (k, if on_tick { format!("{} (×{m})", knot(k)) } else { knot(k) })
        })
        .collect();
    let x_label = match common {
        Some(m) if m > 1 => format!("{var} (ticks at the knots, interior knots ×{m})"),
        _ => format!("{var} (ticks at the knots)"),
    };
    let mut plot = Plot::new(title)
        .x_range(a, b)
        .y_range(-0.06, 1.16)
        .x_ticks(ticks.clone())
        .x_label(&x_label);
    for (k, _) in ticks {
        if k > a && k < b {
            plot.vline(k, Stroke::dashed(GREY, 0.8, "1 3"));
        }
    }
    plot
}

/// `N_{i,p}` over the domain, or `R_{i,p}` when `weights` are given.
pub fn basis_curve(kv: &KnotVector, i: usize, weights: Option<&[f64]>) -> Vec<[f64; 2]> {
    let p = kv.degree();
    let n = kv.num_control_points();
    params(kv)
        .into_iter()
        .map(|u| {
            let ni = basis_recursive(i, p, u, kv);
            let v = match weights {
                None => ni,
                Some(w) => {
                    let den: f64 = (0..n).map(|j| basis_recursive(j, p, u, kv) * w[j]).sum();
                    if den > 0.0 {
                        ni * w[i] / den
                    } else {
                        0.0
                    }
                }
            };
            [u, v]
        })
        .collect()
}

/// Every `N_{i,p}` (solid, coloured like its control point), and every
/// `R_{i,p}` (dashed) when some weight differs from 1.
pub fn basis_panel(title: &str, kv: &KnotVector, weights: Option<&[f64]>, var: &str) -> Plot {
    let mut plot = basis_frame(title, kv, var);
    let p = kv.degree();
    let rational = weights.filter(|w| w.iter().any(|&x| x != 1.0));
    for i in 0..kv.num_control_points() {
        let color = palette(i);
        let n = basis_curve(kv, i, None);
        plot.polyline(&n, Stroke::solid(color, 1.8));
        if let Some(w) = rational {
            plot.polyline(&basis_curve(kv, i, Some(w)), Stroke::dashed(color, 1.6, "5 3"));
        }
        if let Some(peak) = n.iter().copied().max_by(|a, b| a[1].total_cmp(&b[1])) {
            plot.label(
                peak,
                &format!("{i}"),
                TextStyle::new(color, 11.0).anchor(Anchor::Middle).offset(0.0, -5.0),
            );
        }
    }
    let key = |s: Stroke| LegendKey::Line(s);
    plot.legend(&format!("N_{{i,{p}}}({var})"), key(Stroke::solid(INK, 1.8)));
    if rational.is_some() {
        plot.legend(&format!("R_{{i,{p}}}({var})"), key(Stroke::dashed(INK, 1.6, "5 3")));
    }
    plot.legend("knot", key(Stroke::dashed(GREY, 0.8, "1 3")));
    plot.legend("i at each peak, coloured", LegendKey::Text);
    plot.legend("like P_{i}", LegendKey::Text);
    plot
}

/// A knot value for a tick label: short, exact where it is a simple decimal.
pub fn knot(v: f64) -> String {
    for d in 0..=3 {
        let s = format!("{v:.d$}");
        if s.parse::<f64>().is_ok_and(|x| (x - v).abs() <= 1e-12 * v.abs().max(1.0)) {
            return s;
        }
    }
    format!("{v:.3}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use armature::curve::NurbsCurve2;

    #[test]
    fn knot_labels_are_short() {
        assert_eq!(knot(4.0), "4");
        assert_eq!(knot(0.25), "0.25");
        assert_eq!(knot(1.0 / 3.0), "0.333");
    }

    #[test]
    fn the_figure_draws_the_curve_and_its_basis() {
        let pts = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 2.0),
            DVec2::new(3.0, 2.0),
            DVec2::new(4.0, 0.0),
        ];
        let c = NurbsCurve2::new(
            2,
            vec![0., 0., 0., 0.5, 1., 1., 1.],
            pts,
            Some(vec![1.0, 2.0, 1.0, 1.0]),
        )
        .unwrap();
        let svg = curve_figure(&c, "demo <curve>");
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("<title>demo &lt;curve&gt;</title>"));
        assert_eq!(svg.matches("<g id=\"panel").count(), 2);
        // Control points P_0..P_3 are labelled, and the rational basis is drawn dashed.
        for i in 0..4 {
            assert!(svg.contains(&format!(">{i}</tspan>")), "P_{i}");
        }
        assert!(svg.contains("stroke-dasharray=\"5 3\""));
        assert!(!svg.contains("NaN"));
        let plain = NurbsCurve2::clamped_uniform(2, c.to_control_points()).unwrap();
        assert!(!curve_figure(&plain, "plain").contains("stroke-dasharray=\"5 3\""));
    }
}
