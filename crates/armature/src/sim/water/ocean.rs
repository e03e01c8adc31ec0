//! The FFT ocean of Tessendorf ("Simulating Ocean Water", SIGGRAPH course
//! notes, 2001): the statistical sea past Chapter 21's wave trains
//! ("Modeling Techniques"), as used in film and games.
//!
//! ## The model
//!
//! A periodic patch of side `L` is sampled on an `N × N` grid (node
//! `(i·L/N, j·L/N)`, row-major `j·N + i`). Its height is a sum of
//! `N²` plane waves with the wave vectors of the grid,
//! `k = 2π (m, n) / L`, `m, n ∈ −N/2..N/2`:
//!
//! `h(x, t) = Σ_k h̃(k, t) · e^{i k·x}`.
//!
//! * **Initial amplitudes**: `h̃₀(k) = (ξr + i ξi)/√2 · √P(k)`, with
//!   independent standard Gaussian `ξr, ξi` (Box–Muller on
//!   [`SplitMix64`], seeded). The draws are stored,
//!   so [`Ocean::set_wind`] rescales the *same* sea: a storm builds
//!   continuously. `⟨|h̃₀(k)|²⟩ = P(k)`.
//! * **Spectrum** [`Spectrum::Phillips`]:
//!   `P(k) = A · e^{−1/(k L_w)²} / k⁴ · |k̂·ŵ|² · e^{−k² l²}`, with
//!   `L_w = V²/g` the largest wave a wind of speed `V` raises, `ŵ` its
//!   direction and `l` the small-wave cut-off. [`Spectrum::Jonswap`]
//!   (Hasselmann et al., 1973) is the fetch-limited spectrum of the North
//!   Sea measurements, `S(ω) = α g² ω⁻⁵ e^{−5/4 (ω_p/ω)⁴} γ^r`,
//!   `r = e^{−(ω−ω_p)²/(2σ²ω_p²)}`, `α = 0.076 (V²/(F g))^0.22`,
//!   `ω_p = 22 (g²/(V F))^{1/3}`, `σ = 0.07` below the peak and `0.09` above,
//!   spread over directions by `cos²θ / π` and converted to wave numbers
//!   (`F(k) = S(ω) ω'(k) / k · cos²θ/π`); its grid value is
//!   `P(k) = F(k) Δk² / 2` (`Δk = 2π/L`), so that the mean square height is
//!   `∫ S dω`, independent of the grid.
//! * **Dispersion**: `ω(k) = √(g k tanh(k d))` over depth `d`, `√(g k)` in
//!   deep water (`depth: None`).
//! * **Evolution**: `h̃(k, t) = h̃₀(k) e^{iωt} + conj(h̃₀(−k)) e^{−iωt}`,
//!   Hermitian (`h̃(−k) = conj h̃(k)`), so the sum is real. The phase `ωt` is
//!   reduced modulo 2π in `f64`, so a sea a day old (`t = 10⁵ s`) is as
//!   accurate as a new one.
//! * **Fields**: slopes `∇h ↔ i k h̃`, the choppy displacement
//!   `D ↔ −i k̂ h̃` (applied scaled by the choppiness `λ`, which sharpens the
//!   crests), and its derivatives `∂D_x/∂x ↔ k_x²/k h̃`, `∂D_z/∂z ↔ k_z²/k h̃`,
//!   `∂D_x/∂z = ∂D_z/∂x ↔ k_x k_z/k h̃`, which give the Jacobian determinant
//!   `J = (1 + λ∂D_x/∂x)(1 + λ∂D_z/∂z) − (λ ∂D_x/∂z)²` of the horizontal map;
//!   `J < 1` where the surface compresses and `J < 0` where it folds over
//!   (where foam goes). Its mean over the patch is exactly 1.
//!
//! ## The grid and its transforms
//!
//! The bins are stored in FFT order (index `a` is `m = a` for `a < N/2`,
//! `a − N` above). The Nyquist row and column (`m = −N/2` or `n = −N/2`) have
//! no partner `−k` on the grid, so their amplitudes are zero, as is the DC
//! term: every spectrum is then exactly Hermitian, and the inverse
//! transforms are real to round-off ([`Ocean::max_imaginary`]).
//!
//! One frame ([`Ocean::set_time`]) fills eight real fields (height, two
//! slopes, two displacements, three displacement derivatives). Each is real,
//! so two share one complex transform: the inverse FFT of `A + iB` (`A`, `B`
//! Hermitian) is `a + i b`. The frame is four complex 2-D inverse FFTs, each
//! rows (one batched `rustfft` call over the contiguous rows), a blocked
//! transposition, rows again. The spectrum is written transposed, so one
//! transposition per transform suffices. Plans and buffers are made once in
//! [`Ocean::new`]; a frame allocates nothing.
//!
//! ## As a surface
//!
//! [`Ocean`] is a [`Surface`] over the unit square of one patch (`u` along
//! z, `v` along x, as [`At`](super::At)): bilinear interpolation on the
//! periodic grid (the last cell wraps to the first node, so patches tile
//! seamlessly), the point `(x + λD_x, h, z + λD_z)`, the partials
//! `∂/∂x = (1 + λ∂D_x/∂x, ∂h/∂x, λ∂D_z/∂x)` and
//! `∂/∂z = (λ∂D_x/∂z, ∂h/∂z, 1 + λ∂D_z/∂z)` interpolated from the
//! transformed fields.
//!
//! ```
//! use armature::sim::water::{Ocean, OceanOptions};
//! let mut sea = Ocean::new(&OceanOptions { size: 32, ..OceanOptions::DEFAULT })?;
//! sea.set_time(2.5);
//! // The heights are real and the patch has a few decimetres of sea.
//! assert!(sea.max_imaginary() <= 1e-6 * sea.height_scale());
//! assert!(sea.height_scale() > 0.05 && sea.height_scale() < 2.0);
//! // The Jacobian of the choppy map averages to one over the patch.
//! let mean_j: f32 = sea.jacobian().iter().sum::<f32>() / sea.jacobian().len() as f32;
//! assert!((mean_j - 1.0).abs() < 1e-4);
//! # Ok::<(), armature::SimError>(())
//! ```

use super::{Extent, WaterSample, GRAVITY};
use crate::error::SimError;
use crate::limits::Limits;
use crate::rng::SplitMix64;
use crate::surface::{Partials, Surface, SurfaceDomain};
use crate::validate;
use glam::{DVec3, Vec2, Vec3};
use rustfft::num_complex::Complex32;
use rustfft::{Fft, FftPlanner};
use std::f64::consts::{FRAC_PI_2, TAU};
use std::sync::Arc;

/// The largest grid side [`Ocean`] takes.
pub const MAX_OCEAN_SIZE: usize = 1024;

/// The wave spectrum an [`Ocean`] draws its amplitudes from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "kind", rename_all = "snake_case"))]
pub enum Spectrum {
    /// Tessendorf's Phillips spectrum
    /// `A e^{−1/(k L_w)²} / k⁴ |k̂·ŵ|² e^{−k²l²}` (see the
    /// [module docs](self)); `A` is [`OceanOptions::amplitude`].
    #[default]
    Phillips,
    /// The JONSWAP spectrum (Hasselmann et al., 1973) of a wind over a fetch,
    /// with a `cos²θ` spread; [`OceanOptions::amplitude`] is not used (the
    /// level is α from wind speed and fetch).
    Jonswap {
        /// Peak enhancement factor `γ ≥ 1` (3.3 for the mean JONSWAP sea;
        /// 1 gives the Pierson–Moskowitz shape).
        gamma: f32,
        /// Fetch `F` (m): the distance over which the wind has blown.
        fetch: f32,
    },
}

/// The options of an [`Ocean`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct OceanOptions {
    /// Grid side `N`: a power of two in `4..=1024` (and `N²` within
    /// [`Limits::max_vertices`]).
    pub size: usize,
    /// Patch side `L` (m), positive.
    pub length: f32,
    /// Wind velocity `(x, z)` (m/s), finite and non-zero.
    pub wind: [f32; 2],
    /// Phillips constant `A` (non-negative; grid normalisation of
    /// Tessendorf 2001: `⟨|h̃₀|²⟩ = P(k)` per bin).
    pub amplitude: f32,
    /// Small-wave cut-off length `l` (m), non-negative.
    pub small_wave: f32,
    /// Water depth `d` (m), positive; `None` is deep water.
    pub depth: Option<f32>,
    /// Choppiness `λ ≥ 0`: the scale of the horizontal displacement.
    pub choppiness: f32,
    /// Gravity `g` (m/s²), positive.
    pub gravity: f32,
    /// Seed of the Gaussian draws.
    pub seed: u64,
    /// The spectrum.
    pub spectrum: Spectrum,
}

impl OceanOptions {
    /// `N = 128` over `L = 100 m`, a 12 m/s wind along +x, Phillips with
    /// `A = 1e-7` — a sea of significant wave height `4 h_rms ≈ 0.4 m` on this
    /// grid — cut off below `l = 5 cm`, deep water, `λ = 1`, `g = 9.81`,
    /// seed 1.
    pub const DEFAULT: Self = Self {
        size: 128,
        length: 100.0,
        wind: [12.0, 0.0],
        amplitude: 1e-7,
        small_wave: 0.05,
        depth: None,
        choppiness: 1.0,
        gravity: GRAVITY,
        seed: 1,
        spectrum: Spectrum::Phillips,
    };

    /// Check every field.
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming the field (`"size"`, `"length"`,
    /// `"wind"`, `"amplitude"`, `"small_wave"`, `"depth"`, `"choppiness"`,
    /// `"gravity"`, `"spectrum.gamma"`, `"spectrum.fetch"`), or
    /// [`SimError::Limit`] when `size²` is above the vertex limit.
    pub fn validate(&self) -> Result<(), SimError> {
        let n = self.size;
        if !(4..=MAX_OCEAN_SIZE).contains(&n) || !n.is_power_of_two() {
            return validate::count("size", "a power of two in 4..=1024", n);
        }
        Limits::current().check_vertices("ocean grid", (n * n) as u64)?;
        validate::positive("length", f64::from(self.length))?;
        check_wind(self.wind)?;
        validate::non_negative("amplitude", f64::from(self.amplitude))?;
        validate::non_negative("small_wave", f64::from(self.small_wave))?;
        if let Some(d) = self.depth {
            validate::positive("depth", f64::from(d))?;
        }
        validate::non_negative("choppiness", f64::from(self.choppiness))?;
        validate::positive("gravity", f64::from(self.gravity))?;
        if let Spectrum::Jonswap { gamma, fetch } = self.spectrum {
            let g = f64::from(gamma);
            if !(g.is_finite() && g >= 1.0) {
                return validate::scalar("spectrum.gamma", "finite and at least 1", g);
            }
            validate::positive("spectrum.fetch", f64::from(fetch))?;
        }
        Ok(())
    }
}

impl Default for OceanOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

fn check_wind(wind: [f32; 2]) -> Result<(), SimError> {
    let (x, z) = (f64::from(wind[0]), f64::from(wind[1]));
    if x.is_finite() && z.is_finite() && (x != 0.0 || z != 0.0) && x.hypot(z).is_finite() {
        Ok(())
    } else {
        validate::vector("wind", "finite and non-zero", &[x, z])
    }
}

/// `(sin x, cos x)` for `x ∈ [0, 2π)`: quadrant reduction and Taylor
/// polynomials on `[−π/4, π/4]` (error below 2e-9), cheaper than the
/// library's and as good as `f32` needs.
#[inline]
fn sin_cos(x: f64) -> (f64, f64) {
    let q = (x * (1.0 / FRAC_PI_2)).round();
    let r = x - q * FRAC_PI_2;
    let r2 = r * r;
    let s = r
        * (1.0
            + r2 * (-1.0 / 6.0
                + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (1.0 / 362_880.0)))));
    let c = 1.0
        + r2 * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40_320.0 + r2 * (-1.0 / 3_628_800.0)))));
    match (q as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// One standard Gaussian pair (Box–Muller).
fn gaussian_pair(rng: &mut SplitMix64) -> (f32, f32) {
    // 1 − U ∈ (0, 1], so the logarithm is finite.
    let u1 = 1.0 - rng.next_f64();
    let u2 = rng.next_f64();
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (TAU * u2).sin_cos();
    ((r * c) as f32, (r * s) as f32)
}

/// An FFT ocean patch; see the [module docs](self).
#[derive(Clone)]
pub struct Ocean {
    options: OceanOptions,
    n: usize,
    time: f32,
    /// Gaussian draws `(ξr + iξi)/√2` per bin (zero at DC and Nyquist).
    xi: Vec<Complex32>,
    /// `h̃₀(k)` per bin, row-major `b·N + a` (`a` along kx).
    h0: Vec<Complex32>,
    /// `conj(h̃₀(−k))` per bin.
    h0_minus_conj: Vec<Complex32>,
    /// `ω(k)` per bin, `f64` for the phase.
    omega: Vec<f64>,
    /// `(kx, kz, 1/k)` per bin (`1/k = 0` at DC and Nyquist).
    kvec: Vec<[f32; 3]>,
    heights: Vec<f32>,
    slopes: Vec<Vec2>,
    displacements: Vec<Vec2>,
    /// `(λ∂Dx/∂x, λ∂Dz/∂z, λ∂Dx/∂z)` per node.
    gradients: Vec<Vec3>,
    jacobian: Vec<f32>,
    rms: f32,
    /// `h̃(k, t)` of the last frame, row-major by bin.
    spec: Vec<Complex32>,
    fft: Arc<dyn Fft<f32>>,
    work: Vec<Complex32>,
    transposed: Vec<Complex32>,
    scratch: Vec<Complex32>,
}

impl std::fmt::Debug for Ocean {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ocean")
            .field("options", &self.options)
            .field("time", &self.time)
            .field("height_scale", &self.height_scale())
            .finish_non_exhaustive()
    }
}

/// The signed frequency index of FFT bin `a` of `n`.
#[inline]
fn signed(a: usize, n: usize) -> i64 {
    if a < n / 2 {
        a as i64
    } else {
        a as i64 - n as i64
    }
}

impl Ocean {
    /// An ocean patch at time 0 (all fields evaluated).
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming the field of `options` out of range
    /// (see [`OceanOptions::validate`]), [`SimError::Limit`] for a grid past
    /// the vertex limit.
    pub fn new(options: &OceanOptions) -> Result<Self, SimError> {
        options.validate()?;
        let n = options.size;
        let nn = n * n;
        let dk = TAU / f64::from(options.length);
        let mut rng = SplitMix64::new(options.seed);
        let mut xi = vec![Complex32::new(0.0, 0.0); nn];
        let mut kvec = vec![[0.0f32; 3]; nn];
        let half = n / 2;
        for b in 0..n {
            for a in 0..n {
                // Draw for every bin in order, so the sequence does not depend
                // on which bins are zeroed.
                let (xr, xi_) = gaussian_pair(&mut rng);
                let idx = b * n + a;
                if a == half || b == half || (a == 0 && b == 0) {
                    continue;
                }
                xi[idx] = Complex32::new(xr, xi_) * std::f32::consts::FRAC_1_SQRT_2;
                let kx = signed(a, n) as f64 * dk;
                let kz = signed(b, n) as f64 * dk;
                let k = kx.hypot(kz);
                kvec[idx] = [kx as f32, kz as f32, (1.0 / k) as f32];
            }
        }
        let fft = FftPlanner::<f32>::new().plan_fft_inverse(n);
        let scratch = vec![Complex32::new(0.0, 0.0); fft.get_inplace_scratch_len()];
        let mut ocean = Self {
            options: *options,
            n,
            time: 0.0,
            xi,
            h0: vec![Complex32::new(0.0, 0.0); nn],
            h0_minus_conj: vec![Complex32::new(0.0, 0.0); nn],
            omega: vec![0.0; nn],
            kvec,
            heights: vec![0.0; nn],
            slopes: vec![Vec2::ZERO; nn],
            displacements: vec![Vec2::ZERO; nn],
            gradients: vec![Vec3::ZERO; nn],
            jacobian: vec![1.0; nn],
            rms: 0.0,
            spec: vec![Complex32::new(0.0, 0.0); nn],
            fft,
            work: vec![Complex32::new(0.0, 0.0); nn],
            transposed: vec![Complex32::new(0.0, 0.0); nn],
            scratch,
        };
        for b in 0..n {
            for a in 0..n {
                let idx = b * n + a;
                let kx = signed(a, n) as f64 * dk;
                let kz = signed(b, n) as f64 * dk;
                ocean.omega[idx] = ocean.omega_f64(kx.hypot(kz));
            }
        }
        ocean.rebuild_amplitudes();
        ocean.set_time(0.0);
        Ok(ocean)
    }

    /// The options the ocean was made with (the wind as last set).
    #[must_use]
    pub fn options(&self) -> &OceanOptions {
        &self.options
    }

    /// Grid side `N`.
    #[must_use]
    pub fn size(&self) -> usize {
        self.n
    }

    /// `h̃₀ = ξ √P(k)` from the stored draws and the current spectrum.
    // Parallel arrays indexed by bin read more plainly than four zips.
    #[allow(
        clippy::needless_range_loop,
        reason = "the index addresses several parallel bin arrays"
    )]
    fn rebuild_amplitudes(&mut self) {
        let n = self.n;
        for idx in 0..n * n {
            let [kx, kz, _] = self.kvec[idx];
            let p =
                if self.xi[idx] == Complex32::new(0.0, 0.0) { 0.0 } else { self.spectrum(kx, kz) };
            self.h0[idx] = self.xi[idx] * p.sqrt();
        }
        for b in 0..n {
            for a in 0..n {
                let m = ((n - b) % n) * n + (n - a) % n;
                self.h0_minus_conj[b * n + a] = self.h0[m].conj();
            }
        }
    }

    /// Change the wind: the same random draws under the new spectrum, so a
    /// sea builds continuously as the wind rises. The fields keep showing
    /// the old wind until the next [`Ocean::set_time`].
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `wind` when it is zero or not finite.
    pub fn set_wind(&mut self, wind: [f32; 2]) -> Result<(), SimError> {
        check_wind(wind)?;
        self.options.wind = wind;
        self.rebuild_amplitudes();
        Ok(())
    }

    /// The spectrum `P(k)` at wave vector `(kx, kz)` (rad/m), in the grid
    /// normalisation `⟨|h̃₀(k)|²⟩ = P(k)`; 0 at `k = 0` and for non-finite
    /// input.
    #[must_use]
    pub fn spectrum(&self, kx: f32, kz: f32) -> f32 {
        let o = &self.options;
        let (kx, kz) = (f64::from(kx), f64::from(kz));
        let k2 = kx * kx + kz * kz;
        if !(k2 > 0.0 && k2.is_finite()) {
            return 0.0;
        }
        let k = k2.sqrt();
        let g = f64::from(o.gravity);
        let (wx, wz) = (f64::from(o.wind[0]), f64::from(o.wind[1]));
        let v = wx.hypot(wz);
        let cos = (kx * wx + kz * wz) / (k * v);
        let l = f64::from(o.small_wave);
        let cut = (-k2 * l * l).exp();
        let p = match o.spectrum {
            Spectrum::Phillips => {
                let lw = v * v / g;
                f64::from(o.amplitude) * (-1.0 / (k2 * lw * lw)).exp() / (k2 * k2) * cos * cos * cut
            }
            Spectrum::Jonswap { gamma, fetch } => {
                let fetch = f64::from(fetch);
                let alpha = 0.076 * (v * v / (fetch * g)).powf(0.22);
                let wp = 22.0 * (g * g / (v * fetch)).cbrt();
                let w = self.omega_f64(k);
                // dω/dk of √(g k tanh(k d)).
                let dw = match o.depth {
                    None => 0.5 * g / w,
                    Some(d) => {
                        let d = f64::from(d);
                        let t = (k * d).tanh();
                        g * (t + k * d * (1.0 - t * t)) / (2.0 * w)
                    }
                };
                let sigma = if w <= wp { 0.07 } else { 0.09 };
                let r = (-(w - wp).powi(2) / (2.0 * sigma * sigma * wp * wp)).exp();
                let s = alpha * g * g / w.powi(5)
                    * (-1.25 * (wp / w).powi(4)).exp()
                    * f64::from(gamma).powf(r);
                let dk = TAU / f64::from(o.length);
                s * dw / k * cos * cos / std::f64::consts::PI * dk * dk * 0.5 * cut
            }
        };
        if p.is_finite() {
            p as f32
        } else {
            0.0
        }
    }

    fn omega_f64(&self, k: f64) -> f64 {
        let g = f64::from(self.options.gravity);
        match self.options.depth {
            None => (g * k).sqrt(),
            Some(d) => (g * k * (k * f64::from(d)).tanh()).sqrt(),
        }
    }

    /// The dispersion relation `ω(k) = √(g k tanh(k d))` (deep water:
    /// `√(g k)`), rad/s; 0 for `k ≤ 0` or NaN.
    #[must_use]
    pub fn omega(&self, k: f32) -> f32 {
        if k > 0.0 && k.is_finite() {
            self.omega_f64(f64::from(k)) as f32
        } else {
            0.0
        }
    }

    /// `h̃₀(k)` per bin, row-major `b·N + a` with `kx = 2π m(a)/L`,
    /// `kz = 2π m(b)/L` and `m(a) = a` below `N/2`, `a − N` from it.
    #[must_use]
    pub fn amplitude0(&self) -> &[Complex32] {
        &self.h0
    }

    /// The wave vector `(kx, kz)` of bin `idx` (layout of
    /// [`Ocean::amplitude0`]); `(0, 0)` for the zeroed DC and Nyquist bins.
    #[must_use]
    pub fn wave_vector(&self, idx: usize) -> Vec2 {
        self.kvec.get(idx).map_or(Vec2::ZERO, |k| Vec2::new(k[0], k[1]))
    }

    #[inline]
    fn bin_at(&self, idx: usize, t: f64) -> Complex32 {
        let (s, c) = sin_cos((self.omega[idx] * t).rem_euclid(TAU));
        let e = Complex32::new(c as f32, s as f32);
        self.h0[idx] * e + self.h0_minus_conj[idx] * e.conj()
    }

    /// `h̃(k, t)` per bin (layout of [`Ocean::amplitude0`]) into `out`
    /// (resized).
    pub fn spectrum_at_time(&self, t: f32, out: &mut Vec<Complex32>) {
        let t = if t.is_finite() { f64::from(t) } else { 0.0 };
        out.clear();
        out.extend((0..self.n * self.n).map(|idx| self.bin_at(idx, t)));
    }

    /// Evaluate every field at time `t` (s; non-finite is taken as 0): four
    /// packed inverse 2-D FFTs. The surface shows this time.
    #[allow(
        clippy::needless_range_loop,
        reason = "the index addresses several parallel bin arrays"
    )]
    pub fn set_time(&mut self, t: f32) {
        let t = if t.is_finite() { t } else { 0.0 };
        self.time = t;
        let tt = f64::from(t);
        let n = self.n;
        let lambda = self.options.choppiness;
        for idx in 0..n * n {
            self.spec[idx] = self.bin_at(idx, tt);
        }
        // Four packed transforms: (h, ∂h/∂x), (∂h/∂z, Dx), (Dz, ∂Dx/∂x),
        // (∂Dz/∂z, ∂Dx/∂z); the packed spectrum is A + iB.
        for pass in 0..4 {
            // The spectrum, transposed: work[a·N + b].
            for b in 0..n {
                for a in 0..n {
                    let idx = b * n + a;
                    let h = self.spec[idx];
                    let [kx, kz, ik] = self.kvec[idx];
                    let (ar, ai, br, bi) = match pass {
                        // A = h̃, B = i kx h̃.
                        0 => (1.0, 0.0, 0.0, kx),
                        // A = i kz h̃, B = −i kx/k h̃.
                        1 => (0.0, kz, 0.0, -kx * ik),
                        // A = −i kz/k h̃, B = kx²/k h̃.
                        2 => (0.0, -kz * ik, kx * kx * ik, 0.0),
                        // A = kz²/k h̃, B = kx kz/k h̃.
                        _ => (kz * kz * ik, 0.0, kx * kz * ik, 0.0),
                    };
                    // (A + iB) = (ar + i ai) h̃ + i (br + i bi) h̃.
                    let m = Complex32::new(ar - bi, ai + br);
                    self.work[a * n + b] = m * h;
                }
            }
            self.fft.process_with_scratch(&mut self.work, &mut self.scratch);
            transpose(&self.work, &mut self.transposed, n);
            self.fft.process_with_scratch(&mut self.transposed, &mut self.scratch);
            let out = &self.transposed;
            match pass {
                0 => {
                    for (i, c) in out.iter().enumerate() {
                        self.heights[i] = c.re;
                        self.slopes[i].x = c.im;
                    }
                }
                1 => {
                    for (i, c) in out.iter().enumerate() {
                        self.slopes[i].y = c.re;
                        self.displacements[i].x = lambda * c.im;
                    }
                }
                2 => {
                    for (i, c) in out.iter().enumerate() {
                        self.displacements[i].y = lambda * c.re;
                        self.gradients[i].x = lambda * c.im;
                    }
                }
                _ => {
                    for (i, c) in out.iter().enumerate() {
                        let g = &mut self.gradients[i];
                        g.y = lambda * c.re;
                        g.z = lambda * c.im;
                        self.jacobian[i] = (1.0 + g.x) * (1.0 + g.y) - g.z * g.z;
                    }
                }
            }
        }
        let ms: f64 =
            self.heights.iter().map(|&h| f64::from(h) * f64::from(h)).sum::<f64>() / (n * n) as f64;
        self.rms = ms.sqrt() as f32;
    }

    /// The time the fields show (s).
    #[must_use]
    pub fn time(&self) -> f32 {
        self.time
    }

    /// Heights `h` per node, row-major `j·N + i`, node `(i·L/N, j·L/N)`.
    #[must_use]
    pub fn heights(&self) -> &[f32] {
        &self.heights
    }

    /// Slopes `(∂h/∂x, ∂h/∂z)` per node.
    #[must_use]
    pub fn slopes(&self) -> &[Vec2] {
        &self.slopes
    }

    /// The horizontal displacement as applied, `λ (D_x, D_z)` (m), per node:
    /// node `(x, z)` moves to `(x + d.x, h, z + d.y)`.
    #[must_use]
    pub fn displacements(&self) -> &[Vec2] {
        &self.displacements
    }

    /// `(λ∂D_x/∂x, λ∂D_z/∂z, λ∂D_x/∂z)` per node (`∂D_x/∂z = ∂D_z/∂x`).
    #[must_use]
    pub fn displacement_gradients(&self) -> &[Vec3] {
        &self.gradients
    }

    /// The Jacobian determinant `J` of the choppy map per node (see the
    /// [module docs](self)): below 0 where the surface folds.
    #[must_use]
    pub fn jacobian(&self) -> &[f32] {
        &self.jacobian
    }

    /// The largest **absolute** imaginary part (m) of the inverse transform
    /// of the height spectrum alone at [`Ocean::time`]. The frame's transform
    /// packs the height with `∂h/∂x` (whose values are its imaginary part),
    /// so this diagnostic repeats the height transform unpacked, with its
    /// own buffers: it allocates, and is for tests, not the frame loop.
    #[must_use]
    pub fn max_imaginary(&self) -> f32 {
        let n = self.n;
        let mut a = vec![Complex32::new(0.0, 0.0); n * n];
        for b in 0..n {
            for col in 0..n {
                a[col * n + b] = self.spec[b * n + col];
            }
        }
        let mut scratch = vec![Complex32::new(0.0, 0.0); self.fft.get_inplace_scratch_len()];
        self.fft.process_with_scratch(&mut a, &mut scratch);
        let mut b = vec![Complex32::new(0.0, 0.0); n * n];
        transpose(&a, &mut b, n);
        self.fft.process_with_scratch(&mut b, &mut scratch);
        b.iter().fold(0.0f32, |m, c| m.max(c.im.abs()))
    }

    /// Four times the root-mean-square height of the current fields (the
    /// significant wave height `H_s`), m.
    #[must_use]
    pub fn height_scale(&self) -> f32 {
        4.0 * self.rms
    }

    /// The ground square of one patch, `[0, L]²`.
    #[must_use]
    pub fn extent(&self) -> Extent {
        let l = self.options.length;
        Extent { x: [0.0, l], z: [0.0, l] }
    }

    /// Bilinear weights on the periodic grid for a parameter in `[0, 1]`:
    /// `(i0, i1, t)`.
    #[inline]
    fn cell(&self, s: f64) -> (usize, usize, f32) {
        let s = if s.is_nan() { 0.0 } else { s.clamp(0.0, 1.0) };
        let f = s * self.n as f64;
        let i = f.floor();
        let t = (f - i) as f32;
        let i0 = (i as usize) % self.n;
        (i0, (i0 + 1) % self.n, t)
    }

    /// The water at surface parameters `(u, v)` (`u` along z, `v` along x).
    #[must_use]
    pub fn sample_uv(&self, u: f64, v: f64) -> WaterSample {
        let (j0, j1, tz) = self.cell(u);
        let (i0, i1, tx) = self.cell(v);
        self.sample_cell(u, v, (j0, j1, tz), (i0, i1, tx))
    }

    #[inline]
    fn sample_cell(
        &self,
        u: f64,
        v: f64,
        (j0, j1, tz): (usize, usize, f32),
        (i0, i1, tx): (usize, usize, f32),
    ) -> WaterSample {
        let n = self.n;
        let (a, b, c, d) = (j0 * n + i0, j0 * n + i1, j1 * n + i0, j1 * n + i1);
        let w = [(1.0 - tx) * (1.0 - tz), tx * (1.0 - tz), (1.0 - tx) * tz, tx * tz];
        let mix = |f: &dyn Fn(usize) -> Vec3| f(a) * w[0] + f(b) * w[1] + f(c) * w[2] + f(d) * w[3];
        let hd = mix(&|k| {
            let dd = self.displacements[k];
            Vec3::new(dd.x, self.heights[k], dd.y)
        });
        let s = mix(&|k| self.slopes[k].extend(0.0));
        let g = mix(&|k| self.gradients[k]);
        let l = self.options.length;
        let (x, z) = ((v.clamp(0.0, 1.0) as f32) * l, (u.clamp(0.0, 1.0) as f32) * l);
        WaterSample {
            position: Vec3::new(x + hd.x, hd.y, z + hd.z),
            d_x: Vec3::new(1.0 + g.x, s.x, g.z),
            d_z: Vec3::new(g.z, s.y, 1.0 + g.y),
        }
    }
}

/// `dst[c·n + r] = src[r·n + c]`, in 32 × 32 blocks.
fn transpose(src: &[Complex32], dst: &mut [Complex32], n: usize) {
    const B: usize = 32;
    for r0 in (0..n).step_by(B) {
        for c0 in (0..n).step_by(B) {
            for r in r0..(r0 + B).min(n) {
                let row = &src[r * n..r * n + n];
                for c in c0..(c0 + B).min(n) {
                    dst[c * n + r] = row[c];
                }
            }
        }
    }
}

impl Surface for Ocean {
    fn domain(&self) -> SurfaceDomain {
        SurfaceDomain::UNIT
    }

    fn partials(&self, u: f64, v: f64) -> Partials {
        let s = self.sample_uv(u, v);
        let l = self.options.length;
        Partials {
            point: s.position.as_dvec3(),
            du: (s.d_z * l).as_dvec3(),
            dv: (s.d_x * l).as_dvec3(),
        }
    }

    fn point(&self, u: f64, v: f64) -> DVec3 {
        self.sample_uv(u, v).position.as_dvec3()
    }

    fn normal(&self, u: f64, v: f64) -> DVec3 {
        self.sample_uv(u, v).normal().as_dvec3()
    }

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
        // Each row's cell once.
        for &u in us {
            let cu = self.cell(u);
            for &v in vs {
                let s = self.sample_cell(u, v, cu, self.cell(v));
                points.push(s.position.as_dvec3());
                normals.push(s.normal().as_dvec3());
            }
        }
    }
}

#[cfg(test)]
#[path = "ocean_tests.rs"]
mod tests;
