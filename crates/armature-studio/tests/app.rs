//! The studio window: tabs switch editors; the wgpu renderer draws a frame.

use armature_studio::{StudioApp, Tab};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;

#[test]
fn tabs_switch_between_the_editors() {
    let mut harness = Harness::new_eframe(|cc| StudioApp::new(cc));
    harness.run();
    assert_eq!(harness.state().tab, Tab::Curve);
    harness.get_by_label("Surface editor").click();
    harness.run();
    assert_eq!(harness.state().tab, Tab::Surface);
    harness.get_by_label("Curve editor").click();
    harness.run();
    assert_eq!(harness.state().tab, Tab::Curve);
    // The readout has seen frames by now.
    assert!(harness.state().frame_times.median_and_max_ms().is_some());
}

#[test]
fn the_wgpu_renderer_draws_the_window() {
    let mut harness =
        Harness::builder().with_size(egui::vec2(800.0, 500.0)).wgpu().build_eframe(|cc| {
            assert!(cc.wgpu_render_state.is_some(), "kittest's wgpu renderer gives a render state");
            StudioApp::new(cc)
        });
    harness.run();
    let image = harness.render().expect("the software adapter renders");
    assert_eq!((image.width(), image.height()), (800, 500));
    // Not a blank frame: the tab bar's text makes pixels of more than one colour.
    let first = image.get_pixel(0, 0);
    assert!(image.pixels().any(|p| p != first));
}

#[test]
fn the_page_state_mirrors_both_editors() {
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_eframe(|cc| StudioApp::new(cc));
    harness.run();
    let state = harness.state().page_state();
    assert_eq!(state["tab"], "curve");
    let points = state["curve"]["points"].as_array().unwrap();
    let control = state["curve"]["description"]["control_points"].as_array().unwrap();
    assert_eq!(points.len(), control.len());
    assert!(points.iter().all(|p| p[0].as_f64().unwrap() > 0.0 && p[1].as_f64().unwrap() > 30.0));
    // Clicking where the page says the surface tab is opens the surface editor.
    let tab = &state["tabs"]["surface"];
    let at = egui::pos2(tab[0].as_f64().unwrap() as f32, tab[1].as_f64().unwrap() as f32);
    harness.hover_at(at);
    harness.run();
    harness.event(egui::Event::PointerButton {
        pos: at,
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: egui::Modifiers::NONE,
    });
    harness.event(egui::Event::PointerButton {
        pos: at,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    });
    harness.run();
    let state = harness.state().page_state();
    assert_eq!(state["tab"], "surface");
    assert!(state["surface"]["triangles"].as_u64().unwrap() > 0);
}
