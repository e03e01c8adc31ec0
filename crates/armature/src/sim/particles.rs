//! The particle state of a simulation, structure of arrays.

use crate::error::SimError;
use crate::limits::{LimitError, Limits};
use glam::Vec3;

/// Particles as a structure of arrays: positions, positions at the start of
/// the current substep, velocities and inverse masses, one entry each per
/// particle.
///
/// A mass of 0 is stored as an inverse mass of 0 and pins the particle: the
/// solver never moves it (the caller may, with
/// [`Solver::move_pinned`](crate::sim::Solver::move_pinned)). Constructors
/// validate once (finite positions, finite non-negative masses, the
/// [`Limits::max_particles`] bound); the setters check what they change, so a
/// validated state stays valid.
///
/// ```
/// use armature::sim::Particles;
/// use glam::Vec3;
/// let p = Particles::new(&[Vec3::ZERO, Vec3::X], &[0.0, 2.0])?;
/// assert_eq!(p.inv_mass(), &[0.0, 0.5]);
/// assert!(p.is_pinned(0));
/// # Ok::<(), armature::SimError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Particles {
    pub(crate) positions: Vec<Vec3>,
    pub(crate) previous: Vec<Vec3>,
    pub(crate) velocities: Vec<Vec3>,
    pub(crate) inv_mass: Vec<f32>,
}

impl Particles {
    /// Particles at rest at `positions` with masses `masses` (kg; 0 pins).
    ///
    /// # Errors
    /// [`SimError::Count`] when the lengths differ, [`SimError::NotFinite`]
    /// for a non-finite position, [`SimError::Mass`] for a negative or
    /// non-finite mass, [`SimError::Limit`] above [`Limits::max_particles`].
    pub fn new(positions: &[Vec3], masses: &[f32]) -> Result<Self, SimError> {
        check_count(positions.len())?;
        if masses.len() != positions.len() {
            return Err(SimError::Count {
                field: "masses",
                expected: positions.len(),
                got: masses.len(),
            });
        }
        check_positions("positions", positions)?;
        let mut inv_mass = Vec::with_capacity(masses.len());
        for (index, &m) in masses.iter().enumerate() {
            inv_mass.push(inverse_mass(index, m)?);
        }
        Ok(Self {
            positions: positions.to_vec(),
            previous: positions.to_vec(),
            velocities: vec![Vec3::ZERO; positions.len()],
            inv_mass,
        })
    }

    /// Particles at rest at `positions`, each of mass `mass` (kg).
    ///
    /// # Errors
    /// As [`Particles::new`].
    pub fn uniform(positions: &[Vec3], mass: f32) -> Result<Self, SimError> {
        check_count(positions.len())?;
        inverse_mass(0, mass)?;
        Self::new(positions, &vec![mass; positions.len()])
    }

    /// Number of particles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no particles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Positions (m).
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Positions at the start of the last substep (m).
    #[must_use]
    pub fn previous(&self) -> &[Vec3] {
        &self.previous
    }

    /// Velocities (m/s).
    #[must_use]
    pub fn velocities(&self) -> &[Vec3] {
        &self.velocities
    }

    /// Inverse masses (1/kg; 0 = pinned).
    #[must_use]
    pub fn inv_mass(&self) -> &[f32] {
        &self.inv_mass
    }

    /// The mass of particle `i` (kg; `f32::INFINITY` for a pinned one), or
    /// `None` past the end.
    #[must_use]
    pub fn mass(&self, i: usize) -> Option<f32> {
        self.inv_mass.get(i).map(|&w| if w > 0.0 { 1.0 / w } else { f32::INFINITY })
    }

    /// Whether particle `i` is pinned (false past the end).
    #[must_use]
    pub fn is_pinned(&self, i: usize) -> bool {
        self.inv_mass.get(i).is_some_and(|&w| w == 0.0)
    }

    /// Set the position of particle `i`, keeping its velocity.
    ///
    /// # Errors
    /// [`SimError::IndexOutOfRange`], [`SimError::NotFinite`].
    pub fn set_position(&mut self, i: usize, p: Vec3) -> Result<(), SimError> {
        self.check_index("particle", i)?;
        if !p.is_finite() {
            return Err(SimError::NotFinite { field: "positions", index: i, value: p.to_array() });
        }
        self.positions[i] = p;
        self.previous[i] = p;
        Ok(())
    }

    /// Set the velocity of particle `i`.
    ///
    /// # Errors
    /// [`SimError::IndexOutOfRange`], [`SimError::NotFinite`].
    pub fn set_velocity(&mut self, i: usize, v: Vec3) -> Result<(), SimError> {
        self.check_index("particle", i)?;
        if !v.is_finite() {
            return Err(SimError::NotFinite { field: "velocities", index: i, value: v.to_array() });
        }
        self.velocities[i] = v;
        Ok(())
    }

    /// Set the mass of particle `i` (kg; 0 pins it).
    ///
    /// # Errors
    /// [`SimError::IndexOutOfRange`], [`SimError::Mass`].
    pub fn set_mass(&mut self, i: usize, mass: f32) -> Result<(), SimError> {
        self.check_index("particle", i)?;
        self.inv_mass[i] = inverse_mass(i, mass)?;
        Ok(())
    }

    /// `Ok` when `i` indexes a particle; otherwise
    /// [`SimError::IndexOutOfRange`] naming `field`.
    ///
    /// # Errors
    /// See above.
    pub fn check_index(&self, field: &str, i: usize) -> Result<(), SimError> {
        if i < self.len() {
            Ok(())
        } else {
            Err(SimError::IndexOutOfRange {
                field: field.to_owned(),
                index: i,
                count: self.len(),
                what: "particles",
            })
        }
    }
}

/// The inverse of a validated mass (0 for 0).
pub(crate) fn inverse_mass(index: usize, m: f32) -> Result<f32, SimError> {
    if !(m.is_finite() && m >= 0.0) {
        return Err(SimError::Mass { index, value: m });
    }
    // A mass so small that its inverse overflows is refused too.
    let w = if m == 0.0 { 0.0 } else { 1.0 / m };
    if w.is_finite() {
        Ok(w)
    } else {
        Err(SimError::Mass { index, value: m })
    }
}

fn check_count(n: usize) -> Result<(), LimitError> {
    let max = Limits::current().max_particles;
    Limits::check("max_particles", "particles", n as u64, max as u64)
}

/// Every point of `points` is finite.
pub(crate) fn check_positions(field: &'static str, points: &[Vec3]) -> Result<(), SimError> {
    match points.iter().position(|p| !p.is_finite()) {
        Some(index) => Err(SimError::NotFinite { field, index, value: points[index].to_array() }),
        None => Ok(()),
    }
}
