//! Shallow water over a sloping bed: waves that slow, steepen and break on a
//! beach.
//!
//! Chapter 21 ("Modeling Techniques") of the game-mathematics book models
//! water as oscillators, harmonic vertices and superposed wave trains, and
//! notes what games usually skip: the change of a wave as it reaches shallow
//! water. This module solves the **shallow-water (Saint-Venant) equations**
//! on a 2-D grid of square cells,
//!
//! ```text
//! ∂h/∂t  + ∂(hu)/∂x + ∂(hw)/∂z                     = 0
//! ∂hu/∂t + ∂(hu² + g h²/2)/∂x + ∂(huw)/∂z          = −g h ∂b/∂x − S_f,x
//! ∂hw/∂t + ∂(huw)/∂x + ∂(hw² + g h²/2)/∂z          = −g h ∂b/∂z − S_f,z
//! ```
//!
//! with depth `h`, depth-averaged velocity `(u, w)` along `(x, z)`, bed
//! height `b` and free surface `η = b + h`. Long waves travel at `√(g h)`,
//! so a wave slows as the water shoals, its crest (where the water is
//! deeper) outruns its trough, and its front steepens into a bore: the
//! breaking of a wave on a beach, which the height-field and analytic
//! models cannot show.
//!
//! ## Scheme
//!
//! * **Finite volumes**, first order in space and time (forward Euler):
//!   cell averages of `(h, hu, hw)` and a bed value per cell. First order
//!   is diffusive (a dam break's L¹ error falls roughly as `Δx^0.65`, see
//!   the tests) but monotone, positive and cheap; second order (MUSCL) is
//!   not implemented.
//! * The **hydrostatic reconstruction** of Audusse, Bouchut, Bristeau,
//!   Klein and Perthame (2004, SIAM J. Sci. Comput. 25(6)): at each face
//!   with bed `b* = max(b_L, b_R)` the two sides see the depths
//!   `h*_{L,R} = max(0, h_{L,R} + b_{L,R} − b*)`, the numerical flux is
//!   taken between the reconstructed states and each side adds
//!   `g (h² − h*²)/2` to its normal-momentum flux. The scheme is
//!   **well-balanced** (a lake at rest, `u = 0`, `η` constant where wet, is
//!   an exact discrete steady state, also around dry islands) and
//!   **positivity-preserving** (`h ≥ 0` under the CFL condition).
//! * The **HLL** flux (Harten, Lax and van Leer 1983) with Davis's wave
//!   speeds `s_L = min(u_L − c_L, u_R − c_R)`, `s_R = max(u_L + c_L,
//!   u_R + c_R)`, `c = √(g h)`, and Toro's dry-bed speeds `u ± 2c` where one
//!   side is dry. Each face's flux is computed once per substep.
//! * **Time step** `Δt = cfl · Δx / (a_x + a_z)`, `a_x`, `a_z` the largest
//!   HLL wave speeds over the x and z faces (`a_z = 0` for the 1-D flume,
//!   `nz = 1`, which has no z faces). Positivity is proved for
//!   `cfl ≤ 1/2`; the default is 0.45; values up to 1 are accepted.
//! * **Wet and dry**: a cell is wet where `h ≥ dry_depth`; its velocity is
//!   `hu/h`. In a dry cell the velocity (and momentum) is zero, but its
//!   depth is kept: no volume is ever thrown away, so with walls the total
//!   volume `Σ h Δx²` is conserved to round-off while fronts move.
//! * **Friction** (optional): Manning's law `S_f = g n² |U| U / h^{1/3}`,
//!   applied semi-implicitly after each substep:
//!   `hU ← hU / (1 + Δt g n² |U| / h^{4/3})`.
//!
//! The state is `f64`, unlike the rest of [`crate::sim::water`]: the lake at
//! rest must stay at rest to 1e-10 and the volume must hold to round-off
//! (relative 1e-12), which `f32` cannot give. The [`Surface`] and the
//! meshes are `f32` as everywhere.
//!
//! ## Boundaries and the wave maker
//!
//! Each side is a [`ShallowBoundary`]: a reflecting `Wall` (mirror ghost
//! cell, normal velocity reversed), an `Open` edge (zero-gradient ghost
//! cell: waves leave, mostly without reflection) or `Periodic` (both sides
//! of an axis must agree). A wave maker ([`ShallowWater::set_wave_maker`])
//! replaces the x-low side by a paddle: the ghost cell of row `j` has the
//! bed of cell `(0, j)`, depth `h = max(h₀ + f(t), 0)` (`h₀` the depth of
//! cell `(0, j)` when the solver was built, `f(t)` the offset of the free
//! surface at time `t`) and velocity from the incoming Riemann invariant of
//! a right-going simple wave, `u = 2(√(g h) − √(g h₀))`, `w = 0`. A
//! non-finite `f(t)` counts as 0.
//!
//! ## Time steps
//!
//! [`ShallowWater::step`] checks `dt` (finite, positive, at most
//! [`crate::sim::MAX_TIME_STEP`]) and covers it exactly with as many CFL
//! substeps as needed, the last one shortened; a step that would need more
//! than [`Limits::max_substeps`] substeps is refused with
//! [`SimError::Limit`] (before any substep when the current wave speeds
//! already say so; otherwise the state is left after the last substep
//! taken). [`ShallowWater::step_cfl`] takes one substep at the CFL limit.
//!
//! ## Breaking
//!
//! [`ShallowStep::breaking`] counts the wet cells where the wave is
//! breaking by either of two local criteria: the free-surface slope
//! `|∇η| ≥ 0.3` ([`BREAKING_SLOPE`], a front steeper than about 17°, within
//! the 14–30° range of Kazolea, Delis and Synolakis 2014; central
//! differences between wet neighbours only, so the shoreline's bed step
//! does not count), or a local Froude number `|U|/√(g h) ≥ 1`
//! ([`BREAKING_FROUDE`]: supercritical flow, a bore or a swash tongue that
//! outruns its own gravity waves).
//!
//! ## Example
//!
//! ```
//! use armature::sim::water::{ShallowOptions, ShallowWater};
//! // A dam break in a 200-cell flume of 0.05 m cells: 1 m of water on the
//! // left half, a dry bed on the right.
//! let options = ShallowOptions::DEFAULT;
//! let mut flume = ShallowWater::from_fns(&options, |_, _| 0.0, |x, _| if x < 5.0 { 1.0 } else { -1.0 })?;
//! let v0 = flume.volume();
//! for _ in 0..10 {
//!     flume.step(0.05)?;
//! }
//! // The front has run onto the dry bed; no water was made or lost.
//! assert!(flume.depth()[150] > 0.0);
//! assert!(((flume.volume() - v0) / v0).abs() < 1e-12);
//! # Ok::<(), armature::SimError>(())
//! ```

use super::{check_dt, Extent};
use crate::error::{ParameterError, SimError};
use crate::limits::Limits;
use crate::surface::{Partials, Surface, SurfaceDomain};
use glam::DVec3;

/// The free-surface slope `|∇η|` at or above which a wet cell counts as
/// breaking (about 17°).
pub const BREAKING_SLOPE: f64 = 0.3;

/// The local Froude number `|U|/√(g h)` at or above which a wet cell counts
/// as breaking.
pub const BREAKING_FROUDE: f64 = 1.0;

/// What one side of the grid does with the water that reaches it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ShallowBoundary {
    /// A reflecting wall: no flow through the side.
    Wall,
    /// An open side: a zero-gradient ghost cell, waves and water leave.
    Open,
    /// The opposite side continues the grid (both sides of the axis must be
    /// periodic).
    Periodic,
}

impl ShallowBoundary {
    fn code(self) -> f64 {
        match self {
            Self::Wall => 0.0,
            Self::Open => 1.0,
            Self::Periodic => 2.0,
        }
    }
}

/// Options of a [`ShallowWater`] grid.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ShallowOptions {
    /// Cells `[nx, nz]` along x and z, each at least 1, the product within
    /// [`Limits::max_vertices`]; `nz = 1` is a 1-D flume.
    pub cells: [usize; 2],
    /// Cell side `Δx` (m), positive.
    pub spacing: f32,
    /// The corner `(x, z)` of cell `(0, 0)` (m); cell `(i, j)` has its
    /// centre at `origin + ((i + ½)Δx, (j + ½)Δx)`.
    pub origin: [f32; 2],
    /// Gravity `g` (m/s²), positive.
    pub gravity: f32,
    /// Depth (m) below which a cell is dry (velocity zero), positive.
    pub dry_depth: f32,
    /// Courant number in `(0, 1]`; positivity is proved up to 0.5.
    pub cfl: f32,
    /// The x-low and x-high sides.
    pub boundary_x: [ShallowBoundary; 2],
    /// The z-low and z-high sides.
    pub boundary_z: [ShallowBoundary; 2],
    /// Manning's roughness `n` (s/m^⅓), non-negative; 0 for none.
    pub friction: f32,
}

impl ShallowOptions {
    /// A 200 × 1 flume of 0.05 m cells (10 m long) at the origin, standard
    /// gravity, dry below 1 µm, Courant number 0.45, walls all round, no
    /// friction.
    pub const DEFAULT: Self = Self {
        cells: [200, 1],
        spacing: 0.05,
        origin: [0.0, 0.0],
        gravity: super::GRAVITY,
        dry_depth: 1e-6,
        cfl: 0.45,
        boundary_x: [ShallowBoundary::Wall; 2],
        boundary_z: [ShallowBoundary::Wall; 2],
        friction: 0.0,
    };

    /// Check every field (descriptions deserialise without it).
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming the field (`"cells"`, `"spacing"`,
    /// `"origin"`, `"gravity"`, `"dry_depth"`, `"cfl"`, `"friction"`,
    /// `"boundary_x"`, `"boundary_z"`), [`SimError::Limit`] for more cells
    /// than [`Limits::max_vertices`].
    pub fn validate(&self) -> Result<(), SimError> {
        let [nx, nz] = self.cells;
        if nx == 0 || nz == 0 {
            return Err(ParameterError::Vector {
                name: "cells",
                expected: "at least one cell along each axis",
                value: vec![nx as f64, nz as f64],
            }
            .into());
        }
        Limits::current()
            .check_vertices("shallow-water cells", (nx as u64).saturating_mul(nz as u64))?;
        crate::validate::positive("spacing", f64::from(self.spacing))?;
        if !(self.origin[0].is_finite() && self.origin[1].is_finite()) {
            return Err(ParameterError::Vector {
                name: "origin",
                expected: "finite",
                value: self.origin.iter().map(|&o| f64::from(o)).collect(),
            }
            .into());
        }
        let far = [
            f64::from(self.origin[0]) + nx as f64 * f64::from(self.spacing),
            f64::from(self.origin[1]) + nz as f64 * f64::from(self.spacing),
        ];
        if !(far[0] < f64::from(f32::MAX) && far[1] < f64::from(f32::MAX)) {
            return Err(ParameterError::Vector {
                name: "origin",
                expected: "a grid whose far corner is within f32 range",
                value: far.to_vec(),
            }
            .into());
        }
        crate::validate::positive("gravity", f64::from(self.gravity))?;
        crate::validate::positive("dry_depth", f64::from(self.dry_depth))?;
        let cfl = f64::from(self.cfl);
        if !(cfl > 0.0 && cfl <= 1.0) {
            return crate::validate::scalar("cfl", "in (0, 1]", cfl);
        }
        crate::validate::non_negative("friction", f64::from(self.friction))?;
        for (name, sides) in [("boundary_x", self.boundary_x), ("boundary_z", self.boundary_z)] {
            let periodic = sides.map(|s| s == ShallowBoundary::Periodic);
            if periodic[0] != periodic[1] {
                return Err(ParameterError::Vector {
                    name,
                    expected: "periodic on both sides or on neither (0 wall, 1 open, 2 periodic)",
                    value: vec![sides[0].code(), sides[1].code()],
                }
                .into());
            }
        }
        Ok(())
    }
}

impl Default for ShallowOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What one [`ShallowWater::step`] did and the state after it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShallowStep {
    /// CFL substeps taken.
    pub substeps: u32,
    /// Total volume `Σ h Δx²` (m³) after the step.
    pub volume: f64,
    /// The largest flow speed `√(u² + w²)` (m/s) over the wet cells.
    pub max_speed: f64,
    /// Cells with `h ≥ dry_depth`.
    pub wet_cells: usize,
    /// Wet cells where the wave is breaking: `|∇η| ≥` [`BREAKING_SLOPE`] or
    /// Froude number `≥` [`BREAKING_FROUDE`] (see the module docs).
    pub breaking: usize,
}

/// A wave maker: the free-surface offset (m) of the x-low ghost cell at time
/// `t` (s).
pub type WaveMaker = Box<dyn Fn(f64) -> f64 + Send + Sync>;

/// Face fluxes of one direction, one entry per face.
#[derive(Debug, Clone, Default)]
struct Faces {
    /// Mass flux.
    mass: Vec<f64>,
    /// Normal-momentum flux seen by the cell on the low side.
    mom_l: Vec<f64>,
    /// Normal-momentum flux seen by the cell on the high side.
    mom_r: Vec<f64>,
    /// Tangential-momentum flux.
    tan: Vec<f64>,
}

impl Faces {
    fn new(n: usize) -> Self {
        Self { mass: vec![0.0; n], mom_l: vec![0.0; n], mom_r: vec![0.0; n], tan: vec![0.0; n] }
    }
}

/// One side of a face: depth, normal and tangential velocity, bed.
#[derive(Debug, Clone, Copy)]
struct Side {
    h: f64,
    un: f64,
    ut: f64,
    b: f64,
}

/// The flux through one face and its largest wave speed.
#[derive(Debug, Clone, Copy)]
struct Flux {
    mass: f64,
    mom_l: f64,
    mom_r: f64,
    tan: f64,
    speed: f64,
}

/// The hydrostatically reconstructed HLL flux between `l` and `r`
/// (hand count: 2 √, 1 ÷, about 60 other flops).
#[inline(always)]
fn face_flux(g: f64, l: Side, r: Side) -> Flux {
    let half_g = 0.5 * g;
    let bs = l.b.max(r.b);
    let hl = (l.h + l.b - bs).max(0.0);
    let hr = (r.h + r.b - bs).max(0.0);
    let pl = half_g * (l.h * l.h - hl * hl);
    let pr = half_g * (r.h * r.h - hr * hr);
    if hl <= 0.0 && hr <= 0.0 {
        return Flux { mass: 0.0, mom_l: pl, mom_r: pr, tan: 0.0, speed: 0.0 };
    }
    let cl = (g * hl).sqrt();
    let cr = (g * hr).sqrt();
    let (sl, sr) = if hr <= 0.0 {
        (l.un - cl, l.un + 2.0 * cl)
    } else if hl <= 0.0 {
        (r.un - 2.0 * cr, r.un + cr)
    } else {
        ((l.un - cl).min(r.un - cr), (l.un + cl).max(r.un + cr))
    };
    let ql = hl * l.un;
    let qr = hr * r.un;
    let fl = [ql, ql * l.un + half_g * hl * hl, ql * l.ut];
    let fr = [qr, qr * r.un + half_g * hr * hr, qr * r.ut];
    let f = if sl >= 0.0 {
        fl
    } else if sr <= 0.0 {
        fr
    } else {
        let inv = 1.0 / (sr - sl);
        let slsr = sl * sr;
        let du = [hr - hl, qr - ql, hr * r.ut - hl * l.ut];
        [0, 1, 2].map(|k| (sr * fl[k] - sl * fr[k] + slsr * du[k]) * inv)
    };
    Flux {
        mass: f[0],
        mom_l: f[1] + pl,
        mom_r: f[1] + pr,
        tan: f[2],
        speed: sl.abs().max(sr.abs()),
    }
}

/// The shallow-water equations on a grid of cells over a bed (see the
/// module docs): state `(h, hu, hw)` per cell in `f64`, row-major
/// `j · nx + i`.
pub struct ShallowWater {
    options: ShallowOptions,
    nx: usize,
    nz: usize,
    dx: f64,
    g: f64,
    dry: f64,
    h: Vec<f64>,
    hu: Vec<f64>,
    hw: Vec<f64>,
    b: Vec<f64>,
    u: Vec<f64>,
    w: Vec<f64>,
    fx: Faces,
    fz: Faces,
    /// Still depth at the paddle, per row.
    h0_row: Vec<f64>,
    time: f64,
    wave_maker: Option<WaveMaker>,
}

impl std::fmt::Debug for ShallowWater {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShallowWater")
            .field("options", &self.options)
            .field("time", &self.time)
            .field("volume", &self.volume())
            .field("wave_maker", &self.wave_maker.is_some())
            .finish_non_exhaustive()
    }
}

impl ShallowWater {
    /// A grid with bed heights `bed` and depths `depth` (m), one per cell,
    /// row-major `j · nx + i`; velocities zero.
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming an option (see
    /// [`ShallowOptions::validate`]), `"bed"` or `"depth"` (wrong length, a
    /// non-finite bed, a negative or non-finite depth); [`SimError::Limit`]
    /// past [`Limits::max_vertices`] cells.
    pub fn new(options: &ShallowOptions, bed: &[f64], depth: &[f64]) -> Result<Self, SimError> {
        options.validate()?;
        let [nx, nz] = options.cells;
        let n = nx * nz;
        for (name, s) in [("bed", bed), ("depth", depth)] {
            if s.len() != n {
                return crate::validate::count(name, "one entry per cell (nx · nz)", s.len())
                    .map_err(SimError::Parameter);
            }
        }
        for &b in bed {
            crate::validate::finite("bed", b)?;
        }
        for &h in depth {
            crate::validate::non_negative("depth", h)?;
        }
        let h0_row = (0..nz).map(|j| depth[j * nx]).collect();
        Ok(Self {
            options: *options,
            nx,
            nz,
            dx: f64::from(options.spacing),
            g: f64::from(options.gravity),
            dry: f64::from(options.dry_depth),
            h: depth.to_vec(),
            hu: vec![0.0; n],
            hw: vec![0.0; n],
            b: bed.to_vec(),
            u: vec![0.0; n],
            w: vec![0.0; n],
            fx: Faces::new((nx + 1) * nz),
            fz: if nz > 1 { Faces::new(nx * (nz + 1)) } else { Faces::default() },
            h0_row,
            time: 0.0,
            wave_maker: None,
        })
    }

    /// A grid with the bed `bed(x, z)` and the free surface `surface(x, z)`
    /// sampled at the cell centres: depth `max(η − b, 0)`, velocities zero.
    ///
    /// # Errors
    /// As [`ShallowWater::new`], and [`SimError::Parameter`] naming
    /// `"surface"` where it is not finite.
    pub fn from_fns(
        options: &ShallowOptions,
        bed: impl Fn(f64, f64) -> f64,
        surface: impl Fn(f64, f64) -> f64,
    ) -> Result<Self, SimError> {
        options.validate()?;
        let [nx, nz] = options.cells;
        let dx = f64::from(options.spacing);
        let [ox, oz] = options.origin.map(f64::from);
        let mut b = Vec::with_capacity(nx * nz);
        let mut h = Vec::with_capacity(nx * nz);
        for j in 0..nz {
            let z = oz + (j as f64 + 0.5) * dx;
            for i in 0..nx {
                let x = ox + (i as f64 + 0.5) * dx;
                let bed = crate::validate::finite("bed", bed(x, z))?;
                let eta = crate::validate::finite("surface", surface(x, z))?;
                b.push(bed);
                h.push((eta - bed).max(0.0));
            }
        }
        Self::new(options, &b, &h)
    }

    /// Install (or remove, with `None`) a wave maker on the x-low side: the
    /// free-surface offset `f(t)` of its ghost cells, with the velocity of
    /// the incoming Riemann invariant `u = 2(√(g h) − √(g h₀))` (see the
    /// module docs). While installed it replaces `boundary_x[0]`.
    pub fn set_wave_maker(&mut self, f: Option<WaveMaker>) {
        self.wave_maker = f;
    }

    /// Set the momenta `(hu, hw)` (m²/s, row-major, one per cell) — a wave
    /// that starts moving, such as a solitary hump with `hu = c·η`. Dry
    /// cells keep zero momentum.
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `"hu"` or `"hw"` for a wrong length
    /// or a non-finite value; the state is unchanged then.
    pub fn set_momentum(&mut self, hu: &[f64], hw: &[f64]) -> Result<(), SimError> {
        let n = self.nx * self.nz;
        for (name, s) in [("hu", hu), ("hw", hw)] {
            if s.len() != n {
                return crate::validate::count(name, "one entry per cell (nx · nz)", s.len())
                    .map_err(SimError::Parameter);
            }
            for &m in s {
                crate::validate::finite(name, m)?;
            }
        }
        for k in 0..n {
            let wet = self.h[k] >= self.dry;
            self.hu[k] = if wet { hu[k] } else { 0.0 };
            self.hw[k] = if wet { hw[k] } else { 0.0 };
        }
        self.velocities();
        Ok(())
    }

    /// The CFL substeps a step of `dt` would take at the current wave
    /// speeds (at least 1): what budgets are checked against before a run.
    #[must_use]
    pub fn estimate_substeps(&self, dt: f32) -> u64 {
        let (mut ax, mut az) = (0.0_f64, 0.0_f64);
        for k in 0..self.h.len() {
            let c = (self.g * self.h[k]).sqrt();
            ax = ax.max(self.u[k].abs() + c);
            az = az.max(self.w[k].abs() + c);
        }
        let rate =
            (ax + if self.nz > 1 { az } else { 0.0 }) / (f64::from(self.options.cfl) * self.dx);
        (f64::from(dt) * rate).ceil().clamp(1.0, u64::MAX as f64) as u64
    }

    /// Depths `h` (m), row-major.
    #[must_use]
    pub fn depth(&self) -> &[f64] {
        &self.h
    }

    /// Momenta `(hu, hw)` (m²/s), row-major.
    #[must_use]
    pub fn momentum(&self) -> (&[f64], &[f64]) {
        (&self.hu, &self.hw)
    }

    /// Bed heights `b` (m), row-major.
    #[must_use]
    pub fn bed(&self) -> &[f64] {
        &self.b
    }

    /// Total volume `Σ h Δx²` (m³).
    #[must_use]
    pub fn volume(&self) -> f64 {
        self.h.iter().sum::<f64>() * self.dx * self.dx
    }

    /// Simulated time (s).
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Cells `[nx, nz]`.
    #[must_use]
    pub fn cells(&self) -> [usize; 2] {
        [self.nx, self.nz]
    }

    /// The options the grid was built with.
    #[must_use]
    pub fn options(&self) -> &ShallowOptions {
        &self.options
    }

    /// The rectangle the [`Surface`] covers: from the first cell centre to
    /// the last along each axis; along an axis of one cell, that cell's
    /// whole width.
    #[must_use]
    pub fn extent(&self) -> Extent {
        let dx = self.options.spacing;
        let span = |o: f32, n: usize| {
            if n > 1 {
                [o + 0.5 * dx, o + (n as f32 - 0.5) * dx]
            } else {
                [o, o + dx]
            }
        };
        Extent {
            x: span(self.options.origin[0], self.nx),
            z: span(self.options.origin[1], self.nz),
        }
    }

    /// The free surface `η = b + h` of cell `(i, j)` where wet, the bed
    /// where dry.
    #[must_use]
    pub fn surface_height(&self, i: usize, j: usize) -> f64 {
        let k = j.min(self.nz - 1) * self.nx + i.min(self.nx - 1);
        self.display(k)
    }

    #[inline]
    fn display(&self, k: usize) -> f64 {
        let h = self.h[k];
        if h >= self.dry {
            self.b[k] + h
        } else {
            self.b[k]
        }
    }

    /// Velocities of every cell (zero where dry).
    fn velocities(&mut self) {
        let dry = self.dry;
        for (((u, w), &h), (&hu, &hw)) in
            self.u.iter_mut().zip(self.w.iter_mut()).zip(&self.h).zip(self.hu.iter().zip(&self.hw))
        {
            if h >= dry {
                let inv = 1.0 / h;
                *u = hu * inv;
                *w = hw * inv;
            } else {
                *u = 0.0;
                *w = 0.0;
            }
        }
    }

    fn ghost(boundary: ShallowBoundary, inside: Side, opposite: Side) -> Side {
        match boundary {
            ShallowBoundary::Wall => Side { un: -inside.un, ..inside },
            ShallowBoundary::Open => inside,
            ShallowBoundary::Periodic => opposite,
        }
    }

    /// Every face flux; returns `(a_x, a_z)`, the largest wave speeds.
    fn fluxes(&mut self) -> (f64, f64) {
        self.velocities();
        let (nx, nz, g) = (self.nx, self.nz, self.g);
        let t = self.time;
        let maker = self.wave_maker.as_ref().map(|f| {
            let d = f(t);
            if d.is_finite() {
                d
            } else {
                0.0
            }
        });
        let mut ax = 0.0_f64;
        for j in 0..nz {
            let row = j * nx..(j + 1) * nx;
            let (h, u, w, b) =
                (&self.h[row.clone()], &self.u[row.clone()], &self.w[row.clone()], &self.b[row]);
            let frow = j * (nx + 1)..(j + 1) * (nx + 1);
            let (fm, fl, fr, ft) = (
                &mut self.fx.mass[frow.clone()],
                &mut self.fx.mom_l[frow.clone()],
                &mut self.fx.mom_r[frow.clone()],
                &mut self.fx.tan[frow],
            );
            let cell = |i: usize| Side { h: h[i], un: u[i], ut: w[i], b: b[i] };
            let mut put = |f: usize, x: Flux| {
                fm[f] = x.mass;
                fl[f] = x.mom_l;
                fr[f] = x.mom_r;
                ft[f] = x.tan;
                ax = ax.max(x.speed);
            };
            let (first, last) = (cell(0), cell(nx - 1));
            let low = match maker {
                Some(d) => {
                    let h0 = self.h0_row[j];
                    let hg = (h0 + d).max(0.0);
                    let un = 2.0 * ((g * hg).sqrt() - (g * h0).sqrt());
                    Side { h: hg, un, ut: 0.0, b: first.b }
                }
                None => Self::ghost(self.options.boundary_x[0], first, last),
            };
            put(0, face_flux(g, low, first));
            for i in 1..nx {
                put(i, face_flux(g, cell(i - 1), cell(i)));
            }
            let high = Self::ghost(self.options.boundary_x[1], last, first);
            put(nx, face_flux(g, last, high));
        }
        if nz == 1 {
            return (ax, 0.0);
        }
        let mut az = 0.0_f64;
        // z faces: the normal velocity is w, the tangential u.
        let side = |k: usize| Side { h: self.h[k], un: self.w[k], ut: self.u[k], b: self.b[k] };
        let faces = &mut self.fz;
        for j in 0..=nz {
            for i in 0..nx {
                let flux = if j == 0 {
                    let inside = side(i);
                    let g_side =
                        Self::ghost(self.options.boundary_z[0], inside, side((nz - 1) * nx + i));
                    face_flux(g, g_side, inside)
                } else if j == nz {
                    let inside = side((nz - 1) * nx + i);
                    let g_side = Self::ghost(self.options.boundary_z[1], inside, side(i));
                    face_flux(g, inside, g_side)
                } else {
                    face_flux(g, side((j - 1) * nx + i), side(j * nx + i))
                };
                let f = j * nx + i;
                faces.mass[f] = flux.mass;
                faces.mom_l[f] = flux.mom_l;
                faces.mom_r[f] = flux.mom_r;
                faces.tan[f] = flux.tan;
                az = az.max(flux.speed);
            }
        }
        (ax, az)
    }

    /// The CFL step for wave speeds `(a_x, a_z)`, at most
    /// [`crate::sim::MAX_TIME_STEP`].
    fn cfl_dt(&self, (ax, az): (f64, f64)) -> f64 {
        let max = f64::from(crate::sim::MAX_TIME_STEP);
        let a = ax + az;
        let dt = f64::from(self.options.cfl) * self.dx / a;
        if dt.is_finite() && dt < max {
            dt
        } else {
            max
        }
    }

    /// Advance by `dt` with the fluxes of [`ShallowWater::fluxes`].
    fn apply(&mut self, dt: f64) {
        let (nx, nz) = (self.nx, self.nz);
        let k = dt / self.dx;
        let (dry, g) = (self.dry, self.g);
        let n2 = f64::from(self.options.friction).powi(2);
        for j in 0..nz {
            let row = j * nx..(j + 1) * nx;
            let fo = j * (nx + 1);
            let (h, hu, hw) =
                (&mut self.h[row.clone()], &mut self.hu[row.clone()], &mut self.hw[row]);
            let fm = &self.fx.mass[fo..fo + nx + 1];
            let fl = &self.fx.mom_l[fo..fo + nx + 1];
            let fr = &self.fx.mom_r[fo..fo + nx + 1];
            let ft = &self.fx.tan[fo..fo + nx + 1];
            for i in 0..nx {
                h[i] -= k * (fm[i + 1] - fm[i]);
                hu[i] -= k * (fl[i + 1] - fr[i]);
                hw[i] -= k * (ft[i + 1] - ft[i]);
            }
            if nz > 1 {
                let (lo, hi) = (j * nx, (j + 1) * nx);
                let zm = (&self.fz.mass[lo..lo + nx], &self.fz.mass[hi..hi + nx]);
                let zl = &self.fz.mom_l[hi..hi + nx];
                let zr = &self.fz.mom_r[lo..lo + nx];
                let zt = (&self.fz.tan[lo..lo + nx], &self.fz.tan[hi..hi + nx]);
                for i in 0..nx {
                    h[i] -= k * (zm.1[i] - zm.0[i]);
                    hu[i] -= k * (zt.1[i] - zt.0[i]);
                    hw[i] -= k * (zl[i] - zr[i]);
                }
            }
            for i in 0..nx {
                if h[i] < dry {
                    // Positivity holds in exact arithmetic; a round-off
                    // negative (|h| ~ 1e-17) is put back to zero.
                    h[i] = h[i].max(0.0);
                    hu[i] = 0.0;
                    hw[i] = 0.0;
                } else if n2 > 0.0 {
                    let inv = 1.0 / h[i];
                    let speed = (hu[i] * hu[i] + hw[i] * hw[i]).sqrt() * inv;
                    let damp = 1.0 / (1.0 + dt * g * n2 * speed * inv.cbrt() * inv);
                    hu[i] *= damp;
                    hw[i] *= damp;
                }
            }
        }
        self.time += dt;
    }

    /// One substep at the CFL limit (at most
    /// [`crate::sim::MAX_TIME_STEP`] where the water is still or dry);
    /// returns its length (s).
    pub fn step_cfl(&mut self) -> f64 {
        let a = self.fluxes();
        let dt = self.cfl_dt(a);
        self.apply(dt);
        dt
    }

    /// Advance by `dt` seconds in CFL substeps, the last one shortened so
    /// that they cover `dt` exactly.
    ///
    /// # Errors
    /// [`SimError::TimeStep`] for a `dt` that is not finite, not positive
    /// or above [`crate::sim::MAX_TIME_STEP`]; [`SimError::Limit`] when it
    /// needs more than [`Limits::max_substeps`] substeps (refused before
    /// the first when the current wave speeds say so; otherwise the state
    /// stays after the substeps taken).
    pub fn step(&mut self, dt: f32) -> Result<ShallowStep, SimError> {
        check_dt(dt)?;
        let dt = f64::from(dt);
        let max = Limits::current().max_substeps as u64;
        let mut done = 0.0;
        let mut substeps = 0_u64;
        loop {
            let a = self.fluxes();
            let cfl = self.cfl_dt(a);
            if substeps == 0 {
                let estimate = (dt / cfl).ceil();
                Limits::check(
                    "max_substeps",
                    "substeps",
                    estimate.min(u64::MAX as f64) as u64,
                    max,
                )?;
            }
            substeps += 1;
            Limits::check("max_substeps", "substeps", substeps, max)?;
            let remaining = dt - done;
            if cfl >= remaining {
                self.apply(remaining);
                break;
            }
            self.apply(cfl);
            done += cfl;
        }
        let mut report = self.report();
        report.substeps = substeps as u32;
        Ok(report)
    }

    /// The volume, speed, wet and breaking counts of the current state
    /// (`substeps` 0).
    #[must_use]
    pub fn report(&self) -> ShallowStep {
        let (nx, nz, dry, g) = (self.nx, self.nz, self.dry, self.g);
        let mut max_speed = 0.0_f64;
        let mut wet_cells = 0;
        let mut breaking = 0;
        let inv2dx = 0.5 / self.dx;
        let wet = |k: usize| self.h[k] >= dry;
        for j in 0..nz {
            for i in 0..nx {
                let k = j * nx + i;
                let h = self.h[k];
                if h < dry {
                    continue;
                }
                wet_cells += 1;
                let speed = (self.hu[k] * self.hu[k] + self.hw[k] * self.hw[k]).sqrt() / h;
                max_speed = max_speed.max(speed);
                let eta = |k: usize| self.b[k] + self.h[k];
                let sx = if i > 0 && i + 1 < nx && wet(k - 1) && wet(k + 1) {
                    (eta(k + 1) - eta(k - 1)) * inv2dx
                } else {
                    0.0
                };
                let sz = if j > 0 && j + 1 < nz && wet(k - nx) && wet(k + nx) {
                    (eta(k + nx) - eta(k - nx)) * inv2dx
                } else {
                    0.0
                };
                let slope = (sx * sx + sz * sz).sqrt();
                if slope >= BREAKING_SLOPE || speed >= BREAKING_FROUDE * (g * h).sqrt() {
                    breaking += 1;
                }
            }
        }
        ShallowStep { substeps: 0, volume: self.volume(), max_speed, wet_cells, breaking }
    }

    /// Cell coordinate, lower index and fraction along an axis of `n` cells
    /// for the surface parameter `t ∈ [0, 1]`.
    #[inline]
    fn axis(n: usize, t: f64) -> (usize, usize, f64) {
        if n == 1 {
            return (0, 0, 0.0);
        }
        let s = t.clamp(0.0, 1.0) * (n - 1) as f64;
        let i0 = (s.floor() as usize).min(n - 2);
        (i0, i0 + 1, s - i0 as f64)
    }

    /// Height, `∂H/∂x` and `∂H/∂z` of the bilinear display surface.
    #[inline]
    fn bilinear(
        &self,
        (i0, i1, fx): (usize, usize, f64),
        (j0, j1, fz): (usize, usize, f64),
    ) -> (f64, f64, f64) {
        let nx = self.nx;
        let h00 = self.display(j0 * nx + i0);
        let h10 = self.display(j0 * nx + i1);
        let h01 = self.display(j1 * nx + i0);
        let h11 = self.display(j1 * nx + i1);
        let lo = h00 + fx * (h10 - h00);
        let hi = h01 + fx * (h11 - h01);
        let height = lo + fz * (hi - lo);
        let inv = 1.0 / self.dx;
        let hx = if nx > 1 { ((1.0 - fz) * (h10 - h00) + fz * (h11 - h01)) * inv } else { 0.0 };
        let hz = if self.nz > 1 { (hi - lo) * inv } else { 0.0 };
        (height, hx, hz)
    }
}

impl Surface for ShallowWater {
    fn domain(&self) -> SurfaceDomain {
        SurfaceDomain::UNIT
    }

    fn partials(&self, u: f64, v: f64) -> Partials {
        let e = self.extent();
        let (x, z) = self.world(u, v);
        let (h, hx, hz) = self.bilinear(Self::axis(self.nx, v), Self::axis(self.nz, u));
        let (w, d) = (f64::from(e.width()), f64::from(e.depth()));
        Partials {
            point: DVec3::new(x, h, z),
            du: DVec3::new(0.0, hz * d, d),
            dv: DVec3::new(w, hx * w, 0.0),
        }
    }

    fn point(&self, u: f64, v: f64) -> DVec3 {
        let (x, z) = self.world(u, v);
        let (h, _, _) = self.bilinear(Self::axis(self.nx, v), Self::axis(self.nz, u));
        DVec3::new(x, h, z)
    }

    fn normal(&self, u: f64, v: f64) -> DVec3 {
        let (_, hx, hz) = self.bilinear(Self::axis(self.nx, v), Self::axis(self.nz, u));
        DVec3::new(-hx, 1.0, -hz).normalize()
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
        for &u in us {
            let zu = Self::axis(self.nz, u);
            let (_, z) = self.world(u, 0.0);
            for &v in vs {
                let (x, _) = self.world(u, v);
                let (h, hx, hz) = self.bilinear(Self::axis(self.nx, v), zu);
                points.push(DVec3::new(x, h, z));
                normals.push(DVec3::new(-hx, 1.0, -hz).normalize());
            }
        }
    }
}

impl ShallowWater {
    /// The ground point `(x, z)` of surface parameters `(u, v)`, in `f64`.
    #[inline]
    fn world(&self, u: f64, v: f64) -> (f64, f64) {
        let e = self.extent();
        let (u, v) = (u.clamp(0.0, 1.0), v.clamp(0.0, 1.0));
        (f64::from(e.x[0]) + v * f64::from(e.width()), f64::from(e.z[0]) + u * f64::from(e.depth()))
    }
}

/// Ritter's (1892) dam break: depth and velocity `(h, u)` at `x` and time
/// `t ≥ 0` after a dam at `x0` holding depth `h0` upstream (`x < x0`) over a
/// dry, flat, frictionless bed gives way. With `c₀ = √(g h₀)` and
/// `ξ = (x − x0)/t`: `(h0, 0)` for `ξ ≤ −c₀`, `h = (2c₀ − ξ)²/(9g)`,
/// `u = 2(ξ + c₀)/3` for `−c₀ < ξ < 2c₀`, and dry `(0, 0)` beyond the front
/// `ξ ≥ 2c₀`. At `t ≤ 0` it is the initial step.
#[must_use]
pub fn ritter_dam_break(x: f64, t: f64, h0: f64, x0: f64, g: f64) -> (f64, f64) {
    if t <= 0.0 {
        return if x < x0 { (h0, 0.0) } else { (0.0, 0.0) };
    }
    let c0 = (g * h0).sqrt();
    let xi = (x - x0) / t;
    if xi <= -c0 {
        (h0, 0.0)
    } else if xi < 2.0 * c0 {
        let s = 2.0 * c0 - xi;
        (s * s / (9.0 * g), 2.0 * (xi + c0) / 3.0)
    } else {
        (0.0, 0.0)
    }
}

#[cfg(test)]
#[path = "shallow_tests.rs"]
mod tests;
