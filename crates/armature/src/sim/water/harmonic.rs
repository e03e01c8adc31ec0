//! Per-vertex simple harmonic motion (level 2 of Chapter 21, "Modeling
//! Techniques"): every point of the surface is an independent oscillator
//!
//! `y(x, z, t) = A(x, z) · cos(ω t + φ(x, z))`,
//!
//! one angular frequency `ω` for the whole surface, amplitude `A` and phase
//! `φ` from a function ([`Harmonic::from_fn`]) or a texture map
//! ([`HarmonicMap`], e.g. a PNG whose red channel is the amplitude and green
//! the phase).
//!
//! The map stores the **complex amplitude** `a = A e^{iφ}` and interpolates
//! that (bilinearly), so that `y = Re(a e^{iωt})` and neighbouring texels
//! with phases either side of `2π` blend without a seam. `ω t` is reduced
//! modulo `2π` in `f64` before it meets the `f32` amplitude, so every vertex
//! keeps the period `2π/ω` to the rounding of its argument at any time.
//!
//! `|y| ≤ max |a|` (interpolation is a convex combination); the heights are
//! clamped to that bound so no rounding passes it.
//!
//! ```
//! use armature::sim::water::{Extent, Harmonic, HarmonicMap, WaterField};
//! // Two texels, phases 0 and π: the left half rises while the right falls.
//! let map = HarmonicMap::from_texels(2, 1, &[0.5, 0.5], &[0.0, std::f32::consts::PI])?;
//! let sea = Harmonic::from_map(Extent::new([0.0, 2.0], [0.0, 1.0])?, 2.0, map)?;
//! assert!((sea.height(0.0, 0.5, 0.0) - 0.5).abs() < 1e-6);
//! assert!((sea.height(2.0, 0.5, 0.0) + 0.5).abs() < 1e-6);
//! assert!((sea.period() - std::f32::consts::PI).abs() < 1e-6);
//! # Ok::<(), armature::SimError>(())
//! ```

use super::waves::{check, time_phase};
use super::{Extent, WaterField, WaterSample};
use crate::error::{ParameterError, SimError};
use crate::limits::Limits;
use std::f64::consts::TAU;
use std::fmt;
use std::sync::Arc;

/// A grid of complex amplitudes `A e^{iφ}`, texel `(i, j)` (column `i` along
/// x, row `j` along z) centred at `((i + 0.5)/w, (j + 0.5)/h)` of the unit
/// square; see the [module docs](self).
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicMap {
    width: usize,
    height: usize,
    /// `(Re a, Im a)`, row by row.
    texels: Vec<[f32; 2]>,
    max_amplitude: f32,
}

impl HarmonicMap {
    /// A map of `width × height` texels from amplitudes (non-negative,
    /// finite) and phases (radians, finite), row by row.
    ///
    /// # Errors
    /// [`SimError::Parameter`] for a zero side or slices of the wrong
    /// length; [`SimError::Limit`] past [`Limits::max_vertices`] texels;
    /// [`SimError::Field`] naming `texels[i].amplitude` or `texels[i].phase`.
    pub fn from_texels(
        width: usize,
        height: usize,
        amplitude: &[f32],
        phase: &[f32],
    ) -> Result<Self, SimError> {
        for (name, n) in [("width", width), ("height", height)] {
            if n == 0 {
                return Err(ParameterError::Count { name, expected: "at least 1", value: n }.into());
            }
        }
        let n = (width as u64).saturating_mul(height as u64);
        Limits::current().check_vertices("harmonic map texels", n)?;
        let n = n as usize;
        for (name, s) in [("amplitude", amplitude), ("phase", phase)] {
            if s.len() != n {
                return Err(ParameterError::Count {
                    name,
                    expected: "one entry per texel (width × height)",
                    value: s.len(),
                }
                .into());
            }
        }
        let mut texels = Vec::with_capacity(n);
        let mut max = 0.0f32;
        for (i, (&a, &p)) in amplitude.iter().zip(phase).enumerate() {
            check(
                Some(("texels", i)),
                "amplitude",
                "non-negative and finite",
                a,
                a.is_finite() && a >= 0.0,
            )?;
            check(Some(("texels", i)), "phase", "finite", p, p.is_finite())?;
            let (s, c) = f64::from(p).sin_cos();
            texels.push([(f64::from(a) * c) as f32, (f64::from(a) * s) as f32]);
            max = max.max(a);
        }
        Ok(Self { width, height, texels, max_amplitude: max })
    }

    /// Read a PNG: red (or gray) `0..=M` is the amplitude `0..=max_amplitude`
    /// (`M` = 255 or 65535 by bit depth), green `0..=M` the phase
    /// `2π·g/(M + 1)` (so `M + 1` would wrap to `2π ≡ 0`); a gray image has
    /// phase 0; blue and alpha are ignored. 8- and 16-bit gray, gray+alpha,
    /// RGB and RGBA are read; other layouts (palettes, 1/2/4-bit) are
    /// refused.
    ///
    /// # Errors
    /// [`SimError::Texture`] for a corrupt file or an unsupported layout
    /// (naming what was found), or more texels than
    /// [`Limits::max_vertices`] or decoded bytes than
    /// [`Limits::max_decoded_bytes`]; [`SimError::Parameter`] naming
    /// `max_amplitude` when it is not non-negative and finite.
    #[cfg(feature = "io")]
    pub fn from_png(bytes: &[u8], max_amplitude: f32) -> Result<Self, SimError> {
        Self::read_png(bytes, max_amplitude, None)
    }

    /// [`HarmonicMap::from_png`] for a map that must be `width × height`
    /// texels.
    ///
    /// # Errors
    /// As [`HarmonicMap::from_png`], and [`SimError::Texture`] when the
    /// image has another size.
    #[cfg(feature = "io")]
    pub fn from_png_sized(
        bytes: &[u8],
        max_amplitude: f32,
        width: usize,
        height: usize,
    ) -> Result<Self, SimError> {
        Self::read_png(bytes, max_amplitude, Some((width, height)))
    }

    #[cfg(feature = "io")]
    fn read_png(
        bytes: &[u8],
        max_amplitude: f32,
        expect: Option<(usize, usize)>,
    ) -> Result<Self, SimError> {
        use png::{BitDepth, ColorType};
        let tex = |what: String| SimError::Texture { what };
        check(
            None,
            "max_amplitude",
            "non-negative and finite",
            max_amplitude,
            max_amplitude.is_finite() && max_amplitude >= 0.0,
        )?;
        let limits = Limits::current();
        let budget = usize::try_from(limits.max_decoded_bytes).unwrap_or(usize::MAX);
        let mut decoder = png::Decoder::new_with_limits(
            std::io::Cursor::new(bytes),
            png::Limits { bytes: budget },
        );
        decoder.set_transformations(png::Transformations::IDENTITY);
        let mut reader =
            decoder.read_info().map_err(|e| tex(format!("not a readable PNG: {e}")))?;
        let (w, h) = {
            let info = reader.info();
            (info.width as usize, info.height as usize)
        };
        if let Some((ew, eh)) = expect {
            if (w, h) != (ew, eh) {
                return Err(tex(format!("expected {ew} × {eh} texels, got {w} × {h}")));
            }
        }
        let n = (w as u64).saturating_mul(h as u64);
        if n > limits.max_vertices as u64 {
            return Err(tex(format!(
                "{w} × {h} texels exceed the limit max_vertices = {}",
                limits.max_vertices
            )));
        }
        let (color, depth) = reader.output_color_type();
        let channels = match color {
            ColorType::Grayscale => 1,
            ColorType::GrayscaleAlpha => 2,
            ColorType::Rgb => 3,
            ColorType::Rgba => 4,
            ColorType::Indexed => {
                return Err(tex(
                    "found a palette (indexed) image; expected gray, gray+alpha, RGB or RGBA"
                        .into(),
                ))
            }
        };
        let bytes_per = match depth {
            BitDepth::Eight => 1,
            BitDepth::Sixteen => 2,
            other => {
                return Err(tex(format!("found {other:?}-bit samples; expected 8- or 16-bit")))
            }
        };
        let size = reader
            .output_buffer_size()
            .ok_or_else(|| tex(format!("{w} × {h} texels do not fit in memory")))?;
        if size as u64 > limits.max_decoded_bytes {
            return Err(tex(format!(
                "{size} decoded bytes exceed the limit max_decoded_bytes = {}",
                limits.max_decoded_bytes
            )));
        }
        let mut buf = vec![0u8; size];
        let frame =
            reader.next_frame(&mut buf).map_err(|e| tex(format!("corrupt PNG data: {e}")))?;
        let line = frame.line_size;
        let full = if bytes_per == 1 { 255.0 } else { 65535.0 };
        let sample = |row: &[u8], i: usize, ch: usize| -> f64 {
            let o = (i * channels + ch) * bytes_per;
            if bytes_per == 1 {
                f64::from(row[o])
            } else {
                f64::from(u16::from_be_bytes([row[o], row[o + 1]]))
            }
        };
        let mut amp = Vec::with_capacity(w * h);
        let mut phase = Vec::with_capacity(w * h);
        for j in 0..h {
            let row = &buf[j * line..(j + 1) * line];
            for i in 0..w {
                amp.push((sample(row, i, 0) / full * f64::from(max_amplitude)) as f32);
                let p = if channels >= 3 { TAU * sample(row, i, 1) / (full + 1.0) } else { 0.0 };
                phase.push(p as f32);
            }
        }
        Self::from_texels(w, h, &amp, &phase)
    }

    /// The map as an 8-bit RGB PNG: red the amplitude over `max_amplitude`
    /// (clamped to `[0, 1]`, rounded to 255ths), green the phase over `2π`
    /// (256ths), blue 0: [`HarmonicMap::from_png`] reads it back to that
    /// rounding.
    #[cfg(feature = "io")]
    #[must_use]
    pub fn to_png(&self, max_amplitude: f32) -> Vec<u8> {
        let mut data = Vec::with_capacity(self.texels.len() * 3);
        for &[re, im] in &self.texels {
            let (re, im) = (f64::from(re), f64::from(im));
            let a = re.hypot(im);
            let r = if max_amplitude > 0.0 {
                (a / f64::from(max_amplitude)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let p = im.atan2(re).rem_euclid(TAU);
            let g = ((p / TAU * 256.0).round() as u32 % 256) as u8;
            data.extend_from_slice(&[(r * 255.0).round() as u8, g, 0]);
        }
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width as u32, self.height as u32);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            // Writing to a Vec with a consistent header and data cannot fail.
            if let Ok(mut w) = enc.write_header() {
                let _ = w.write_image_data(&data);
            }
        }
        out
    }

    /// `(width, height)` in texels.
    #[must_use]
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// The largest texel amplitude.
    #[must_use]
    pub fn max_amplitude(&self) -> f32 {
        self.max_amplitude
    }

    /// The complex amplitude and its derivatives along `s` and `t` at
    /// `(s, t)` of the unit square: `(a, ∂a/∂s, ∂a/∂t)`.
    fn complex(&self, s: f32, t: f32) -> ([f32; 2], [f32; 2], [f32; 2]) {
        let axis = |u: f32, n: usize| -> (usize, usize, f32, f32) {
            // Texel coordinate with centres at integers.
            let x = if u.is_finite() { u * n as f32 - 0.5 } else { 0.0 };
            let max = (n - 1) as f32;
            if n == 1 || x <= 0.0 {
                return (0, 0, 0.0, 0.0);
            }
            if x >= max {
                return (n - 1, n - 1, 0.0, 0.0);
            }
            let i = x as usize;
            let i1 = (i + 1).min(n - 1);
            (i, i1, x - i as f32, n as f32)
        };
        let (i0, i1, fx, dx) = axis(s, self.width);
        let (j0, j1, fz, dz) = axis(t, self.height);
        let at = |i: usize, j: usize| self.texels[j * self.width + i];
        let (a00, a10, a01, a11) = (at(i0, j0), at(i1, j0), at(i0, j1), at(i1, j1));
        let mut a = [0.0; 2];
        let mut da_s = [0.0; 2];
        let mut da_t = [0.0; 2];
        for c in 0..2 {
            let lo = a00[c] + fx * (a10[c] - a00[c]);
            let hi = a01[c] + fx * (a11[c] - a01[c]);
            a[c] = lo + fz * (hi - lo);
            let d_lo = a10[c] - a00[c];
            let d_hi = a11[c] - a01[c];
            da_s[c] = (d_lo + fz * (d_hi - d_lo)) * dx;
            da_t[c] = (hi - lo) * dz;
        }
        (a, da_s, da_t)
    }

    /// `(amplitude, phase)` at `(s, t)` of the unit square (`s` along x,
    /// `t` along z): the bilinear blend of the four nearest texels' complex
    /// amplitudes, clamped at the border; the phase in `[0, 2π)` (0 where
    /// the amplitude is 0).
    #[must_use]
    pub fn lookup(&self, s: f32, t: f32) -> (f32, f32) {
        let ([re, im], _, _) = self.complex(s, t);
        let (re, im) = (f64::from(re), f64::from(im));
        let a = re.hypot(im).min(f64::from(self.max_amplitude));
        let p = if a > 0.0 { im.atan2(re).rem_euclid(TAU) } else { 0.0 };
        let p = p as f32;
        (a as f32, if p >= std::f32::consts::TAU { 0.0 } else { p })
    }
}

/// Where the amplitudes and phases come from.
#[derive(Clone)]
enum Source {
    Map(HarmonicMap),
    Fn { f: Arc<dyn Fn(f32, f32) -> (f32, f32) + Send + Sync>, max: f32 },
}

/// Per-vertex simple harmonic water over an [`Extent`]; see the
/// [module docs](self).
#[derive(Clone)]
pub struct Harmonic {
    extent: Extent,
    omega: f32,
    source: Source,
    bound: f32,
}

impl fmt::Debug for Harmonic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut d = f.debug_struct("Harmonic");
        d.field("extent", &self.extent).field("omega", &self.omega);
        match &self.source {
            Source::Map(m) => d.field("map", &m.size()),
            Source::Fn { max, .. } => d.field("fn_max_amplitude", max),
        };
        d.finish()
    }
}

fn check_omega(omega: f32) -> Result<(), SimError> {
    check(None, "omega", "positive and finite", omega, omega.is_finite() && omega > 0.0)?;
    let p = (TAU / f64::from(omega)) as f32;
    check(None, "omega", "large enough that the period 2π/ω is a finite f32", omega, p.is_finite())
}

impl Harmonic {
    /// The map stretched over `extent` (texel `(0, 0)` at the corner
    /// `(x0, z0)`), oscillating at `omega` rad/s.
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `omega` (not positive and finite) or
    /// `extent.x`/`extent.z`.
    pub fn from_map(extent: Extent, omega: f32, map: HarmonicMap) -> Result<Self, SimError> {
        extent.validate()?;
        check_omega(omega)?;
        let bound = map.max_amplitude;
        Ok(Self { extent, omega, source: Source::Map(map), bound })
    }

    /// Amplitude and phase from `f(x, z) → (A, φ)` at each ground point.
    /// Amplitudes are clamped to `[0, max_amplitude]`; a non-finite
    /// amplitude or phase counts as 0. The slopes are central differences
    /// of the complex amplitude with a step of `10⁻³` of the extent's
    /// smaller side (`f` is evaluated five times per sample).
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `omega`, `max_amplitude` or the extent.
    pub fn from_fn(
        extent: Extent,
        omega: f32,
        max_amplitude: f32,
        f: impl Fn(f32, f32) -> (f32, f32) + Send + Sync + 'static,
    ) -> Result<Self, SimError> {
        extent.validate()?;
        check_omega(omega)?;
        check(
            None,
            "max_amplitude",
            "non-negative and finite",
            max_amplitude,
            max_amplitude.is_finite() && max_amplitude >= 0.0,
        )?;
        Ok(Self {
            extent,
            omega,
            source: Source::Fn { f: Arc::new(f), max: max_amplitude },
            bound: max_amplitude,
        })
    }

    /// The angular frequency `ω` (rad/s).
    #[must_use]
    pub fn omega(&self) -> f32 {
        self.omega
    }

    /// The period `2π/ω` (s).
    #[must_use]
    pub fn period(&self) -> f32 {
        (TAU / f64::from(self.omega)) as f32
    }

    /// The complex amplitude of the function source at `(x, z)`.
    fn fn_complex(
        f: &(dyn Fn(f32, f32) -> (f32, f32) + Send + Sync),
        max: f32,
        x: f32,
        z: f32,
    ) -> [f32; 2] {
        let (a, p) = f(x, z);
        let a = if a.is_finite() { a.clamp(0.0, max) } else { 0.0 };
        let p = if p.is_finite() { p } else { 0.0 };
        let (s, c) = p.sin_cos();
        [a * c, a * s]
    }

    /// `(a, ∂a/∂x, ∂a/∂z)` at a ground point.
    fn amplitude(&self, x: f32, z: f32) -> ([f32; 2], [f32; 2], [f32; 2]) {
        let e = &self.extent;
        match &self.source {
            Source::Map(m) => {
                let (w, d) = (e.width(), e.depth());
                let (a, ds, dt) = m.complex((x - e.x[0]) / w, (z - e.z[0]) / d);
                (a, [ds[0] / w, ds[1] / w], [dt[0] / d, dt[1] / d])
            }
            Source::Fn { f, max } => {
                let a = Self::fn_complex(f.as_ref(), *max, x, z);
                let h = 1e-3 * e.width().min(e.depth());
                let xp = Self::fn_complex(f.as_ref(), *max, x + h, z);
                let xm = Self::fn_complex(f.as_ref(), *max, x - h, z);
                let zp = Self::fn_complex(f.as_ref(), *max, x, z + h);
                let zm = Self::fn_complex(f.as_ref(), *max, x, z - h);
                let inv = 0.5 / h;
                (
                    a,
                    [(xp[0] - xm[0]) * inv, (xp[1] - xm[1]) * inv],
                    [(zp[0] - zm[0]) * inv, (zp[1] - zm[1]) * inv],
                )
            }
        }
    }
}

impl WaterField for Harmonic {
    fn extent(&self) -> Extent {
        self.extent
    }

    fn sample(&self, x: f32, z: f32, t: f32) -> WaterSample {
        let (a, ax, az) = self.amplitude(x, z);
        let (s, c) = time_phase(self.omega, t).sin_cos();
        // y = Re(a e^{iωt}) = Re a cos ωt − Im a sin ωt.
        let y = (a[0] * c - a[1] * s).clamp(-self.bound, self.bound);
        let hx = ax[0] * c - ax[1] * s;
        let hz = az[0] * c - az[1] * s;
        let (hx, hz) = if hx.is_finite() && hz.is_finite() { (hx, hz) } else { (0.0, 0.0) };
        let y = if y.is_finite() { y } else { 0.0 };
        WaterSample::height(x, z, y, hx, hz)
    }

    /// `max |a|` over the map (or the function's `max_amplitude`); heights
    /// are clamped to it.
    fn height_bound(&self) -> f32 {
        self.bound
    }
}

#[cfg(test)]
#[path = "harmonic_tests.rs"]
mod tests;
