//! Placeholder, replaced by the model's implementation.
/// Placeholder.
#[derive(Debug)]
pub struct Gerstner;
/// Placeholder.
#[derive(Debug)]
pub struct GerstnerWave;
/// Placeholder.
#[derive(Debug)]
pub struct Steepness;
