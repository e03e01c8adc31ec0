//! Placeholder.
/// Placeholder.
#[derive(Debug)]
pub struct ShallowBoundary;
/// Placeholder.
#[derive(Debug)]
pub struct ShallowOptions;
/// Placeholder.
#[derive(Debug)]
pub struct ShallowStep;
/// Placeholder.
#[derive(Debug)]
pub struct ShallowWater;
/// Placeholder.
pub fn ritter_dam_break() {}
