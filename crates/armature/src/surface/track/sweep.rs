//! [`TrackSweep`]: a 2-D cross-section swept along a [`Track`], and
//! [`TrackSurface`], the ribbon or the sweep.

use super::track::interior;
use super::Track;
use crate::curve::Ends;
use crate::error::ParameterError;
use crate::error::SurfaceError;
use crate::limits::Limits;
use crate::surface::{Closure, Partials, Surface, SurfaceDomain};
use glam::DVec2;

/// A cross-section swept along a [`Track`]: a 2-D polyline profile in the
/// frame's `(B, N)` plane (x to the left, y up, in the units of the track).
///
/// As a [`Surface`], `u` is the track parameter and `v ∈ [0, 1]` runs along
/// the profile by arc length: `S(u, v) = C(u) + x(v)·B(u) + y(v)·N(u)`. The
/// normal `S_u × S_v` is the profile's direction turned 90° counter-clockwise
/// in the `(B, N)` plane (a profile running left along the deck has an
/// upward normal; a closed profile running clockwise as seen from ahead,
/// with `T` towards the viewer, has outward normals). The surface is C⁰
/// across the profile's corners.
///
/// ```
/// use armature::curve::{Ends, Parameterization};
/// use armature::surface::{Surface, Track, TrackSweep};
/// use glam::{DVec2, DVec3};
/// let points = vec![DVec3::ZERO, DVec3::new(10.0, 1.0, 0.0), DVec3::new(20.0, 0.0, 5.0)];
/// let track = Track::new(points, vec![0.0; 3], 3.0, Parameterization::Centripetal, Ends::Open)?;
/// // A U-shaped channel: up the right wall, across the deck, up the left wall.
/// let profile = vec![
///     DVec2::new(-1.5, 0.5), DVec2::new(-1.5, 0.0), DVec2::new(1.5, 0.0), DVec2::new(1.5, 0.5),
/// ];
/// let channel = TrackSweep::new(track, profile, Ends::Open)?;
/// let f = channel.track().frame(1.0);
/// assert!((channel.point(1.0, 0.5) - f.position).length() < 1e-12); // mid-deck
/// assert!(channel.normal(1.0, 0.5).dot(f.normal) > 0.999); // deck faces up
/// # Ok::<(), armature::SurfaceError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TrackSweep {
    track: Track,
    profile: Vec<DVec2>,
    /// Arc-length parameter of each profile point, 0 to 1 (plus the return
    /// to the first point for a closed profile).
    params: Vec<f64>,
    closed: bool,
}

impl TrackSweep {
    /// Sweep `profile` along `track`; [`Ends::Closed`] joins its last point
    /// back to the first (do not repeat the first point).
    ///
    /// # Errors
    /// [`SurfaceError::TooFewPoints`] (2 points open, 3 closed),
    /// [`SurfaceError::Parameter`] for a non-finite profile point or a
    /// zero-length edge (consecutive points that coincide),
    /// [`SurfaceError::Limit`] for more points than [`Limits::max_curve_points`].
    pub fn new(track: Track, profile: Vec<DVec2>, ends: Ends) -> Result<Self, SurfaceError> {
        let closed = ends.is_closed();
        let min = if closed { 3 } else { 2 };
        if profile.len() < min {
            let what = if closed { "a closed profile's points" } else { "a profile's points" };
            return Err(SurfaceError::TooFewPoints { what, min, got: profile.len() });
        }
        Limits::current().check_curve_points("points of the swept profile", profile.len())?;
        if let Some(p) = profile.iter().find(|p| !p.is_finite()) {
            return Err(SurfaceError::Parameter(ParameterError::Vector {
                name: "profile point",
                expected: "finite",
                value: p.to_array().to_vec(),
            }));
        }
        let n = profile.len();
        let edges = if closed { n } else { n - 1 };
        let mut params = Vec::with_capacity(edges + 1);
        params.push(0.0);
        for i in 0..edges {
            let (a, b) = (profile[i], profile[(i + 1) % n]);
            let l = (b - a).length();
            if !(l > 0.0) {
                return Err(SurfaceError::Parameter(ParameterError::Vector {
                    name: "profile edge",
                    expected: "of non-zero length (consecutive profile points must differ)",
                    value: a.to_array().to_vec(),
                }));
            }
            params.push(params[i] + l);
        }
        let total = params[edges];
        if !total.is_finite() {
            return Err(SurfaceError::Parameter(ParameterError::Scalar {
                name: "profile length",
                expected: "finite",
                value: total,
            }));
        }
        for p in &mut params {
            *p /= total;
        }
        params[edges] = 1.0;
        Ok(Self { track, profile, params, closed })
    }

    /// The track it follows.
    #[must_use]
    pub fn track(&self) -> &Track {
        &self.track
    }

    /// The profile points.
    #[must_use]
    pub fn profile(&self) -> &[DVec2] {
        &self.profile
    }

    /// Whether the profile is closed.
    #[must_use]
    pub fn is_profile_closed(&self) -> bool {
        self.closed
    }

    /// The profile point and its derivative with respect to `v`.
    fn profile_at(&self, v: f64) -> (DVec2, DVec2) {
        let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
        let edges = self.params.len() - 1;
        let i = (self.params.partition_point(|&p| p <= v).max(1) - 1).min(edges - 1);
        let (v0, v1) = (self.params[i], self.params[i + 1]);
        let n = self.profile.len();
        let (a, b) = (self.profile[i], self.profile[(i + 1) % n]);
        let f = (v - v0) / (v1 - v0);
        (a * (1.0 - f) + b * f, (b - a) / (v1 - v0))
    }
}

impl Surface for TrackSweep {
    fn domain(&self) -> SurfaceDomain {
        SurfaceDomain::new(self.track.centre.domain(), (0.0, 1.0))
    }

    fn partials(&self, u: f64, v: f64) -> Partials {
        let (f, d) = self.track.frame_derivative(u);
        let (p, dp) = self.profile_at(v);
        Partials {
            point: f.at(p.x, p.y),
            du: d.position + d.binormal * p.x + d.normal * p.y,
            dv: f.binormal * dp.x + f.normal * dp.y,
        }
    }

    fn closure(&self) -> Closure {
        Closure { u: self.track.is_closed(), v: self.closed }
    }

    fn parameter_breaks_into(&self, u: &mut Vec<f64>, v: &mut Vec<f64>) {
        interior(self.track.centre.knots(), u);
        v.clear();
    }
}

/// What a [`TrackDescription`](super::TrackDescription) builds: the ribbon or a swept profile.
#[derive(Debug, Clone, PartialEq)]
pub enum TrackSurface {
    /// The flat ribbon of the track's width.
    Ribbon(Track),
    /// A profile swept along the track.
    Swept(TrackSweep),
}

impl TrackSurface {
    /// The underlying track.
    #[must_use]
    pub fn track(&self) -> &Track {
        match self {
            Self::Ribbon(t) => t,
            Self::Swept(s) => s.track(),
        }
    }
}

impl TrackSurface {
    /// The ribbon or the sweep, as a trait object.
    fn as_dyn(&self) -> &dyn Surface {
        match self {
            Self::Ribbon(t) => t,
            Self::Swept(s) => s,
        }
    }
}

/// Every method forwards to the ribbon or the sweep, so their own `point`,
/// `normal`, `second_partials` and grid samplers are the ones used.
impl Surface for TrackSurface {
    crate::surface::forward_surface!(self => self.as_dyn());
}
