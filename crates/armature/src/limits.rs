//! The resource policy: how much memory and time armature spends on what it
//! was given.
//!
//! Every constructor and loader that takes user data — curve and surface
//! constructors, descriptions, the tessellator, the mesh loaders — bounds
//! what it builds by the [`Limits`] in force, and refuses more with a typed
//! [`LimitError`] that names the limit, the value and the limit's setting.
//! The defaults ([`Limits::DEFAULT`]) are far above what real-time models
//! need and far below what a 24 GiB machine can hold, so that a file of a
//! few hundred bytes cannot ask for gigabytes or hours.
//!
//! A scene file cannot raise a limit. A program that needs more raises it
//! for the work it runs, on the calling thread:
//!
//! ```
//! use armature::limits::Limits;
//! use armature::curve::BezierCurve;
//! use glam::DVec2;
//! let points: Vec<DVec2> = (0..100).map(|i| DVec2::new(i as f64, (i % 3) as f64)).collect();
//! // Degree 99 is above the default limit of 64 …
//! assert!(BezierCurve::new(points.clone()).is_err());
//! // … and allowed where a program raises it.
//! let raised = Limits { max_degree: 128, ..Limits::DEFAULT };
//! let bezier = raised.scope(|| BezierCurve::new(points.clone()));
//! assert!(bezier.is_ok());
//! ```
//!
//! The limits are per thread (a [`std::thread_local`] cell), so tests and
//! programs that raise them for one job do not change them for another; work
//! that a call hands to a thread pool is bounded by the calling thread's
//! limits before it is handed over.

use std::cell::Cell;
use thiserror::Error;

/// The bounds on what one call may build from user data. See the
/// [module docs](self).
///
/// Build with struct-update syntax from [`Limits::DEFAULT`], so that fields
/// added in later versions keep their defaults:
/// `Limits { max_vertices: 1 << 26, ..Limits::DEFAULT }`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// The largest degree of a curve, or of a surface in either direction.
    /// Evaluation costs `O(p²)` time and memory per point; default 64
    /// (the degree elevation limit; real-time models use 1–7).
    pub max_degree: usize,
    /// The most control points of one curve (and points of a polyline
    /// profile, a Catmull-Rom spline or a track's centre line); default
    /// 2²⁰ = 1 048 576.
    pub max_curve_points: usize,
    /// The most control points of one surface (`rows × columns`); default
    /// 2²² = 4 194 304 (128 MiB of homogeneous points).
    pub max_surface_points: usize,
    /// The most section curves of a loft; default 2¹⁶ = 65 536.
    pub max_sections: usize,
    /// The most frame samples a track precomputes along its centre line;
    /// default 2²⁰.
    pub max_track_frames: usize,
    /// The most vertices of one tessellation (one surface at one level);
    /// default 2²⁴ = 16 777 216 (512 MiB as position, normal and uv).
    pub max_vertices: usize,
    /// The most vertices of a whole scene, summed over its objects and
    /// their levels of detail; default 2²⁵ = 33 554 432.
    pub max_scene_vertices: usize,
    /// The most surface evaluations one adaptive tessellation spends: grid
    /// points, the deviation samples of every refinement round, and the
    /// normals a crease test takes; default 2²⁵ = 33 554 432 (an adaptive
    /// tessellation spends about 8 per vertex it makes, so about 4 M
    /// vertices; a few seconds of cubic patches, about 35 s at degree 64,
    /// whose points cost about 1 µs each). It bounds the time of refinement
    /// rounds that re-measure a large grid. A uniform grid costs 6 per
    /// vertex and is bounded by `max_vertices` alone.
    pub max_evaluations: u64,
    /// The most bytes a mesh loader reads from one file (the file itself and
    /// each external buffer or image it names); default 1 GiB.
    pub max_file_bytes: u64,
    /// The most bytes a mesh loader decodes from a file: vertex and index
    /// data after instancing, summed; default 1 GiB. Checked before the
    /// memory is allocated.
    pub max_decoded_bytes: u64,
    /// The deepest nesting of arrays and objects in a description or scene
    /// file; default 128.
    pub max_nesting: usize,
    /// The most waves of a height field (every evaluation sums all of them);
    /// default 4 096 (seeded mountains make at most 24 × 64 = 1 536).
    pub max_waves: usize,
    /// The most keyframes of one morph-target animation, written or read
    /// ([`crate::io::MorphAnimation`]). A baked animation has one morph
    /// target per frame after the first, and its weights output holds one
    /// weight per target per keyframe, so it grows as frames²: default
    /// 4 096 (64 MiB of weights; 136 s at 30 frames per second). The
    /// frames' vertex data is bounded by
    /// [`max_decoded_bytes`](Limits::max_decoded_bytes) as well.
    pub max_morph_frames: usize,
    /// The most particles of one simulation (cloth, skin, rope, hair or a
    /// hand-built [`crate::sim::Solver`]); default 2²⁰ = 1 048 576 (a
    /// 1024 × 1024 cloth, about 40 MiB of state).
    pub max_particles: usize,
    /// The most constraints of one simulation; default 2²³ = 8 388 608
    /// (a cloth lattice has about six per particle).
    pub max_constraints: usize,
    /// The most substeps one [`crate::sim::Solver::step`] takes; default
    /// 1 024. The solver raises the substep count of a long step so that no
    /// substep is longer than its cap (1/240 s by default), and refuses a
    /// step that would need more substeps than this.
    pub max_substeps: usize,
    /// The most joints of one skeleton ([`crate::anim::Skeleton`]), and of
    /// one skin; default 2¹⁶ = 65 536 (a film character has a few hundred).
    pub max_joints: usize,
    /// The most keyframes of one animation clip, summed over its tracks
    /// ([`crate::anim::Clip`]), and the most frames of a motion-capture
    /// file; default 2²⁴ = 16 777 216 (an hour of 60 joints at 60 Hz is
    /// 13 M keys per channel kind).
    pub max_keys: usize,
}

impl Limits {
    /// The defaults every thread starts with.
    pub const DEFAULT: Limits = Limits {
        max_degree: 64,
        max_curve_points: 1 << 20,
        max_surface_points: 1 << 22,
        max_sections: 1 << 16,
        max_track_frames: 1 << 20,
        max_vertices: 1 << 24,
        max_scene_vertices: 1 << 25,
        max_evaluations: 1 << 25,
        max_file_bytes: 1 << 30,
        max_decoded_bytes: 1 << 30,
        max_nesting: 128,
        max_waves: 1 << 12,
        max_morph_frames: 1 << 12,
        max_particles: 1 << 20,
        max_constraints: 1 << 23,
        max_substeps: 1 << 10,
        max_joints: 1 << 16,
        max_keys: 1 << 24,
    };

    /// The limits in force on this thread: [`Limits::DEFAULT`] unless a
    /// caller up the stack runs inside [`Limits::scope`].
    #[must_use]
    pub fn current() -> Limits {
        CURRENT.with(Cell::get)
    }

    /// Run `f` with these limits in force on this thread, and restore the
    /// previous ones afterwards (also when `f` panics).
    pub fn scope<R>(self, f: impl FnOnce() -> R) -> R {
        struct Restore(Limits);
        impl Drop for Restore {
            fn drop(&mut self) {
                CURRENT.with(|c| c.set(self.0));
            }
        }
        let _restore = Restore(CURRENT.with(|c| c.replace(self)));
        f()
    }

    /// `Err` naming `limit` when `value > max`.
    ///
    /// # Errors
    /// A [`LimitError`] with the four values.
    pub fn check(
        limit: &'static str,
        what: &'static str,
        value: u64,
        max: u64,
    ) -> Result<(), LimitError> {
        if value > max {
            Err(LimitError { limit, what, value, max })
        } else {
            Ok(())
        }
    }

    /// Check a degree against [`Limits::max_degree`].
    ///
    /// # Errors
    /// A [`LimitError`] when `degree` is above the limit.
    pub fn check_degree(&self, what: &'static str, degree: usize) -> Result<(), LimitError> {
        Self::check("max_degree", what, degree as u64, self.max_degree as u64)
    }

    /// Check a curve's point count against [`Limits::max_curve_points`].
    ///
    /// # Errors
    /// A [`LimitError`] when `count` is above the limit.
    pub fn check_curve_points(&self, what: &'static str, count: usize) -> Result<(), LimitError> {
        Self::check("max_curve_points", what, count as u64, self.max_curve_points as u64)
    }

    /// Check a surface's control point count (`rows × columns`, saturating)
    /// against [`Limits::max_surface_points`].
    ///
    /// # Errors
    /// A [`LimitError`] when the product is above the limit.
    pub fn check_surface_points(
        &self,
        what: &'static str,
        rows: usize,
        cols: usize,
    ) -> Result<(), LimitError> {
        let n = (rows as u64).saturating_mul(cols as u64);
        Self::check("max_surface_points", what, n, self.max_surface_points as u64)
    }

    /// Check a vertex count against [`Limits::max_vertices`].
    ///
    /// # Errors
    /// A [`LimitError`] when `count` is above the limit.
    pub fn check_vertices(&self, what: &'static str, count: u64) -> Result<(), LimitError> {
        Self::check("max_vertices", what, count, self.max_vertices as u64)
    }
}

impl Default for Limits {
    fn default() -> Self {
        Self::DEFAULT
    }
}

thread_local! {
    static CURRENT: Cell<Limits> = const { Cell::new(Limits::DEFAULT) };
}

/// Input that asks for more than a [`Limits`] field allows.
///
/// Displays as `degree = 40000 exceeds the limit max_degree = 64`: the
/// limit is the [`Limits`] field a program raises with [`Limits::scope`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("{what} = {value} exceeds the limit {limit} = {max}")]
pub struct LimitError {
    /// The [`Limits`] field (`"max_degree"`, `"max_vertices"`, …).
    pub limit: &'static str,
    /// What was counted (`"degree"`, `"control points"`, `"vertices"`).
    pub what: &'static str,
    /// The value asked for.
    pub value: u64,
    /// The limit in force.
    pub max: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scope_raises_and_restores() {
        assert_eq!(Limits::current(), Limits::DEFAULT);
        let raised = Limits { max_degree: 1000, ..Limits::DEFAULT };
        let inner = raised.scope(|| {
            let nested = Limits { max_degree: 5, ..Limits::DEFAULT }.scope(Limits::current);
            assert_eq!(nested.max_degree, 5);
            Limits::current().max_degree
        });
        assert_eq!(inner, 1000);
        assert_eq!(Limits::current(), Limits::DEFAULT);
    }

    #[test]
    fn scope_restores_after_a_panic() {
        let r = std::panic::catch_unwind(|| {
            Limits { max_vertices: 3, ..Limits::DEFAULT }.scope(|| panic!("inside"))
        });
        assert!(r.is_err());
        assert_eq!(Limits::current(), Limits::DEFAULT);
    }

    #[test]
    fn check_names_limit_and_values() {
        let e = Limits::DEFAULT.check_degree("degree", 40_000).unwrap_err();
        assert_eq!((e.limit, e.value, e.max), ("max_degree", 40_000, 64));
        let msg = e.to_string();
        assert!(msg.contains("degree = 40000 exceeds the limit max_degree = 64"), "{msg}");
        assert!(Limits::DEFAULT.check_degree("degree", 64).is_ok());
        let e = Limits::DEFAULT.check_surface_points("net", usize::MAX, usize::MAX).unwrap_err();
        assert_eq!(e.value, u64::MAX);
    }
}
