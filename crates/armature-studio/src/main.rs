//! The armature studio on the desktop: `cargo run --release -p armature-studio`.

fn main() -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("armature studio")
            .with_inner_size([1280.0, 800.0])
            .with_min_inner_size([640.0, 400.0]),
        ..Default::default()
    };
    eframe::run_native(
        "armature studio",
        options,
        Box::new(|cc| Ok(Box::new(armature_studio::StudioApp::new(cc)))),
    )
}
