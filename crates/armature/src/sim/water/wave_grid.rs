//! Placeholder, replaced by the model's implementation.
/// Placeholder.
#[derive(Debug)]
pub struct Boundary;
/// Placeholder.
#[derive(Debug)]
pub struct Pusher;
/// Placeholder.
#[derive(Debug)]
pub struct Rain;
/// Placeholder.
#[derive(Debug)]
pub struct WaveGrid;
/// Placeholder.
#[derive(Debug)]
pub struct WaveGridOptions;
/// Placeholder.
#[derive(Debug)]
pub struct WaveStep;
