//! Runtime SIMD dispatch for the hot evaluators.
//!
//! The default x86-64 target compiles for SSE2: two `f64` lanes and no fused
//! multiply–add. Nearly every x86-64 processor of the last ten years also has
//! AVX2 and FMA (four lanes, and `a·b + c` in one rounding), which the
//! default build cannot use. The evaluators that dominate tessellation and
//! sampling — NURBS surface grids ([`NurbsSurface::sample_grid`],
//! [`NurbsSurface::sample_points_grid`]), scattered surface batches
//! ([`NurbsSurface::points_into`]) and curve batches
//! ([`NurbsCurve::points_into`]) — therefore detect at run time what the
//! processor offers and run one of two builds of the same code:
//!
//! * [`SimdLevel::Scalar`]: the portable build, `a·b + c` as a multiply and
//!   an add (two roundings), on every target.
//! * [`SimdLevel::Avx2Fma`] (x86-64 only): the same code compiled with AVX2
//!   and FMA enabled, where every multiply–add of the control-point sums is
//!   one fused operation.
//!
//! # Agreement between the paths
//!
//! The two paths do the same operations in the same order, except that a
//! fused multiply–add rounds once where the scalar path rounds twice. A sum
//! of `k` products therefore differs by at most about `k` units in the last
//! place of the largest partial sum; for the weighted control-point sums of
//! the evaluators (`k ≤ (p + 1)(q + 1)` terms, then one division by the
//! weight), the property tests bound the difference by
//! `64 · ε · (|S| + scale of the net)`, `ε = 2⁻⁵²`, for degrees 1 to 7,
//! rational and not, at knots and between them. Which path ran never changes
//! a span, a basis function or a branch, only the last bits of a sum.
//!
//! # Mechanism
//!
//! The crate forbids `unsafe` code. Calling code compiled for features the
//! build does not assume needs `unsafe` at the call, so the dispatch goes
//! through [`pulp`], whose `x86::V3` token is created only after the
//! features are detected and whose `vectorize` runs a closure inside a
//! function compiled with them; the `unsafe` is in that one audited crate,
//! not here. The kernels are `#[inline(always)]` so that they are compiled
//! into that function, with `f64::mul_add` (a single `vfmadd` there)
//! in the fused kernels and `a * b + c` in the plain ones.
//!
//! # Choosing the path
//!
//! [`level`] is [`detected`] unless the environment variable
//! `ARMATURE_SIMD=scalar` was set when it was first read, or the calling
//! thread is inside [`with_level`]. The test suite runs once with
//! `ARMATURE_SIMD=scalar` to check the differential tests on both paths.
//!
//! [`NurbsSurface::sample_grid`]: crate::surface::NurbsSurface::sample_grid
//! [`NurbsSurface::sample_points_grid`]: crate::surface::NurbsSurface::sample_points_grid
//! [`NurbsCurve::points_into`]: crate::curve::NurbsCurve::points_into
//! [`NurbsSurface::points_into`]: crate::surface::NurbsSurface::points_into

use std::cell::Cell;
use std::sync::OnceLock;

/// Which build of the evaluators runs (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SimdLevel {
    /// The portable build: SSE2 on x86-64, no fused multiply–add.
    Scalar,
    /// x86-64 with AVX2 and FMA: four `f64` lanes, fused multiply–add.
    Avx2Fma,
}

impl SimdLevel {
    /// `f64` lanes of one vector register at this level (SSE2: 2, AVX2: 4).
    #[must_use]
    pub const fn f64_lanes(self) -> usize {
        match self {
            Self::Scalar => 2,
            Self::Avx2Fma => 4,
        }
    }

    /// Whether multiply–adds are fused at this level.
    #[must_use]
    pub const fn fma(self) -> bool {
        matches!(self, Self::Avx2Fma)
    }

    /// A short name: `"scalar"` or `"avx2+fma"`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Scalar => "scalar",
            Self::Avx2Fma => "avx2+fma",
        }
    }
}

impl std::fmt::Display for SimdLevel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The best level this processor supports.
#[must_use]
pub fn detected() -> SimdLevel {
    #[cfg(target_arch = "x86_64")]
    {
        if pulp::x86::V3::is_available() {
            return SimdLevel::Avx2Fma;
        }
    }
    SimdLevel::Scalar
}

/// The level of the process: [`detected`], or [`SimdLevel::Scalar`] when
/// `ARMATURE_SIMD=scalar` (read once).
fn process_level() -> SimdLevel {
    static LEVEL: OnceLock<SimdLevel> = OnceLock::new();
    *LEVEL.get_or_init(|| match std::env::var("ARMATURE_SIMD") {
        Ok(v) if v.eq_ignore_ascii_case("scalar") => SimdLevel::Scalar,
        _ => detected(),
    })
}

thread_local! {
    static OVERRIDE: Cell<Option<SimdLevel>> = const { Cell::new(None) };
}

/// The level the evaluators use on this thread now (see the
/// [module docs](self)).
#[must_use]
pub fn level() -> SimdLevel {
    OVERRIDE.with(Cell::get).unwrap_or_else(process_level)
}

/// Run `f` with the evaluators on this thread at `level` (at most the
/// [`detected`] one: asking for more than the processor has gives
/// [`detected`]). Threads that `f` starts, rayon's pool included, keep the
/// process level.
///
/// ```
/// use armature::simd::{with_level, level, SimdLevel};
/// with_level(SimdLevel::Scalar, || assert_eq!(level(), SimdLevel::Scalar));
/// ```
pub fn with_level<R>(level: SimdLevel, f: impl FnOnce() -> R) -> R {
    let level = if level == SimdLevel::Avx2Fma { detected() } else { level };
    struct Restore(Option<SimdLevel>);
    impl Drop for Restore {
        fn drop(&mut self) {
            OVERRIDE.with(|o| o.set(self.0));
        }
    }
    let _restore = Restore(OVERRIDE.with(|o| o.replace(Some(level))));
    f()
}

/// How a kernel multiplies and adds: [`Plain`] or [`Fused`].
pub(crate) trait Madd: Copy {
    /// `a·b + c`.
    fn madd(a: f64, b: f64, c: f64) -> f64;

    /// `acc + x·s` for a vector.
    fn vmadd<V: crate::math::Vector>(x: V, s: f64, acc: V) -> V;

    /// `acc[i] += x[i]·s` for four lanes.
    #[inline(always)]
    fn madd4(acc: &mut [f64; 4], x: [f64; 4], s: f64) {
        for i in 0..4 {
            acc[i] = Self::madd(x[i], s, acc[i]);
        }
    }
}

/// A multiply and an add, rounded twice (the portable path).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Plain;

impl Madd for Plain {
    #[inline(always)]
    fn madd(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }

    #[inline(always)]
    fn vmadd<V: crate::math::Vector>(x: V, s: f64, acc: V) -> V {
        acc + x * s
    }
}

/// One fused multiply–add, rounded once (only inside code compiled with
/// FMA: elsewhere `mul_add` is a slow library call).
#[derive(Debug, Clone, Copy)]
#[cfg_attr(
    not(target_arch = "x86_64"),
    expect(dead_code, reason = "only the x86-64 AVX2 + FMA path and the tests use it")
)]
pub(crate) struct Fused;

impl Madd for Fused {
    #[inline(always)]
    fn madd(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }

    #[inline(always)]
    fn vmadd<V: crate::math::Vector>(x: V, s: f64, acc: V) -> V {
        x.mul_add_fused(s, acc)
    }
}

/// A computation generic in its multiply–add, run by [`dispatch`].
pub(crate) trait Kernel {
    /// What it returns.
    type Output;
    /// Run with `M`; must be `#[inline(always)]`, as must everything hot
    /// that it calls, so that it is compiled into the dispatch's
    /// feature-enabled function.
    fn run<M: Madd>(self) -> Self::Output;
}

/// The kernel inside pulp's AVX2 + FMA function.
#[cfg(target_arch = "x86_64")]
struct Avx2<K>(K);

#[cfg(target_arch = "x86_64")]
impl<K: Kernel> pulp::NullaryFnOnce for Avx2<K> {
    type Output = K::Output;

    #[inline(always)]
    fn call(self) -> K::Output {
        self.0.run::<Fused>()
    }
}

/// Run `kernel` at the thread's [`level`].
#[inline]
pub(crate) fn dispatch<K: Kernel>(kernel: K) -> K::Output {
    dispatch_at(level(), kernel)
}

/// Run `kernel` at `level` (a level read once on the calling thread, for
/// work shared out to other threads).
#[inline]
pub(crate) fn dispatch_at<K: Kernel>(level: SimdLevel, kernel: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    if level == SimdLevel::Avx2Fma {
        if let Some(v3) = pulp::x86::V3::try_new() {
            return v3.vectorize(Avx2(kernel));
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = level;
    kernel.run::<Plain>()
}

#[cfg(test)]
#[path = "simd_tests.rs"]
mod paths;

#[cfg(test)]
mod tests {
    use super::*;

    struct Dot<'a>(&'a [f64], &'a [f64]);

    impl Kernel for Dot<'_> {
        type Output = f64;
        #[inline(always)]
        fn run<M: Madd>(self) -> f64 {
            self.0.iter().zip(self.1).fold(0.0, |acc, (a, b)| M::madd(*a, *b, acc))
        }
    }

    #[test]
    fn the_override_is_scoped_and_restored() {
        let outer = level();
        with_level(SimdLevel::Scalar, || {
            assert_eq!(level(), SimdLevel::Scalar);
            with_level(SimdLevel::Avx2Fma, || assert_eq!(level(), detected()));
            assert_eq!(level(), SimdLevel::Scalar);
        });
        assert_eq!(level(), outer);
    }

    #[test]
    fn fused_rounds_once_where_plain_rounds_twice() {
        // (1 + 2⁻³⁰)² − (1 + 2⁻²⁹) = 2⁻⁶⁰ exactly; the plain product rounds
        // 2⁻⁶⁰ away first.
        let a = 1.0 + 2f64.powi(-30);
        let c = -(1.0 + 2f64.powi(-29));
        assert_eq!(Plain::madd(a, a, c), 0.0);
        assert_eq!(Fused::madd(a, a, c), 2f64.powi(-60));
        let (x, y) = ([a], [a]);
        let scalar = with_level(SimdLevel::Scalar, || dispatch(Dot(&x, &y)));
        assert_eq!(scalar, a * a);
        let best = with_level(SimdLevel::Avx2Fma, || dispatch(Dot(&x, &y)));
        assert_eq!(best, a.mul_add(a, 0.0));
        // With c: the detected path fuses exactly when the processor can.
        struct Fma3(f64, f64, f64);
        impl Kernel for Fma3 {
            type Output = f64;
            #[inline(always)]
            fn run<M: Madd>(self) -> f64 {
                M::madd(self.0, self.1, self.2)
            }
        }
        let got = with_level(SimdLevel::Avx2Fma, || dispatch(Fma3(a, a, c)));
        let want = if detected().fma() { 2f64.powi(-60) } else { 0.0 };
        assert_eq!(got, want);
    }
}
