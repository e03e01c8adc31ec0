//! The 3-D surface editor (placeholder until the editor lands).

/// The surface editor.
pub struct SurfaceEditor {
    has_gpu: bool,
}

impl SurfaceEditor {
    /// A new editor on the default surface, drawing with `render_state`.
    #[must_use]
    pub fn new(render_state: Option<&egui_wgpu::RenderState>) -> Self {
        Self { has_gpu: render_state.is_some() }
    }

    /// Draws the editor into the rest of the window.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        egui::CentralPanel::default().show(ui, |ui| {
            ui.label(if self.has_gpu { "surface editor" } else { "surface editor (no GPU)" });
        });
    }
}
