//! Surfaces behind one trait.
//!
//! Every surface kind — NURBS surfaces and their exact primitives, spline
//! grids, surfaces of revolution, banked tracks, trigonometric height maps —
//! implements [`Surface`]: a rectangular parameter domain, the point, the
//! first partial derivatives and the unit normal. One tessellator, one
//! exporter, one collision layer and the studio serve them all through it.
//!
//! Everything here is `f64`, like the curves.
//!
//! ## Normal orientation
//!
//! [`Surface::normal`] is `S_u × S_v`, normalised. Implementations choose
//! their parameterisation so that this points **outward** for closed solids
//! (sphere, torus, closed lathe) and **up** (+y) for height maps and tracks.
//! Where `S_u × S_v` vanishes (the poles of a sphere, a profile touching the
//! axis, a collapsed edge) the default implementation returns the limit of
//! the normal approaching that point from inside the domain, and never NaN.

use glam::DVec3;

/// Implement the methods of [`Surface`] by forwarding them to another surface.
///
/// Used inside an `impl Surface for … { … }` block: `forward_surface!(self =>
/// EXPR)` forwards every trait method to `EXPR` (an expression in `self`
/// whose value implements [`Surface`], or a reference to one), so that a
/// wrapper cannot silently fall back to a default (`point` through
/// `partials`, `normal` by the cross product, `sample_grid` point by point)
/// where the inner surface overrides it. `forward_surface!(self => EXPR;
/// domain point …)` forwards only the methods named, for a wrapper that
/// overrides the others itself. Adding a method to [`Surface`] means adding
/// it here, once.
macro_rules! forward_surface {
    ($self:ident => $inner:expr) => {
        $crate::surface::forward_surface!($self => $inner;
            domain partials point second_partials closure sample_grid sample_points_grid
            parameter_breaks_into normal);
    };
    ($self:ident => $inner:expr; $($method:ident)+) => {
        $($crate::surface::forward_surface!(@method $method $self => $inner);)+
    };
    (@method domain $self:ident => $inner:expr) => {
        fn domain(&$self) -> $crate::surface::SurfaceDomain {
            $inner.domain()
        }
    };
    (@method partials $self:ident => $inner:expr) => {
        fn partials(&$self, u: f64, v: f64) -> $crate::surface::Partials {
            $inner.partials(u, v)
        }
    };
    (@method point $self:ident => $inner:expr) => {
        fn point(&$self, u: f64, v: f64) -> glam::DVec3 {
            $inner.point(u, v)
        }
    };
    (@method second_partials $self:ident => $inner:expr) => {
        fn second_partials(&$self, u: f64, v: f64) -> Option<$crate::surface::SecondPartials> {
            $inner.second_partials(u, v)
        }
    };
    (@method closure $self:ident => $inner:expr) => {
        fn closure(&$self) -> $crate::surface::Closure {
            $inner.closure()
        }
    };
    (@method sample_grid $self:ident => $inner:expr) => {
        fn sample_grid(
            &$self,
            us: &[f64],
            vs: &[f64],
            points: &mut Vec<glam::DVec3>,
            normals: &mut Vec<glam::DVec3>,
        ) {
            $inner.sample_grid(us, vs, points, normals);
        }
    };
    (@method sample_points_grid $self:ident => $inner:expr) => {
        fn sample_points_grid(&$self, us: &[f64], vs: &[f64], points: &mut Vec<glam::DVec3>) {
            $inner.sample_points_grid(us, vs, points);
        }
    };
    (@method parameter_breaks_into $self:ident => $inner:expr) => {
        fn parameter_breaks_into(&$self, u: &mut Vec<f64>, v: &mut Vec<f64>) {
            $inner.parameter_breaks_into(u, v)
        }
    };
    (@method normal $self:ident => $inner:expr) => {
        fn normal(&$self, u: f64, v: f64) -> glam::DVec3 {
            $inner.normal(u, v)
        }
    };
}
pub(crate) use forward_surface;

mod any;
pub mod height_field;
pub mod lathe;
mod nurbs;
mod patch;
mod primitives;
pub mod track;
pub use any::{AnySurface, HeightFieldTile};
pub use height_field::{
    HeightField, HeightFieldDescription, MountainOptions, Tile, TileGrid, Wave, WaveKind,
};
pub use lathe::{FrustumStack, Lathe, LatheOptions, Profile};
pub use nurbs::NurbsSurface;
pub use patch::{
    bezier_grid_is_c1, bezier_patch_grid, catmull_rom_grid, uniform_bspline_grid, Clamping,
};
pub use primitives::{
    cone, cylinder, extrude, frustum, loft, loft_params, make_compatible, revolve, ruled, sphere,
    torus,
};
pub use track::{
    Frame, FrameDerivative, FrameOptions, Track, TrackDescription, TrackSurface, TrackSweep,
};

/// A rectangular parameter domain `[u0, u1] × [v0, v1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SurfaceDomain {
    /// `(u0, u1)` with `u0 < u1`.
    pub u: (f64, f64),
    /// `(v0, v1)` with `v0 < v1`.
    pub v: (f64, f64),
}

impl SurfaceDomain {
    /// The domain `[u0, u1] × [v0, v1]`.
    #[must_use]
    pub const fn new(u: (f64, f64), v: (f64, f64)) -> Self {
        Self { u, v }
    }

    /// The unit square.
    pub const UNIT: Self = Self::new((0.0, 1.0), (0.0, 1.0));

    /// Map `(s, t) ∈ [0, 1]²` to the domain.
    #[inline]
    #[must_use]
    pub fn lerp(&self, s: f64, t: f64) -> (f64, f64) {
        (self.u.0 + (self.u.1 - self.u.0) * s, self.v.0 + (self.v.1 - self.v.0) * t)
    }

    /// Clamp `(u, v)` into the domain (NaN maps to the start).
    #[inline]
    #[must_use]
    pub fn clamp(&self, u: f64, v: f64) -> (f64, f64) {
        let c = |x: f64, (a, b): (f64, f64)| if x.is_nan() { a } else { x.clamp(a, b) };
        (c(u, self.u), c(v, self.v))
    }

    /// Whether `(u, v)` lies in the domain.
    #[inline]
    #[must_use]
    pub fn contains(&self, u: f64, v: f64) -> bool {
        u >= self.u.0 && u <= self.u.1 && v >= self.v.0 && v <= self.v.1
    }
}

/// A point with its first partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Partials {
    /// `S(u, v)`.
    pub point: DVec3,
    /// `∂S/∂u`.
    pub du: DVec3,
    /// `∂S/∂v`.
    pub dv: DVec3,
}

/// Second partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SecondPartials {
    /// `∂²S/∂u²`.
    pub duu: DVec3,
    /// `∂²S/∂u∂v`.
    pub duv: DVec3,
    /// `∂²S/∂v²`.
    pub dvv: DVec3,
}

/// Whether the surface closes on itself across a parameter direction, so
/// that the tessellator welds the seam instead of duplicating it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Closure {
    /// `S(u0, v) = S(u1, v)` for all `v`.
    pub u: bool,
    /// `S(u, v0) = S(u, v1)` for all `u`.
    pub v: bool,
}

/// The one trait every surface implements.
///
/// Implementations evaluate any `(u, v)` (clamping to the domain) without
/// panicking; validation happens in their constructors.
pub trait Surface {
    /// The parameter domain.
    fn domain(&self) -> SurfaceDomain;

    /// The point and first partial derivatives at `(u, v)`.
    fn partials(&self, u: f64, v: f64) -> Partials;

    /// The point `S(u, v)`. Override when a point alone is cheaper.
    fn point(&self, u: f64, v: f64) -> DVec3 {
        self.partials(u, v).point
    }

    /// Second partial derivatives where they are cheap to give; `None` otherwise.
    fn second_partials(&self, _u: f64, _v: f64) -> Option<SecondPartials> {
        None
    }

    /// Which parameter directions close on themselves.
    fn closure(&self) -> Closure {
        Closure::default()
    }

    /// Points and unit normals on the grid `us × vs` (row-major by u:
    /// index `a · |vs| + b`), into caller-owned buffers (cleared first).
    /// The default calls [`Surface::point`] and [`Surface::normal`]; kinds with
    /// a faster grid evaluator (NURBS: basis functions once per parameter)
    /// override it. Tessellation goes through here.
    fn sample_grid(
        &self,
        us: &[f64],
        vs: &[f64],
        points: &mut Vec<DVec3>,
        normals: &mut Vec<DVec3>,
    ) {
        points.clear();
        normals.clear();
        points.reserve(us.len() * vs.len());
        normals.reserve(us.len() * vs.len());
        for &u in us {
            for &v in vs {
                points.push(self.point(u, v));
                normals.push(self.normal(u, v));
            }
        }
    }

    /// Points only on the grid `us × vs` (row-major by u, as
    /// [`Surface::sample_grid`]), into a caller-owned buffer (cleared first).
    /// The default calls [`Surface::point`]; NURBS override it with their grid
    /// evaluator. The tessellator measures its chord deviation through here.
    fn sample_points_grid(&self, us: &[f64], vs: &[f64], points: &mut Vec<DVec3>) {
        points.clear();
        points.reserve(us.len() * vs.len());
        for &u in us {
            for &v in vs {
                points.push(self.point(u, v));
            }
        }
    }

    /// Interior parameter values where the surface may be less smooth (knot
    /// lines, patch boundaries), in increasing order, into caller-owned
    /// buffers (cleared first): `u` values and `v` values. Tessellators put
    /// grid lines there. The default is none.
    fn parameter_breaks_into(&self, u: &mut Vec<f64>, v: &mut Vec<f64>) {
        u.clear();
        v.clear();
    }

    /// The unit normal `S_u × S_v / |S_u × S_v|` (orientation: see the module
    /// docs), with the limit from inside the domain at degenerate points.
    fn normal(&self, u: f64, v: f64) -> DVec3 {
        let p = self.partials(u, v);
        if let Some(n) = unit_cross(p.du, p.dv) {
            return n;
        }
        degenerate_normal(self, u, v)
    }
}

/// A reference to a surface is the surface: every method forwards, so
/// `tessellate(&&s, …)` and a `Vec<&dyn Surface>` behave as `s` does.
impl<S: Surface + ?Sized> Surface for &S {
    forward_surface!(self => (**self));
}

/// A boxed surface (`Box<dyn Surface>` included) forwards every method.
impl<S: Surface + ?Sized> Surface for Box<S> {
    forward_surface!(self => (**self));
}

/// A shared surface (`Arc<dyn Surface + Send + Sync>` included) forwards
/// every method.
impl<S: Surface + ?Sized> Surface for std::sync::Arc<S> {
    forward_surface!(self => (**self));
}

/// `a × b` normalised, or `None` when it is degenerate: zero, not finite,
/// nearly parallel (`|a × b| ≤ 1e-12 |a||b|`), or one partial is rounding
/// noise next to the other (`|a| ≤ 1e-10 |b|` or vice versa — at a pole the
/// vanishing partial is ~1e-16, and its direction is meaningless).
#[inline]
#[must_use]
pub fn unit_cross(a: DVec3, b: DVec3) -> Option<DVec3> {
    let (la, lb) = (a.length(), b.length());
    if !(la > 1e-10 * lb && lb > 1e-10 * la) {
        return None;
    }
    let c = a.cross(b);
    let l = c.length();
    if l > 1e-12 * la * lb && l.is_finite() {
        Some(c / l)
    } else {
        None
    }
}

/// The normal at a degenerate point, approached from inside the domain.
///
/// Steps into the domain along u, v and the diagonals at shrinking
/// distances and averages the well-defined normals found at the smallest
/// distance that gives any. Falls back to `+z` only for a surface that is
/// degenerate everywhere near `(u, v)`.
pub fn degenerate_normal<S: Surface + ?Sized>(s: &S, u: f64, v: f64) -> DVec3 {
    let d = s.domain();
    let (u, v) = d.clamp(u, v);
    let (du, dv) = (d.u.1 - d.u.0, d.v.1 - d.v.0);
    // Direction into the domain along each axis.
    let su = if u >= 0.5 * (d.u.0 + d.u.1) { -1.0 } else { 1.0 };
    let sv = if v >= 0.5 * (d.v.0 + d.v.1) { -1.0 } else { 1.0 };
    for &eps in &[1e-7, 1e-5, 1e-3, 1e-2] {
        let mut acc = DVec3::ZERO;
        let mut found = 0;
        for &(a, b) in &[(0.0, 1.0), (1.0, 0.0), (1.0, 1.0), (0.0, -1.0), (-1.0, 0.0)] {
            let (uu, vv) = d.clamp(u + su * a * eps * du, v + sv * b * eps * dv);
            if uu == u && vv == v {
                continue;
            }
            let p = s.partials(uu, vv);
            if let Some(n) = unit_cross(p.du, p.dv) {
                acc += n;
                found += 1;
            }
        }
        if found > 0 {
            if let Some(n) = acc.try_normalize() {
                return n;
            }
        }
    }
    DVec3::Z
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit sphere by latitude/longitude, u = longitude, v = latitude from the south pole.
    struct LatLong;
    impl Surface for LatLong {
        fn domain(&self) -> SurfaceDomain {
            SurfaceDomain::new((0.0, std::f64::consts::TAU), (0.0, std::f64::consts::PI))
        }
        fn partials(&self, u: f64, v: f64) -> Partials {
            // theta = v - pi/2 latitude; outward normal with u × v ordering.
            let (su, cu) = u.sin_cos();
            let (sv, cv) = v.sin_cos();
            Partials {
                point: DVec3::new(sv * cu, -cv, sv * su) * 1.0,
                du: DVec3::new(-sv * su, 0.0, sv * cu),
                dv: DVec3::new(cv * cu, sv, cv * su),
            }
        }
    }

    #[test]
    fn degenerate_poles_get_the_limit_normal() {
        let s = LatLong;
        // Away from the poles the normal is the position (outward)...
        let n = s.normal(1.0, 1.0);
        assert!(
            (n - s.point(1.0, 1.0)).length() < 1e-12 || (n + s.point(1.0, 1.0)).length() < 1e-12
        );
        let outward = (n - s.point(1.0, 1.0)).length() < 1e-12;
        // ...and at the poles it is the limit, never NaN.
        for &u in &[0.0, 1.0, 3.0] {
            let south = s.normal(u, 0.0);
            let north = s.normal(u, std::f64::consts::PI);
            let sign = if outward { 1.0 } else { -1.0 };
            assert!((south - DVec3::new(0.0, -sign, 0.0)).length() < 1e-5, "{south:?}");
            assert!((north - DVec3::new(0.0, sign, 0.0)).length() < 1e-5, "{north:?}");
        }
    }

    #[test]
    fn domain_helpers() {
        let d = SurfaceDomain::new((1.0, 3.0), (-1.0, 1.0));
        assert_eq!(d.lerp(0.5, 0.5), (2.0, 0.0));
        assert_eq!(d.clamp(f64::NAN, 5.0), (1.0, 1.0));
        assert!(d.contains(3.0, -1.0) && !d.contains(3.1, 0.0));
    }
}
