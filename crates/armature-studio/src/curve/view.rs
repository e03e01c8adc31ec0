//! The canvas: a pan/zoom view of the curve, its control polygon, control
//! points, weight handle, knot points and curvature comb, with the mouse
//! edits; and the knot line, a strip with one draggable tick per knot.

use super::doc::{CurveDoc, EditError};
use super::{CurveEditor, Drag};
use egui::{Align2, Color32, FontId, PointerButton, Pos2, Rect, Sense, Shape, Stroke, Vec2};
use glam::DVec2;

/// Curve samples drawn per knot span.
const SAMPLES_PER_SPAN: usize = 48;
/// Pick radius of a control point, in points.
pub(super) const PICK: f32 = 9.0;
/// Screen distance of the weight handle from its point at weight 1, in points
/// (the distance grows as the cube root of the weight).
pub(super) const HANDLE_UNIT: f32 = 36.0;
/// Height of the knot line.
pub(super) const KNOT_LINE_H: f32 = 60.0;
/// Longest comb tooth, in points.
const COMB_PX: f64 = 70.0;

/// The colour of control point `i` (and of its basis function): the same
/// palette as the SVG figures (`armature_plot::plot::PALETTE`).
#[must_use]
pub fn palette(i: usize) -> Color32 {
    Color32::from_hex(armature_plot::plot::palette(i)).unwrap_or(Color32::GRAY)
}

/// Model ↔ screen: `screen = rect centre + (p − center) · scale`, y up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// The model point at the centre of the canvas.
    pub center: DVec2,
    /// Points (egui's logical pixels) per model unit.
    pub scale: f64,
    /// Whether the view was fitted to the curve (done on the first frame).
    pub fitted: bool,
}

impl Default for View {
    fn default() -> Self {
        Self { center: DVec2::ZERO, scale: 60.0, fitted: false }
    }
}

impl View {
    /// Where model point `p` lies on a canvas `rect`.
    #[must_use]
    pub fn to_screen(&self, rect: Rect, p: DVec2) -> Pos2 {
        // Far-off points (huge typed coordinates) stay finite on screen.
        const FAR: f64 = 1e6;
        let c = rect.center();
        let d = (p - self.center) * self.scale;
        let (x, y) = (d.x.clamp(-FAR, FAR), d.y.clamp(-FAR, FAR));
        if x.is_nan() || y.is_nan() {
            return c;
        }
        Pos2::new(c.x + x as f32, c.y - y as f32)
    }

    /// The model point under screen position `pos` on a canvas `rect`.
    #[must_use]
    pub fn to_model(&self, rect: Rect, pos: Pos2) -> DVec2 {
        let c = rect.center();
        self.center + DVec2::new(f64::from(pos.x - c.x), f64::from(c.y - pos.y)) / self.scale
    }

    /// A screen displacement as a model displacement (y flips).
    #[must_use]
    pub fn delta_to_model(&self, d: Vec2) -> DVec2 {
        DVec2::new(f64::from(d.x), -f64::from(d.y)) / self.scale
    }

    /// Centres and scales the view so that `points` fill `rect` with a margin.
    pub fn fit(&mut self, rect: Rect, points: &[DVec2]) {
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for p in points {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if !(lo.is_finite() && hi.is_finite()) || rect.width() < 10.0 || rect.height() < 10.0 {
            return;
        }
        let size = (hi - lo).max(DVec2::splat(1e-3));
        let sx = f64::from(rect.width()) * 0.8 / size.x;
        let sy = f64::from(rect.height()) * 0.75 / size.y;
        self.center = (lo + hi) * 0.5;
        self.scale = sx.min(sy).clamp(1e-3, 1e6);
        self.fitted = true;
    }

    /// Zooms by `factor` keeping the model point under `pos` in place.
    pub fn zoom_at(&mut self, rect: Rect, pos: Pos2, factor: f64) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        let anchor = self.to_model(rect, pos);
        self.scale = (self.scale * factor).clamp(1e-3, 1e6);
        let after = self.to_model(rect, pos);
        self.center += anchor - after;
    }
}

/// Distance from `p` to the segment `a b`.
fn segment_distance(p: Pos2, a: Pos2, b: Pos2) -> f32 {
    let ab = b - a;
    let len2 = ab.length_sq();
    let t = if len2 > 0.0 { ((p - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).length()
}

/// Curve parameters to draw: evenly spaced per span, every knot included.
pub(super) fn params(doc: &CurveDoc, per_span: usize) -> Vec<f64> {
    let kv = doc.curve().knot_vector();
    let (a, b) = kv.domain();
    let breaks: Vec<f64> = kv.distinct().map(|(k, _)| k).filter(|k| *k >= a && *k <= b).collect();
    let mut us = Vec::with_capacity(breaks.len() * per_span + 1);
    for w in breaks.windows(2) {
        for k in 0..per_span {
            us.push(w[0] + (w[1] - w[0]) * k as f64 / per_span as f64);
        }
    }
    us.push(b);
    us
}

impl CurveEditor {
    /// The weight handle of point `i`: up and to the right, farther for a larger weight.
    pub(super) fn weight_handle(&self, i: usize) -> Option<Pos2> {
        let p = *self.cp_screen.get(i)?;
        let w = *self.doc.weights().get(i)?;
        let d = HANDLE_UNIT * (w as f32).cbrt();
        Some(p + Vec2::new(1.0, -1.0).normalized() * d)
    }

    /// The canvas: draws the curve and handles the pointer.
    pub(super) fn canvas_ui(&mut self, ui: &mut egui::Ui) {
        let size = ui.available_size() - Vec2::new(0.0, KNOT_LINE_H + ui.spacing().item_spacing.y);
        let (resp, painter) =
            ui.allocate_painter(size.max(Vec2::splat(20.0)), Sense::click_and_drag());
        let rect = resp.rect;
        self.canvas_rect = rect;
        if !self.view.fitted {
            self.view.fit(rect, self.doc.points());
        }
        painter.rect_filled(rect, 0.0, Color32::from_gray(252));
        self.cp_screen = self.doc.points().iter().map(|p| self.view.to_screen(rect, *p)).collect();

        let pointer = resp.hover_pos();
        let hovered_point = pointer.and_then(|pos| self.point_at(pos));
        let on_handle = pointer.zip(self.selected).and_then(|(pos, i)| {
            self.weight_handle(i).filter(|h| h.distance(pos) <= PICK).map(|_| i)
        });

        // Pointer: drags.
        let origin = ui.input(|i| i.pointer.press_origin());
        if resp.drag_started_by(PointerButton::Primary) {
            if let Some(o) = origin {
                let handle = self
                    .selected
                    .filter(|&i| self.weight_handle(i).is_some_and(|h| h.distance(o) <= PICK));
                self.drag = Some(match (handle, self.point_at(o)) {
                    (Some(i), _) => Drag::Weight(i),
                    (None, Some(i)) => {
                        self.selected = Some(i);
                        Drag::Point { index: i, from: self.doc.points()[i] }
                    }
                    (None, None) => Drag::Pan { center: self.view.center },
                });
                self.drag_before = Some(self.doc.clone());
            }
        } else if resp.drag_started_by(PointerButton::Secondary)
            || resp.drag_started_by(PointerButton::Middle)
        {
            self.drag = Some(Drag::Pan { center: self.view.center });
            self.drag_before = None;
        }
        if resp.dragged() {
            if let (Some(drag), Some(o), Some(now)) =
                (self.drag, origin, resp.interact_pointer_pos())
            {
                let delta = now - o;
                match drag {
                    Drag::Point { index, from } => {
                        let to = from + self.view.delta_to_model(delta);
                        if self.doc.points().get(index).is_some_and(|p| *p != to) {
                            self.apply_live(|d| d.move_point(index, to));
                        }
                    }
                    Drag::Weight(i) => {
                        let d = self.cp_screen.get(i).map_or(0.0, |p| now.distance(*p));
                        let w = f64::from(d / HANDLE_UNIT).powi(3);
                        if self.doc.weights().get(i).is_some_and(|x| *x != w) {
                            self.apply_live(|doc| doc.set_weight(i, w));
                        }
                    }
                    Drag::Pan { center } => {
                        self.view.center = center - self.view.delta_to_model(delta);
                    }
                    Drag::Knot { .. } => {}
                }
            }
        }
        if resp.drag_stopped() {
            self.finish_drag();
        }

        // Clicks: select, add, insert, delete.
        if resp.clicked() {
            if let Some(pos) = resp.interact_pointer_pos() {
                let modifiers = ui.input(|i| i.modifiers);
                if let Some(i) = self.point_at(pos) {
                    self.selected = Some(i);
                } else if modifiers.shift || modifiers.command {
                    match self.segment_at(pos) {
                        Some(i) => {
                            let at = self.view.to_model(rect, pos);
                            if self.edit(|d| d.insert_point(i, at)) {
                                self.selected = Some(i + 1);
                                self.status(format!("inserted a point between P{i} and P{}", i + 1));
                            }
                        }
                        None => self.status(
                            "shift-click on a segment of the control polygon to insert a point there",
                        ),
                    }
                } else {
                    let at = self.view.to_model(rect, pos);
                    if self.edit(|d| d.add_point(at)) {
                        self.selected = Some(self.doc.points().len() - 1);
                        self.status(format!("added P{}", self.doc.points().len() - 1));
                    }
                }
            }
        }
        if resp.secondary_clicked() {
            if let Some(i) = resp.interact_pointer_pos().and_then(|pos| self.point_at(pos)) {
                self.delete_point(i);
            }
        }

        // Zoom with the wheel or a pinch, around the pointer.
        if let Some(pos) = pointer {
            let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            let factor = f64::from(zoom) * (f64::from(scroll) * 0.002).exp();
            if factor != 1.0 {
                self.view.zoom_at(rect, pos, factor);
            }
        }
        // The transform may have changed: draw with the final one.
        self.cp_screen = self.doc.points().iter().map(|p| self.view.to_screen(rect, *p)).collect();

        // The parameter under the cursor: the closest point of the curve.
        if let Some(pos) = pointer {
            let hit = self.doc.curve().closest_point(self.view.to_model(rect, pos));
            self.hover_u = hit.u.is_finite().then_some(hit.u);
        }

        self.paint_canvas(&painter, rect, hovered_point, on_handle);
    }

    /// Applies a drag step: the document changes, the history records at the drag's end.
    fn apply_live(&mut self, f: impl FnOnce(&mut CurveDoc) -> Result<(), EditError>) {
        if let Err(e) = f(&mut self.doc) {
            self.refuse(&e);
        } else {
            self.desc_stale = true;
        }
    }

    /// Ends a drag: records the state before it, once, if it changed anything.
    pub(super) fn finish_drag(&mut self) {
        if let Some(before) = self.drag_before.take() {
            if self.history.record_change(before, &self.doc) {
                self.desc_stale = true;
                match self.drag {
                    Some(Drag::Point { index, .. }) => self.status(format!("moved P{index}")),
                    Some(Drag::Weight(i)) => {
                        let w = self.doc.weights().get(i).copied().unwrap_or(f64::NAN);
                        self.status(format!("w{i} = {w:.4}"));
                    }
                    Some(Drag::Knot { index, .. }) => {
                        let u = self.doc.knots().get(index).copied().unwrap_or(f64::NAN);
                        self.status(format!("u{index} = {u:.4}"));
                    }
                    _ => {}
                }
            }
        }
        self.drag = None;
    }

    /// The control point under `pos`, the nearest within [`PICK`].
    fn point_at(&self, pos: Pos2) -> Option<usize> {
        self.cp_screen
            .iter()
            .enumerate()
            .map(|(i, p)| (i, p.distance(pos)))
            .filter(|(_, d)| *d <= PICK)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    /// The control-polygon segment `P_i P_{i+1}` within 8 points of `pos`.
    fn segment_at(&self, pos: Pos2) -> Option<usize> {
        self.cp_screen
            .windows(2)
            .enumerate()
            .map(|(i, w)| (i, segment_distance(pos, w[0], w[1])))
            .filter(|(_, d)| *d <= 8.0)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    fn paint_canvas(
        &self,
        painter: &egui::Painter,
        rect: Rect,
        hovered_point: Option<usize>,
        on_handle: Option<usize>,
    ) {
        let painter = painter.with_clip_rect(rect);
        let view = self.view;
        let curve = self.doc.curve();
        let to = |p: DVec2| view.to_screen(rect, p);
        // Axes through the origin, faint.
        let o = to(DVec2::ZERO);
        let axis = Stroke::new(1.0, Color32::from_gray(225));
        painter.line_segment([Pos2::new(rect.left(), o.y), Pos2::new(rect.right(), o.y)], axis);
        painter.line_segment([Pos2::new(o.x, rect.top()), Pos2::new(o.x, rect.bottom())], axis);

        // Control polygon.
        let grey = Color32::from_gray(140);
        painter.extend(Shape::dashed_line(&self.cp_screen, Stroke::new(1.2, grey), 6.0, 4.0));

        // Curvature comb.
        let us = params(&self.doc, SAMPLES_PER_SPAN);
        if self.show_comb {
            let mut teeth = Vec::with_capacity(us.len());
            for &u in &us {
                let d = curve.derivatives(u, 2);
                let (c, d1, d2) = (d[0], d[1], d[2]);
                let speed = d1.length();
                if speed > 1e-12 {
                    let kappa = d1.perp_dot(d2) / (speed * speed * speed);
                    let normal = d1.perp() / speed;
                    teeth.push((c, normal * kappa));
                }
            }
            let max = teeth.iter().map(|(_, v)| v.length()).fold(0.0, f64::max);
            if max > 0.0 && max.is_finite() {
                let k = COMB_PX / view.scale / max;
                let comb = Color32::from_rgba_unmultiplied(46, 134, 171, 150);
                let mut envelope = Vec::with_capacity(teeth.len());
                for (c, v) in &teeth {
                    let tip = to(*c - *v * k);
                    painter.line_segment([to(*c), tip], Stroke::new(0.8, comb));
                    envelope.push(tip);
                }
                painter.add(Shape::line(envelope, Stroke::new(1.2, comb)));
            }
        }

        // The curve.
        let line: Vec<Pos2> = us.iter().map(|&u| to(curve.point(u))).collect();
        painter.add(Shape::line(line, Stroke::new(2.4, Color32::from_rgb(32, 33, 36))));

        // Knot points C(u_j) at the distinct knots of the domain.
        if self.show_knot_points {
            let (a, b) = curve.domain();
            for (k, _) in curve.knot_vector().distinct() {
                if k >= a && k <= b {
                    let p = to(curve.point(k));
                    let s = 4.5;
                    let diamond = vec![
                        p + Vec2::new(0.0, -s),
                        p + Vec2::new(s, 0.0),
                        p + Vec2::new(0.0, s),
                        p + Vec2::new(-s, 0.0),
                    ];
                    painter.add(Shape::closed_line(diamond, Stroke::new(1.3, Color32::BLACK)));
                }
            }
        }

        // Control points, labels, the selected point's weight handle.
        for (i, p) in self.cp_screen.iter().enumerate() {
            let color = palette(i);
            let hot = hovered_point == Some(i)
                || matches!(self.drag, Some(Drag::Point { index, .. }) if index == i);
            let r = if hot { 7.0 } else { 5.0 };
            painter.circle_filled(*p, r, color);
            if self.selected == Some(i) {
                painter.circle_stroke(*p, r + 2.5, Stroke::new(1.5, Color32::BLACK));
            }
            painter.text(
                *p + Vec2::new(8.0, -8.0),
                Align2::LEFT_BOTTOM,
                format!("P{i}"),
                FontId::proportional(12.0),
                color,
            );
        }
        if let Some(i) = self.selected {
            if let Some(h) = self.weight_handle(i) {
                let p = self.cp_screen[i];
                painter.line_segment([p, h], Stroke::new(1.0, Color32::from_gray(90)));
                let hot = on_handle == Some(i) || self.drag == Some(Drag::Weight(i));
                let s = if hot { 6.0 } else { 4.5 };
                painter.rect_filled(
                    Rect::from_center_size(h, Vec2::splat(2.0 * s)),
                    1.0,
                    palette(i),
                );
                painter.text(
                    h + Vec2::new(8.0, 0.0),
                    Align2::LEFT_CENTER,
                    format!("w{i} = {:.3}", self.doc.weights()[i]),
                    FontId::proportional(12.0),
                    Color32::from_gray(60),
                );
            }
        }

        // The point under the cursor.
        if let Some(u) = self.hover_u {
            let c = to(curve.point(u));
            painter.circle_stroke(c, 5.0, Stroke::new(1.5, Color32::from_rgb(209, 73, 91)));
            painter.text(
                c + Vec2::new(8.0, 10.0),
                Align2::LEFT_TOP,
                format!("u = {u:.4}"),
                FontId::proportional(12.0),
                Color32::from_rgb(209, 73, 91),
            );
        }
    }

    /// The knot line: the full knot range, the domain drawn bold, one tick
    /// per knot (repeated knots stacked), ticks dragged along the line.
    pub(super) fn knot_line_ui(&mut self, ui: &mut egui::Ui) {
        let size = Vec2::new(ui.available_width(), KNOT_LINE_H);
        let (resp, painter) = ui.allocate_painter(size, Sense::click_and_drag());
        let rect = resp.rect;
        painter.rect_filled(rect, 0.0, Color32::from_gray(245));
        let knots = self.doc.knots().to_vec();
        let (k0, k1) = (knots[0], knots[knots.len() - 1]);
        let left = rect.left() + 24.0;
        let width = (rect.width() - 48.0).max(1.0);
        let span = (k1 - k0).max(1e-12);
        let x_of = |u: f64| left + ((u - k0) / span) as f32 * width;
        let u_of = |x: f32| k0 + f64::from((x - left) / width) * span;
        let base = rect.bottom() - 14.0;
        // Tick positions: repeated knots stack upwards.
        self.knot_screen = Vec::with_capacity(knots.len());
        for (i, &k) in knots.iter().enumerate() {
            let occurrence = knots[..i].iter().rev().take_while(|&&v| v == k).count();
            self.knot_screen.push(Pos2::new(x_of(k), base - 8.0 * occurrence as f32));
        }

        let pointer = resp.hover_pos();
        let tick_at = |pos: Pos2, ticks: &[Pos2]| {
            ticks
                .iter()
                .enumerate()
                .map(|(i, t)| (i, t.distance(pos)))
                .filter(|(_, d)| *d <= 6.0)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(i, _)| i)
        };
        let origin = ui.input(|i| i.pointer.press_origin());
        if resp.drag_started_by(PointerButton::Primary) {
            if let Some(i) = origin.and_then(|o| tick_at(o, &self.knot_screen)) {
                self.drag = Some(Drag::Knot { index: i, from: knots[i] });
                self.drag_before = Some(self.doc.clone());
            }
        }
        if resp.dragged() {
            if let (Some(Drag::Knot { index, from }), Some(o), Some(now)) =
                (self.drag, origin, resp.interact_pointer_pos())
            {
                let value = from + f64::from((now.x - o.x) / width) * span;
                if self.doc.knots().get(index).is_some_and(|k| *k != value) {
                    if let Err(e) = self.doc.set_knot(index, value) {
                        self.refuse(&e);
                    } else {
                        self.desc_stale = true;
                    }
                }
            }
        }
        if resp.drag_stopped() {
            self.finish_drag();
        }
        if resp.double_clicked() {
            if let Some(pos) = resp.interact_pointer_pos() {
                let u = u_of(pos.x);
                if self.edit(|d| d.insert_knot(u)) {
                    self.status(format!(
                        "inserted the knot u = {u:.4} (the curve keeps its shape)"
                    ));
                }
            }
        }
        if let Some(pos) = pointer {
            let (a, b) = self.doc.curve().domain();
            let u = u_of(pos.x);
            if u >= a && u <= b {
                self.hover_u = Some(u);
            }
        }

        // Draw: the range, the domain, ticks with their values.
        let ink = Color32::from_rgb(32, 33, 36);
        painter.line_segment(
            [Pos2::new(left, base), Pos2::new(left + width, base)],
            Stroke::new(1.0, Color32::from_gray(160)),
        );
        let (a, b) = self.doc.curve().domain();
        painter.line_segment(
            [Pos2::new(x_of(a), base), Pos2::new(x_of(b), base)],
            Stroke::new(3.0, ink),
        );
        let hovered = pointer.and_then(|p| tick_at(p, &self.knot_screen));
        for (i, t) in self.knot_screen.iter().enumerate() {
            let dragging = matches!(self.drag, Some(Drag::Knot { index, .. }) if index == i);
            let hot = dragging || hovered == Some(i);
            let s = if hot { 5.5 } else { 4.0 };
            let tri = vec![
                *t + Vec2::new(0.0, -s),
                *t + Vec2::new(s, s * 0.8),
                *t + Vec2::new(-s, s * 0.8),
            ];
            let color = if hot { Color32::from_rgb(209, 73, 91) } else { ink };
            painter.add(Shape::convex_polygon(tri, color, Stroke::NONE));
        }
        for (k, m) in self.doc.curve().knot_vector().distinct() {
            let text = if m > 1 { format!("{k:.3}×{m}") } else { format!("{k:.3}") };
            painter.text(
                Pos2::new(x_of(k), base + 3.0),
                Align2::CENTER_TOP,
                text,
                FontId::proportional(9.5),
                Color32::from_gray(90),
            );
        }
        painter.text(
            Pos2::new(rect.center().x, rect.top() + 3.0),
            Align2::CENTER_TOP,
            "knot line: drag a tick to move a knot, double-click to insert one",
            FontId::proportional(10.5),
            Color32::from_gray(110),
        );
        if let Some(u) = self.hover_u {
            let x = x_of(u);
            painter.line_segment(
                [Pos2::new(x, rect.top() + 16.0), Pos2::new(x, base)],
                Stroke::new(1.0, Color32::from_rgb(209, 73, 91)),
            );
        }
    }
}
