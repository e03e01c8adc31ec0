//! The controls panel: undo/redo, degree, presets, knot insertion, toggles,
//! control points and weights, the knot list, files, the description box.

use super::doc::KnotPreset;
use super::CurveEditor;
use egui::{DragValue, RichText, TextEdit};

impl CurveEditor {
    /// The controls, in a scroll area.
    pub(super) fn panel_ui(&mut self, ui: &mut egui::Ui) {
        egui::ScrollArea::vertical().auto_shrink(false).show(ui, |ui| {
            ui.horizontal(|ui| {
                if ui.add_enabled(self.history.can_undo(), egui::Button::new("Undo")).clicked() {
                    self.undo();
                }
                if ui.add_enabled(self.history.can_redo(), egui::Button::new("Redo")).clicked() {
                    self.redo();
                }
                ui.weak("Ctrl+Z / Ctrl+Shift+Z");
            });
            ui.separator();

            ui.horizontal(|ui| {
                ui.label(format!("degree {}", self.doc.degree()));
                if ui.button("degree −").clicked() {
                    let p = self.doc.degree().saturating_sub(1);
                    if self.edit(|d| d.set_degree(p)) {
                        self.status(format!("degree {p}"));
                    }
                }
                if ui.button("degree +").clicked() {
                    let p = self.doc.degree() + 1;
                    if self.edit(|d| d.set_degree(p)) {
                        self.status(format!("degree {p}"));
                    }
                }
            });
            ui.label(format!(
                "{} control points, {} knots, domain [{:.3}, {:.3}]",
                self.doc.points().len(),
                self.doc.knots().len(),
                self.doc.curve().domain().0,
                self.doc.curve().domain().1
            ));
            ui.horizontal_wrapped(|ui| {
                ui.label("knots:");
                for preset in KnotPreset::ALL {
                    let on = self.doc.preset() == preset;
                    if ui.selectable_label(on, preset.label()).clicked()
                        && self.edit(|d| d.apply_preset(preset))
                    {
                        self.status(format!("knots: {}", preset.label()));
                    }
                }
            });
            ui.horizontal(|ui| {
                ui.add(
                    DragValue::new(&mut self.insert_u).speed(0.005).max_decimals(4).prefix("u = "),
                );
                if ui.button("insert knot at u").clicked() {
                    let u = self.insert_u;
                    if self.edit(|d| d.insert_knot(u)) {
                        self.status(format!(
                            "inserted the knot u = {u} (the curve keeps its shape)"
                        ));
                    }
                }
            });
            ui.horizontal_wrapped(|ui| {
                ui.checkbox(&mut self.show_comb, "curvature comb");
                ui.checkbox(&mut self.show_knot_points, "knot points");
                ui.checkbox(&mut self.show_rational, "rational basis R");
            });
            if ui.button("Fit view").clicked() {
                self.view.fitted = false;
            }
            ui.weak(
                "Drag points to move them, the square handle to weight the selected one. \
                 Click empty canvas: add a point at the end; shift-click a polygon segment: \
                 insert one; right-click or Delete: delete. Wheel: zoom; drag empty canvas: pan.",
            );
            ui.separator();

            egui::CollapsingHeader::new("Control points and weights").default_open(true).show(
                ui,
                |ui| {
                    egui::Grid::new("curve_points").num_columns(4).striped(true).show(ui, |ui| {
                        for i in 0..self.doc.points().len() {
                            let mut p = self.doc.points()[i];
                            let mut w = self.doc.weights()[i];
                            let label =
                                ui.selectable_label(self.selected == Some(i), format!("P{i}"));
                            if label.clicked() {
                                self.selected = Some(i);
                            }
                            let rx = ui.add(
                                DragValue::new(&mut p.x).speed(0.01).max_decimals(4).prefix("x "),
                            );
                            let ry = ui.add(
                                DragValue::new(&mut p.y).speed(0.01).max_decimals(4).prefix("y "),
                            );
                            let rw = ui.add(
                                DragValue::new(&mut w).speed(0.01).max_decimals(4).prefix("w "),
                            );
                            if (rx.changed() || ry.changed()) && p != self.doc.points()[i] {
                                self.field_edit(|d| d.move_point(i, p));
                            }
                            if rw.changed() && w != self.doc.weights()[i] {
                                self.field_edit(|d| d.set_weight(i, w));
                            }
                            for r in [&rx, &ry, &rw] {
                                if r.drag_stopped() || r.lost_focus() {
                                    self.finish_field_edit();
                                }
                            }
                            ui.end_row();
                        }
                    });
                },
            );
            egui::CollapsingHeader::new("Knot vector").default_open(true).show(ui, |ui| {
                ui.horizontal_wrapped(|ui| {
                    for i in 0..self.doc.knots().len() {
                        let mut k = self.doc.knots()[i];
                        let r = ui.add(
                            DragValue::new(&mut k)
                                .speed(0.002)
                                .max_decimals(4)
                                .prefix(format!("u{i} ")),
                        );
                        if r.changed() && k != self.doc.knots()[i] {
                            self.field_edit(|d| d.set_knot(i, k));
                        }
                        if r.drag_stopped() || r.lost_focus() {
                            self.finish_field_edit();
                        }
                    }
                });
            });
            ui.separator();

            ui.label(RichText::new("Files").strong());
            ui.horizontal(|ui| {
                let l = ui.label("file");
                ui.add(TextEdit::singleline(&mut self.file_name).desired_width(150.0))
                    .labelled_by(l.id);
                if ui.button("Save").clicked() {
                    self.save_file();
                }
                if ui.button("Load").clicked() {
                    self.load_file();
                }
            });
            ui.horizontal(|ui| {
                let l = ui.label("svg");
                ui.add(TextEdit::singleline(&mut self.svg_name).desired_width(150.0))
                    .labelled_by(l.id);
                if ui.button("Export SVG").clicked() {
                    let name = self.svg_name.clone();
                    self.export_svg(&name);
                }
            });
            let l = ui.label("description (JSON, as the armature command reads it):");
            if self.desc_stale && !self.desc_edited {
                self.desc_text = self.doc.description_json();
                self.desc_stale = false;
            }
            let r = ui
                .add(
                    TextEdit::multiline(&mut self.desc_text)
                        .code_editor()
                        .desired_rows(8)
                        .desired_width(f32::INFINITY),
                )
                .labelled_by(l.id);
            if r.changed() {
                self.desc_edited = true;
            }
            ui.horizontal(|ui| {
                if ui.button("Apply description").clicked() {
                    let text = self.desc_text.clone();
                    self.load_json(&text);
                }
                if ui.add_enabled(self.desc_edited, egui::Button::new("Revert text")).clicked() {
                    self.desc_edited = false;
                    self.desc_stale = true;
                }
            });
        });
    }
}
