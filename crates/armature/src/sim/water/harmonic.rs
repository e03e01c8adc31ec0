//! Placeholder, replaced by the model's implementation.
/// Placeholder.
#[derive(Debug)]
pub struct Harmonic;
/// Placeholder.
#[derive(Debug)]
pub struct HarmonicMap;
