//! SVG plots for armature, by hand and std-only: [`plot`] is the plot builder
//! (panels in data coordinates, stacked into a figure), [`curve`] the figure of
//! a curve with its basis functions. The `armature gallery` and the studio's
//! SVG export both draw with it, so a curve looks the same in both.

pub mod curve;
pub mod plot;

pub use curve::curve_figure;
