//! The basis plot: every `N_{i,p}(u)` over the domain (or the rational
//! `R_{i,p}(u)`), recomputed each frame from the document; the `p + 1`
//! functions of the span under the cursor's parameter highlighted.

use super::view::{palette, params};
use super::CurveEditor;
use armature::curve::basis_funs;
use egui_plot::{Line, LineStyle, Plot, VLine};

/// Basis samples per knot span.
const SAMPLES_PER_SPAN: usize = 40;

/// The basis functions sampled at `us`: `values[i][k]` is `N_{i,p}(us[k])`,
/// or `R_{i,p}(us[k]) = N_{i,p} w_i / Σ_j N_{j,p} w_j` when `rational`.
/// Uses the library's triangular scheme ([`basis_funs`], The NURBS Book A2.2)
/// on each sample's span.
#[must_use]
pub fn sample_basis(
    knots: &armature::curve::KnotVector,
    weights: &[f64],
    us: &[f64],
    rational: bool,
) -> Vec<Vec<f64>> {
    let p = knots.degree();
    let n = knots.num_control_points();
    let mut values = vec![vec![0.0; us.len()]; n];
    let mut local = vec![0.0; p + 1];
    for (k, &u) in us.iter().enumerate() {
        let span = knots.find_span(u);
        basis_funs(span, u, p, knots.knots(), &mut local);
        let den: f64 =
            if rational { (0..=p).map(|j| local[j] * weights[span - p + j]).sum() } else { 1.0 };
        for j in 0..=p {
            let i = span - p + j;
            let v = if rational { local[j] * weights[i] / den } else { local[j] };
            values[i][k] = if v.is_finite() { v } else { 0.0 };
        }
    }
    values
}

impl CurveEditor {
    /// The basis plot, filling `ui`.
    pub(super) fn basis_ui(&mut self, ui: &mut egui::Ui) {
        let curve = self.doc.curve();
        let kv = curve.knot_vector();
        let p = kv.degree();
        let rational = self.show_rational && self.doc.is_rational();
        let us = params(&self.doc, SAMPLES_PER_SPAN);
        let values = sample_basis(kv, self.doc.weights(), &us, rational);
        let active = self.hover_u.map(|u| {
            let span = kv.find_span(u);
            span - p..=span
        });
        let name = if rational { "R" } else { "N" };
        ui.label(format!(
            "basis functions {name}_i,{p}(u){}",
            match self.hover_u {
                Some(u) => format!(
                    ": at u = {u:.4} the non-zero ones are {name}_{}..{name}_{} (span {})",
                    kv.find_span(u) - p,
                    kv.find_span(u),
                    kv.find_span(u)
                ),
                None => String::new(),
            }
        ));
        let (a, b) = kv.domain();
        let hover_u = self.hover_u;
        let knots: Vec<f64> = kv.distinct().map(|(k, _)| k).collect();
        let response = Plot::new("curve_basis_plot")
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .allow_boxed_zoom(false)
            .allow_double_click_reset(false)
            .show_crosshair(false)
            .default_x_bounds(a, b)
            .default_y_bounds(-0.05, 1.08)
            .show(ui, |plot_ui| {
                for k in &knots {
                    if *k > a && *k < b {
                        plot_ui.vline(
                            VLine::new("knot", *k)
                                .color(egui::Color32::from_gray(200))
                                .style(LineStyle::dotted_dense()),
                        );
                    }
                }
                for (i, v) in values.iter().enumerate() {
                    let highlighted = active.as_ref().is_none_or(|r| r.contains(&i));
                    let color = palette(i);
                    let (color, width) = if highlighted {
                        (color, if active.is_some() { 2.6 } else { 1.8 })
                    } else {
                        (color.gamma_multiply(0.25), 1.2)
                    };
                    let pts: Vec<[f64; 2]> = us.iter().zip(v).map(|(u, y)| [*u, *y]).collect();
                    plot_ui.line(Line::new(format!("{name}{i}"), pts).color(color).width(width));
                }
                if let Some(u) = hover_u {
                    plot_ui.vline(
                        VLine::new("u", u).color(egui::Color32::from_rgb(209, 73, 91)).width(1.5),
                    );
                }
                plot_ui.pointer_coordinate()
            });
        if response.response.hovered() {
            if let Some(c) = response.inner {
                if c.x >= a && c.x <= b {
                    self.hover_u = Some(c.x);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::sample_basis;
    use armature::curve::{basis_recursive, KnotVector};

    #[test]
    fn samples_match_the_recursive_reference_and_partition_unity() {
        let kv = KnotVector::new(3, vec![0., 0., 0., 0., 0.3, 0.5, 0.5, 1., 1., 1., 1.]).unwrap();
        let us: Vec<f64> = (0..=40).map(|k| k as f64 / 40.0).collect();
        let w = vec![1.0, 2.0, 0.5, 1.0, 3.0, 1.0, 1.0];
        let n = sample_basis(&kv, &w, &us, false);
        let r = sample_basis(&kv, &w, &us, true);
        for (k, &u) in us.iter().enumerate() {
            let sum: f64 = (0..7).map(|i| n[i][k]).sum();
            let rsum: f64 = (0..7).map(|i| r[i][k]).sum();
            assert!((sum - 1.0).abs() < 1e-12 && (rsum - 1.0).abs() < 1e-12, "u = {u}");
            for i in 0..7 {
                assert!((n[i][k] - basis_recursive(i, 3, u, &kv)).abs() < 1e-12, "N_{i}({u})");
            }
        }
    }
}
