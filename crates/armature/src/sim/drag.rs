//! A user's drag on one particle, through a force no greater than a set
//! maximum.
//!
//! Chapter 21 ("Modeling Techniques") of the game-mathematics book has the
//! user move cloth by pulling a particle toward the cursor through a spring
//! whose force is capped: a stiff spring to a far cursor would otherwise
//! inject an arbitrarily large force and tear the lattice apart. The handle
//! applies `F = min(k·d, F_max)` along the join from the particle to the
//! cursor, evaluated at every substep, and records what it applied.

use super::solver::{ForceField, ForceState};
use crate::error::SimError;
use glam::Vec3;

/// Pulls particle `particle` toward `cursor` with a spring of stiffness `k`
/// (N/m) whose force is at most `max_force` (N). Pass it to
/// [`Solver::step_with`](super::Solver::step_with) as a [`ForceField`].
///
/// ```
/// use armature::sim::{DragHandle, ForceField, ForceState};
/// use glam::Vec3;
/// let mut drag = DragHandle::new(0, Vec3::new(10.0, 0.0, 0.0), 50.0, 2.0)?;
/// let (x, v, w) = ([Vec3::ZERO], [Vec3::ZERO], [1.0]);
/// let state = ForceState { time: 0.0, substep: 0.01, positions: &x, velocities: &v, inv_mass: &w };
/// let mut f = [Vec3::ZERO];
/// drag.accumulate(&state, &mut f);
/// assert_eq!(f[0], Vec3::new(2.0, 0.0, 0.0)); // k·d = 500 N, capped at 2 N
/// assert_eq!(drag.peak_force(), 2.0);
/// # Ok::<(), armature::SimError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DragHandle {
    particle: usize,
    cursor: Vec3,
    stiffness: f32,
    max_force: f32,
    active: bool,
    last_force: Vec3,
    peak_force: f32,
    applications: u64,
}

impl DragHandle {
    /// A handle on `particle` toward `cursor` with stiffness `stiffness`
    /// (N/m, ≥ 0) and force cap `max_force` (N, ≥ 0), active.
    ///
    /// # Errors
    /// [`SimError::NotFinite`] for the cursor, [`SimError::Parameter`]
    /// naming `stiffness` or `max_force`.
    pub fn new(
        particle: usize,
        cursor: Vec3,
        stiffness: f32,
        max_force: f32,
    ) -> Result<Self, SimError> {
        check_cursor(cursor)?;
        for (name, value) in [("stiffness", stiffness), ("max_force", max_force)] {
            crate::validate::non_negative(name, value.into())?;
        }
        Ok(Self {
            particle,
            cursor,
            stiffness,
            max_force,
            active: true,
            last_force: Vec3::ZERO,
            peak_force: 0.0,
            applications: 0,
        })
    }

    /// Move the cursor.
    ///
    /// # Errors
    /// [`SimError::NotFinite`]; the cursor is unchanged then.
    pub fn move_to(&mut self, cursor: Vec3) -> Result<(), SimError> {
        check_cursor(cursor)?;
        self.cursor = cursor;
        Ok(())
    }

    /// Take hold of another particle (and become active).
    pub fn grab(&mut self, particle: usize) {
        self.particle = particle;
        self.active = true;
    }

    /// Let go: no force until [`DragHandle::grab`].
    pub fn release(&mut self) {
        self.active = false;
        self.last_force = Vec3::ZERO;
    }

    /// Whether the handle pulls.
    #[must_use]
    pub fn is_active(&self) -> bool {
        self.active
    }

    /// The particle held.
    #[must_use]
    pub fn particle(&self) -> usize {
        self.particle
    }

    /// The cursor.
    #[must_use]
    pub fn cursor(&self) -> Vec3 {
        self.cursor
    }

    /// The force cap (N).
    #[must_use]
    pub fn max_force(&self) -> f32 {
        self.max_force
    }

    /// The force applied at the last substep (N; zero when released).
    #[must_use]
    pub fn last_force(&self) -> Vec3 {
        self.last_force
    }

    /// The largest force magnitude applied at any substep since creation or
    /// [`DragHandle::reset_record`] (N).
    #[must_use]
    pub fn peak_force(&self) -> f32 {
        self.peak_force
    }

    /// How many substeps the handle has applied a force at.
    #[must_use]
    pub fn applications(&self) -> u64 {
        self.applications
    }

    /// Forget the recorded peak and count.
    pub fn reset_record(&mut self) {
        self.peak_force = 0.0;
        self.applications = 0;
    }

    /// The force the handle applies to a particle at `x`: `min(k·d, F_max)`
    /// along the join to the cursor.
    #[must_use]
    pub fn force_at(&self, x: Vec3) -> Vec3 {
        let d = self.cursor - x;
        let len = d.length();
        if !(len > 0.0 && len.is_finite()) {
            return Vec3::ZERO;
        }
        let magnitude = (self.stiffness * len).min(self.max_force);
        d * (magnitude / len)
    }
}

impl ForceField for DragHandle {
    fn accumulate(&mut self, state: &ForceState<'_>, forces: &mut [Vec3]) {
        if !self.active {
            return;
        }
        let (Some(&x), Some(f)) =
            (state.positions.get(self.particle), forces.get_mut(self.particle))
        else {
            return;
        };
        let force = self.force_at(x);
        *f += force;
        self.last_force = force;
        self.peak_force = self.peak_force.max(force.length());
        self.applications += 1;
    }
}

fn check_cursor(cursor: Vec3) -> Result<(), SimError> {
    if cursor.is_finite() {
        Ok(())
    } else {
        Err(SimError::NotFinite { field: "cursor", index: 0, value: cursor.to_array() })
    }
}
