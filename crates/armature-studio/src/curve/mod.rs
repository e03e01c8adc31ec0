//! The 2-D curve editor (placeholder until the editor lands).

/// The curve editor.
#[derive(Default)]
pub struct CurveEditor {}

impl CurveEditor {
    /// A new editor on the default curve.
    #[must_use]
    pub fn new() -> Self {
        Self {}
    }

    /// Draws the editor into the rest of the window.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        egui::CentralPanel::default().show(ui, |ui| {
            ui.label("curve editor");
        });
    }
}
