//! The armature studio: an interactive NURBS editor.
//!
//! Two editors share one window:
//!
//! * [`curve`] — a 2-D NURBS curve: control points, weights, degree and knot
//!   vector edited with the mouse or numerically, with the basis functions
//!   plotted live below the curve;
//! * [`surface`] — a 3-D NURBS surface: a lit, shaded mesh from armature's
//!   one tessellator, drawn by a wgpu paint callback, with its control net,
//!   picking and dragging of control points, knot, degree and LOD controls.
//!
//! Every edit goes through armature's validating constructors: an edit the
//! library refuses is not applied, and the reason is shown in the editor.
//! Both editors keep an undo history ([`history::History`]) and save and load
//! the same JSON descriptions that the `armature` command reads.
//!
//! The same [`StudioApp`] runs on the desktop (`cargo run --release -p
//! armature-studio`) and in the browser (wasm32, see `web/README.md`).

pub mod app;
pub mod curve;
pub mod files;
pub mod history;
pub mod surface;
#[cfg(target_arch = "wasm32")]
mod web;

pub use app::{StudioApp, Tab};
