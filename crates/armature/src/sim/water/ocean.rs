//! Placeholder, replaced by the model's implementation.
/// Placeholder.
#[derive(Debug)]
pub struct Ocean;
/// Placeholder.
#[derive(Debug)]
pub struct OceanOptions;
/// Placeholder.
#[derive(Debug)]
pub struct Spectrum;
