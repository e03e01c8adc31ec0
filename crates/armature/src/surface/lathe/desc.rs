//! [`LatheDescription`]: a lathe as plain data (JSON/TOML).

use super::{Caps, Lathe, LatheOptions, PolynomialProfile, Profile};
use crate::error::SurfaceError;
use glam::{DVec2, DVec3};
#[cfg(feature = "serde")]
use std::f64::consts::TAU;

/// The serde description of a lathe (JSON/TOML), the format the CLI reads.
///
/// ```json
/// {
///   "profile": { "polynomial": { "coefficients": [0.30, 0.50, -0.90, 0.45], "a": 0.0, "b": 1.5 } },
///   "axis": { "origin": [0, 0, 0], "direction": [0, 1, 0], "reference": [1, 0, 0] },
///   "sweep_radians": [0.0, 6.283185307179586],
///   "caps": { "start": true, "end": false }
/// }
/// ```
///
/// `axis`, `sweep_radians` and `caps` are optional (defaults of [`LatheOptions::DEFAULT`]);
/// the profile is `{"polynomial": {...}}` or `{"polyline": [[x, r], ...]}`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct LatheDescription {
    /// The profile.
    pub profile: ProfileDescription,
    /// The axis.
    #[cfg_attr(feature = "serde", serde(default))]
    pub axis: AxisDescription,
    /// The sweep `[θ0, θ1]` in radians. Files may also spell it `sweep`
    /// (its name before the unit was explicit).
    #[cfg_attr(feature = "serde", serde(default = "full_turn", alias = "sweep"))]
    pub sweep_radians: [f64; 2],
    /// End caps.
    #[cfg_attr(feature = "serde", serde(default))]
    pub caps: Caps,
}

#[cfg(feature = "serde")]
fn full_turn() -> [f64; 2] {
    [0.0, TAU]
}

/// The serialisable profile forms.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ProfileDescription {
    /// A polynomial by its coefficients and interval.
    Polynomial(PolynomialProfile),
    /// `(x, r)` points.
    Polyline(Vec<[f64; 2]>),
}

/// The serialisable axis.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct AxisDescription {
    /// A point on the axis.
    pub origin: [f64; 3],
    /// The axis direction.
    pub direction: [f64; 3],
    /// The direction of angle 0 (optional).
    pub reference: Option<[f64; 3]>,
}

impl Default for AxisDescription {
    fn default() -> Self {
        Self { origin: [0.0; 3], direction: [0.0, 1.0, 0.0], reference: None }
    }
}

impl LatheDescription {
    /// Validate and build the lathe.
    ///
    /// # Errors
    /// As [`Lathe::new`].
    pub fn build(&self) -> Result<Lathe, SurfaceError> {
        let profile = match &self.profile {
            ProfileDescription::Polynomial(p) => Profile::Polynomial(p.clone()),
            ProfileDescription::Polyline(p) => {
                Profile::Polyline(p.iter().map(|&q| DVec2::from(q)).collect())
            }
        };
        let mut o = LatheOptions::DEFAULT
            .with_axis(DVec3::from(self.axis.origin), DVec3::from(self.axis.direction))
            .with_sweep_radians(self.sweep_radians[0], self.sweep_radians[1])
            .with_caps(self.caps);
        o.reference = self.axis.reference.map(DVec3::from);
        Lathe::new(profile, o)
    }

    /// The description of a polynomial or polyline lathe; `None` for closure
    /// and curve profiles (a polyline is written as stored, possibly reversed).
    #[must_use]
    pub fn from_lathe(lathe: &Lathe) -> Option<Self> {
        let profile = match lathe.profile() {
            Profile::Polynomial(p) => ProfileDescription::Polynomial(p.clone()),
            Profile::Polyline(p) => {
                ProfileDescription::Polyline(p.iter().map(|q| q.to_array()).collect())
            }
            _ => return None,
        };
        Some(Self {
            profile,
            axis: AxisDescription {
                origin: lathe.origin().to_array(),
                direction: lathe.axis().to_array(),
                reference: Some(lathe.reference().to_array()),
            },
            sweep_radians: [lathe.sweep.start, lathe.sweep.end],
            caps: lathe.caps,
        })
    }
}
