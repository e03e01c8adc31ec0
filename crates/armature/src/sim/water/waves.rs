//! Placeholder, replaced by the model's implementation.
/// Placeholder.
#[derive(Debug)]
pub struct CircularWave;
/// Placeholder.
#[derive(Debug)]
pub struct Envelope;
/// Placeholder.
#[derive(Debug)]
pub struct ParallelWave;
/// Placeholder.
#[derive(Debug)]
pub struct WaveTrains;
