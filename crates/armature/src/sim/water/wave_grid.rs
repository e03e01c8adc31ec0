//! Water as a surface of coupled oscillators: the height-field wave
//! equation (Chapter 21, "Modeling Techniques", level 1; Müller, "Fast
//! Water Simulation for Games Using Height Fields", GDC 2008).
//!
//! ## The model
//!
//! A column of water stands at every node `(x₀ + i·h, z₀ + j·h)`,
//! `i < nx`, `j < nz`, with a height offset `u` (the surface is at
//! `y = u`, rest level 0) and a vertical velocity `v`. Each column is pulled
//! towards its four neighbours, which is the five-point discretisation of
//! the wave equation `u_tt = c² ∇²u − d·u_t`:
//!
//! ```text
//! v ← e^(−d·Δt) · v + Δt · c² (u_E + u_W + u_N + u_S − 4u) / h²
//! u ← u + Δt · v
//! ```
//!
//! (symplectic Euler: the kick uses the old heights, the drift the new
//! velocities; eliminating `v` gives the leapfrog recurrence
//! `u⁺ − 2u + u⁻ = Δt² c² ∇ₕ²u`, whose plane waves obey
//! `sin(ωΔt/2)/Δt = (c/h)·√(sin²(kₓh/2) + sin²(k_z h/2))`). The damping is
//! integrated exactly (the factor `e^(−d·Δt)`), so it never destabilises.
//!
//! **Stability and substeps.** The scheme is stable for `c·Δt/h ≤ 1/√2`.
//! [`WaveGrid::max_stable_step`] is that bound times a safety factor of
//! [`SAFETY`] = 0.9. [`WaveGrid::step`] sub-steps automatically: a step `dt`
//! is cut into `n = ⌈dt / max_stable_step⌉` equal substeps; it is refused
//! with [`SimError::Limit`] when `n` exceeds
//! [`Limits::max_substeps`](crate::limits::Limits::max_substeps), and with
//! [`SimError::TimeStep`] when `dt` is not finite and positive or exceeds
//! [`crate::sim::MAX_TIME_STEP`].
//!
//! **Boundaries** ([`Boundary`]):
//! * [`Boundary::Reflecting`]: zero gradient (Neumann) with mirror ghost
//!   nodes: a missing neighbour is the node itself, so the stencil is the
//!   graph Laplacian of the grid, `Σ_i ∇ₕ²u_i = 0`, and with no damping the
//!   volume `Σu·h²` is conserved exactly (to round-off) whenever the total
//!   velocity is zero;
//!
//!   In f32 the rounding of the kicks makes `Σv` wander as a random walk
//!   and the volume with it (as `t^1.5`: a drift of 1.5e-5 of the volume in
//!   2000 steps of a 64 × 48 pool, measured); each kick therefore adds the
//!   same tiny correction to every column that returns `Σv` to the value the
//!   scheme keeps exactly (`Σv` times `e^(−d·Δt)` per substep), measured in
//!   the drift pass. Everything but the sponge conserves volume this way to
//!   the rounding of one substep;
//! * [`Boundary::Periodic`]: the grid wraps in both directions (period
//!   `nx·h` by `nz·h`);
//! * [`Boundary::Absorbing`]: a sponge layer of the given width (metres)
//!   inside the reflecting edge, where the velocity is damped by the extra
//!   rate `σ(δ) = σₘ·s²(3 − 2s)`, `s = 1 − δ/width` for a node `δ` metres
//!   from the nearest edge (zero slope where the layer starts, so the layer
//!   itself reflects little), `σₘ = 8·c/width`; measured in the tests: an
//!   outgoing ring keeps under 5 % of its energy once it has had time to
//!   leave, where a reflecting grid keeps all of it.
//!
//! **Energy.** The scheme conserves exactly (with no damping and
//! a fixed `Δt`) the modified energy
//! `E = h²/2 · (Σv² + uᵀKu − Δt·vᵀKu)`, where `uᵀKu = (c²/h²) Σ_edges (u_a − u_b)²`
//! is the discrete potential (`K = −c²∇ₕ²`). [`WaveGrid::energy`] returns it
//! for the last substep length (`m⁴/s²`, energy per unit density). For a
//! stable step, `|Δt·vᵀKu| ≤ 2·SAFETY·(½|v|² + ½uᵀKu)`, so `E` is within a
//! factor `1 ± 0.9` of the plain kinetic + potential sum and bounds it.
//!
//! ## Interaction
//!
//! * [`WaveGrid::disturb`]: a smooth cosine bump of velocity,
//!   `Δv = impulse·½(1 + cos(π r/radius))` for `r < radius` (so `impulse` is
//!   the peak change in m/s; negative pushes the water down). It adds volume
//!   at the rate `Σ Δv·h²` until damping stops the columns.
//! * Rain ([`Rain`], [`WaveGrid::set_rain`]): drops fall as a Poisson
//!   process in time of rate `rate × area` over the grid's extent, at
//!   uniformly random places, from a seeded [`SplitMix64`]; each is a
//!   [`WaveGrid::disturb`] at the start of the step it falls in. The same
//!   seed gives the same drops.
//! * Pushers ([`Pusher`], [`WaveGrid::set_pushers`]): spheres and capsules
//!   moving through the water. Every substep the bodies are placed by linear
//!   interpolation between their positions at the last step and those set
//!   now; the depth of each body below the rest level under every column
//!   (the length of its vertical chord below `y = 0`) is computed, its change
//!   since the last substep is taken out of the column, and the total taken
//!   out is spread evenly over the ring of columns just outside the union of
//!   the old and new footprints (the 8-neighbours of the footprint), so the
//!   volume is conserved (to f32 round-off; measured in the tests).
//!
//! ## As a surface
//!
//! [`WaveGrid`] is a [`Surface`] over the unit square (`u` along z, `v`
//! along x, as [`At`](super::At)): heights interpolate bilinearly, and the
//! normals come from central-difference slopes at the nodes (one-sided by the
//! boundary rule at the edges), interpolated bilinearly.
//!
//! ```
//! use armature::sim::water::{WaveGrid, WaveGridOptions};
//! let mut grid = WaveGrid::new(&WaveGridOptions { damping: 0.0, ..WaveGridOptions::DEFAULT })?;
//! let mut heights = vec![0.0; grid.heights().len()];
//! heights[64 * 128 + 64] = 0.01;
//! let velocities = vec![0.0; heights.len()];
//! grid.set_state(&heights, &velocities)?;
//! let v0 = grid.volume();
//! let report = grid.step(1.0 / 30.0)?; // more than one stable step: sub-stepped
//! assert_eq!(report.substeps, 2);
//! assert!((grid.volume() - v0).abs() < 1e-6 * v0);
//! # Ok::<(), armature::SimError>(())
//! ```

use super::{check_dt, Extent, WaterSample};
use crate::error::SimError;
use crate::limits::Limits;
use crate::rng::SplitMix64;
use crate::surface::{Partials, Surface, SurfaceDomain};
use crate::validate;
use glam::{DVec3, Vec3};

/// The safety factor on the stability bound `c·Δt/h ≤ 1/√2` that
/// [`WaveGrid::max_stable_step`] applies.
pub const SAFETY: f32 = 0.9;

/// The largest `|impulse|` (m/s) a disturbance or a rain drop takes.
pub const MAX_IMPULSE: f32 = 1.0e3;

/// The largest coordinate or radius (m) a pusher takes.
pub const MAX_PUSHER_COORDINATE: f32 = 1.0e6;

/// How the grid's edges treat waves.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "kind", rename_all = "snake_case"))]
pub enum Boundary {
    /// Zero-gradient (Neumann) walls that reflect waves and conserve volume.
    Reflecting,
    /// The grid wraps around in x and in z.
    Periodic,
    /// A sponge layer `width` metres wide along every edge that absorbs
    /// outgoing waves (inside a reflecting edge).
    Absorbing {
        /// Width of the layer (m), positive.
        width: f32,
    },
}

/// The options of a [`WaveGrid`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct WaveGridOptions {
    /// Columns along x and z, `[nx, nz]`, each at least 2, `nx·nz` within
    /// [`Limits::max_vertices`](crate::limits::Limits::max_vertices).
    pub cells: [usize; 2],
    /// Distance between neighbouring columns, `h` (m), positive.
    pub spacing: f32,
    /// The ground point `(x₀, z₀)` of column `(0, 0)`.
    pub origin: [f32; 2],
    /// Wave speed `c` (m/s), positive.
    pub speed: f32,
    /// Velocity damping rate `d` (1/s), non-negative.
    pub damping: f32,
    /// The edges.
    pub boundary: Boundary,
}

impl WaveGridOptions {
    /// 128 × 128 columns 0.1 m apart centred on the origin
    /// (`[-6.35, 6.35]²`), waves at 2 m/s, damping 0.05/s, reflecting edges.
    pub const DEFAULT: Self = Self {
        cells: [128, 128],
        spacing: 0.1,
        origin: [-6.35, -6.35],
        speed: 2.0,
        damping: 0.05,
        boundary: Boundary::Reflecting,
    };
}

impl Default for WaveGridOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A rigid body that pushes water aside as it moves.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "kind", rename_all = "snake_case"))]
pub enum Pusher {
    /// A ball.
    Sphere {
        /// Centre (m).
        center: Vec3,
        /// Radius (m), positive.
        radius: f32,
    },
    /// The points within `radius` of the segment `a–b`.
    Capsule {
        /// One end of the axis (m).
        a: Vec3,
        /// The other end of the axis (m).
        b: Vec3,
        /// Radius (m), positive.
        radius: f32,
    },
}

impl Pusher {
    fn validate(&self, index: usize) -> Result<(), SimError> {
        let ok = |p: Vec3| p.is_finite() && p.abs().max_element() <= MAX_PUSHER_COORDINATE;
        let (a, b, radius) = match *self {
            Self::Sphere { center, radius } => (center, center, radius),
            Self::Capsule { a, b, radius } => (a, b, radius),
        };
        for p in [a, b] {
            if !ok(p) {
                return Err(SimError::NotFinite { field: "pushers", index, value: p.to_array() });
            }
        }
        if !(radius.is_finite() && radius > 0.0 && radius <= MAX_PUSHER_COORDINATE) {
            return validate::scalar(
                "pushers[].radius",
                "positive, finite and at most 1e6",
                f64::from(radius),
            );
        }
        Ok(())
    }

    /// The body halfway `t ∈ [0, 1]` from `self` to `to` (`to` where the
    /// kinds differ).
    fn lerp(&self, to: &Self, t: f32) -> Self {
        match (self, to) {
            (Self::Sphere { center: c0, radius: r0 }, Self::Sphere { center: c1, radius: r1 }) => {
                Self::Sphere { center: c0.lerp(*c1, t), radius: r0 + (r1 - r0) * t }
            }
            (
                Self::Capsule { a: a0, b: b0, radius: r0 },
                Self::Capsule { a: a1, b: b1, radius: r1 },
            ) => {
                Self::Capsule { a: a0.lerp(*a1, t), b: b0.lerp(*b1, t), radius: r0 + (r1 - r0) * t }
            }
            _ => *to,
        }
    }

    /// The ground rectangle `[x0, x1, z0, z1]` the body covers.
    fn footprint(&self) -> [f32; 4] {
        match *self {
            Self::Sphere { center, radius } => {
                [center.x - radius, center.x + radius, center.z - radius, center.z + radius]
            }
            Self::Capsule { a, b, radius } => [
                a.x.min(b.x) - radius,
                a.x.max(b.x) + radius,
                a.z.min(b.z) - radius,
                a.z.max(b.z) + radius,
            ],
        }
    }

    /// The lowest point of the body.
    fn bottom(&self) -> f32 {
        match *self {
            Self::Sphere { center, radius } => center.y - radius,
            Self::Capsule { a, b, radius } => a.y.min(b.y) - radius,
        }
    }

    /// The vertical chord `[y0, y1]` of the body over ground point `(x, z)`,
    /// if the vertical line meets it.
    fn chord(&self, x: f32, z: f32) -> Option<(f32, f32)> {
        match *self {
            Self::Sphere { center, radius } => sphere_chord(center, radius, x, z),
            Self::Capsule { a, b, radius } => {
                let mut lo = f32::INFINITY;
                let mut hi = f32::NEG_INFINITY;
                let mut add = |c: Option<(f32, f32)>| {
                    if let Some((y0, y1)) = c {
                        lo = lo.min(y0);
                        hi = hi.max(y1);
                    }
                };
                add(sphere_chord(a, radius, x, z));
                add(sphere_chord(b, radius, x, z));
                add(cylinder_chord(a, b, radius, x, z));
                (lo <= hi).then_some((lo, hi))
            }
        }
    }

    /// The depth of the body below the rest level `y = 0` over `(x, z)`.
    fn depth(&self, x: f32, z: f32) -> f32 {
        match self.chord(x, z) {
            Some((y0, y1)) => (y1.min(0.0) - y0).max(0.0),
            None => 0.0,
        }
    }
}

fn sphere_chord(c: Vec3, r: f32, x: f32, z: f32) -> Option<(f32, f32)> {
    let (dx, dz) = (x - c.x, z - c.z);
    let q = r * r - dx * dx - dz * dz;
    (q >= 0.0).then(|| {
        let s = q.sqrt();
        (c.y - s, c.y + s)
    })
}

/// The part of the vertical line over `(x, z)` within `r` of the segment
/// `a–b` whose projection onto the segment falls inside it.
fn cylinder_chord(a: Vec3, b: Vec3, r: f32, x: f32, z: f32) -> Option<(f32, f32)> {
    let d = (b - a).as_dvec3();
    let dd = d.length_squared();
    if dd <= 0.0 {
        return None;
    }
    let w = DVec3::new(f64::from(x), 0.0, f64::from(z)) - a.as_dvec3();
    let r = f64::from(r);
    // |w + y·ŷ|² − ((w + y·ŷ)·d)²/dd ≤ r², a quadratic A y² + B y + C ≤ 0.
    let wd = w.dot(d);
    let qa = 1.0 - d.y * d.y / dd;
    let qb = 2.0 * (w.y - wd * d.y / dd);
    let qc = w.length_squared() - wd * wd / dd - r * r;
    let (mut lo, mut hi) = if qa > 1e-12 {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            return None;
        }
        let s = disc.sqrt();
        ((-qb - s) / (2.0 * qa), (-qb + s) / (2.0 * qa))
    } else if qc <= 0.0 {
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        return None;
    };
    // 0 ≤ (wd + y·d.y)/dd ≤ 1.
    if d.y.abs() > 1e-12 * dd.sqrt() {
        let (t0, t1) = (-wd / d.y, (dd - wd) / d.y);
        lo = lo.max(t0.min(t1));
        hi = hi.min(t0.max(t1));
    } else if !(0.0..=dd).contains(&wd) {
        return None;
    }
    (lo <= hi && lo.is_finite() && hi.is_finite()).then_some((lo as f32, hi as f32))
}

/// Rain: drops at random places, as a Poisson process in time.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Rain {
    /// Drops per square metre per second, non-negative.
    pub rate: f32,
    /// Radius of each drop's disturbance (m), positive.
    pub radius: f32,
    /// Peak velocity change of each drop (m/s; negative pushes down).
    pub impulse: f32,
    /// Seed of the drops' [`SplitMix64`].
    pub seed: u64,
}

impl Rain {
    /// Two drops per m² per second, 0.15 m wide, −0.5 m/s, seed 1.
    pub const DEFAULT: Self = Self { rate: 2.0, radius: 0.15, impulse: -0.5, seed: 1 };
}

impl Default for Rain {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What one [`WaveGrid::step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveStep {
    /// Substeps taken.
    pub substeps: u32,
    /// Length of each substep (s).
    pub substep: f32,
    /// Rain drops that fell.
    pub drops: u32,
    /// [`WaveGrid::volume`] after the step.
    pub volume: f64,
    /// [`WaveGrid::energy`] after the step.
    pub energy: f64,
}

/// The height-field wave equation on a grid of columns; see the
/// [module docs](self).
#[derive(Debug, Clone)]
pub struct WaveGrid {
    options: WaveGridOptions,
    nx: usize,
    nz: usize,
    u: Vec<f32>,
    v: Vec<f32>,
    time: f64,
    /// The last substep length (for the energy), or the stable step.
    last_substep: f32,
    /// Sponge rate σ per column (absorbing edges only; empty otherwise).
    sigma: Vec<f32>,
    /// `e^(−σ·Δt)` for `sponge_dt`.
    sponge_factor: Vec<f32>,
    sponge_dt: f32,
    rain: Option<Rain>,
    rng: SplitMix64,
    /// Time of the next drop.
    next_drop: f64,
    /// Bodies at the end of the last step, and where they are now.
    pushers_from: Vec<Pusher>,
    pushers_to: Vec<Pusher>,
    /// Depth displaced under each column so far (zero away from bodies).
    displaced: Vec<f32>,
    /// `Σv` as the scheme keeps it in exact arithmetic (`None`: measure it
    /// at the next substep; absent with a sponge), and the per-column
    /// correction the next kick adds to hold it there.
    momentum: Option<f64>,
    momentum_fix: f32,
    /// Scratch: the new depths and footprints of a pusher substep.
    scratch: Vec<f32>,
    ring: Vec<usize>,
    /// The ground rectangle of the columns with displaced water, if any.
    displaced_rect: Option<[f32; 4]>,
}

impl WaveGrid {
    /// A grid at rest.
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `cells[0]`, `cells[1]`, `spacing`,
    /// `origin`, `speed`, `damping` or `boundary.width`;
    /// [`SimError::Limit`] when `nx·nz` exceeds the vertex limit.
    pub fn new(options: &WaveGridOptions) -> Result<Self, SimError> {
        let [nx, nz] = options.cells;
        validate::count_in("cells[0]", "at least 2", nx, 2..=usize::MAX)?;
        validate::count_in("cells[1]", "at least 2", nz, 2..=usize::MAX)?;
        Limits::current()
            .check_vertices("wave grid columns", (nx as u64).saturating_mul(nz as u64))?;
        validate::positive("spacing", f64::from(options.spacing))?;
        if !(options.origin[0].is_finite() && options.origin[1].is_finite()) {
            return validate::vector(
                "origin",
                "finite",
                &[f64::from(options.origin[0]), f64::from(options.origin[1])],
            );
        }
        validate::positive("speed", f64::from(options.speed))?;
        validate::non_negative("damping", f64::from(options.damping))?;
        let far = options.origin[0].abs().max(options.origin[1].abs())
            + options.spacing * nx.max(nz) as f32;
        if !far.is_finite() {
            return validate::scalar(
                "spacing",
                "small enough that the extent is finite",
                f64::from(options.spacing),
            );
        }
        let n = nx * nz;
        let mut sigma = Vec::new();
        if let Boundary::Absorbing { width } = options.boundary {
            validate::positive("boundary.width", f64::from(width))?;
            let smax = 8.0 * options.speed / width;
            let h = options.spacing;
            sigma = (0..n)
                .map(|k| {
                    let (i, j) = (k % nx, k / nx);
                    let d = i.min(nx - 1 - i).min(j).min(nz - 1 - j) as f32 * h;
                    let s = (1.0 - d / width).max(0.0);
                    smax * s * s * (3.0 - 2.0 * s)
                })
                .collect();
        }
        let mut grid = Self {
            options: *options,
            nx,
            nz,
            u: vec![0.0; n],
            v: vec![0.0; n],
            time: 0.0,
            last_substep: 0.0,
            sponge_factor: Vec::new(),
            sigma,
            sponge_dt: 0.0,
            rain: None,
            rng: SplitMix64::new(0),
            next_drop: f64::INFINITY,
            pushers_from: Vec::new(),
            pushers_to: Vec::new(),
            displaced: vec![0.0; n],
            scratch: vec![0.0; n],
            ring: Vec::new(),
            displaced_rect: None,
            momentum: None,
            momentum_fix: 0.0,
        };
        grid.last_substep = grid.max_stable_step();
        Ok(grid)
    }

    /// The options it was built with.
    #[must_use]
    pub fn options(&self) -> &WaveGridOptions {
        &self.options
    }

    /// The ground rectangle of the nodes: `[x₀, x₀ + (nx−1)h] × [z₀, z₀ + (nz−1)h]`.
    #[must_use]
    pub fn extent(&self) -> Extent {
        let h = self.options.spacing;
        let [x0, z0] = self.options.origin;
        Extent { x: [x0, x0 + (self.nx - 1) as f32 * h], z: [z0, z0 + (self.nz - 1) as f32 * h] }
    }

    /// Columns along x and z, `[nx, nz]`.
    #[must_use]
    pub fn cells(&self) -> [usize; 2] {
        [self.nx, self.nz]
    }

    /// The longest substep [`WaveGrid::step`] takes:
    /// `SAFETY · h / (c·√2)` with [`SAFETY`] = 0.9.
    #[must_use]
    pub fn max_stable_step(&self) -> f32 {
        SAFETY * self.options.spacing / (self.options.speed * std::f32::consts::SQRT_2)
    }

    /// Advance by `dt` seconds in `⌈dt / max_stable_step⌉` equal substeps:
    /// rain first, then per substep the pushers and the wave update. The
    /// report measures the volume and energy afterwards (an `O(n)` pass; see
    /// [`WaveGrid::advance`] for the step alone).
    ///
    /// # Errors
    /// [`SimError::TimeStep`] for a `dt` that is not finite and positive or exceeds
    /// [`crate::sim::MAX_TIME_STEP`];
    /// [`SimError::Limit`] when the substeps would exceed
    /// [`Limits::max_substeps`](crate::limits::Limits::max_substeps).
    pub fn step(&mut self, dt: f32) -> Result<WaveStep, SimError> {
        let (substeps, drops) = self.advance_counting(dt)?;
        Ok(WaveStep {
            substeps,
            substep: self.last_substep,
            drops,
            volume: self.volume(),
            energy: self.energy(),
        })
    }

    /// [`WaveGrid::step`] without the report's measurements: the number of
    /// substeps taken.
    ///
    /// # Errors
    /// As [`WaveGrid::step`].
    pub fn advance(&mut self, dt: f32) -> Result<u32, SimError> {
        self.advance_counting(dt).map(|(n, _)| n)
    }

    /// How many substeps `dt` takes, and their length.
    ///
    /// # Errors
    /// As [`WaveGrid::step`].
    pub fn substeps_for(&self, dt: f32) -> Result<(u32, f32), SimError> {
        check_dt(dt)?;
        let n = (f64::from(dt) / f64::from(self.max_stable_step())).ceil().max(1.0);
        let max = Limits::current().max_substeps;
        if n > max as f64 {
            return Err(Limits::check("max_substeps", "wave grid substeps", n as u64, max as u64)
                .unwrap_err()
                .into());
        }
        Ok((n as u32, dt / n as f32))
    }

    fn advance_counting(&mut self, dt: f32) -> Result<(u32, u32), SimError> {
        let (n, sub) = self.substeps_for(dt)?;
        let drops = self.rain_fall(f64::from(dt));
        self.last_substep = sub;
        if !self.sigma.is_empty() && self.sponge_dt != sub {
            self.sponge_factor = self.sigma.iter().map(|s| (-s * sub).exp()).collect();
            self.sponge_dt = sub;
        }
        for k in 0..n {
            if !self.pushers_to.is_empty() || self.displaced_rect.is_some() {
                self.push((k + 1) as f32 / n as f32);
            }
            self.substep(sub);
        }
        self.pushers_from.clone_from(&self.pushers_to);
        self.time += f64::from(dt);
        Ok((n, drops))
    }

    /// One wave substep of `dt` (within the stable bound).
    fn substep(&mut self, dt: f32) {
        let (nx, nz) = (self.nx, self.nz);
        let h = self.options.spacing;
        let k = dt * self.options.speed * self.options.speed / (h * h);
        let f = (-self.options.damping * dt).exp();
        let periodic = self.options.boundary == Boundary::Periodic;
        let conserve = self.sigma.is_empty();
        if conserve && self.momentum.is_none() {
            self.momentum = Some(self.v.iter().map(|&v| f64::from(v)).sum());
        }
        let add = self.momentum_fix;
        let u = &self.u;
        for (j, vrow) in self.v.chunks_exact_mut(nx).enumerate() {
            let (ju, jd) = if periodic {
                ((j + nz - 1) % nz, (j + 1) % nz)
            } else {
                (j.saturating_sub(1), (j + 1).min(nz - 1))
            };
            let row = &u[j * nx..(j + 1) * nx];
            let up = &u[ju * nx..(ju + 1) * nx];
            let dn = &u[jd * nx..(jd + 1) * nx];
            kick_row(vrow, row, up, dn, [k, f, add], periodic);
        }
        if !self.sponge_factor.is_empty() {
            for (v, g) in self.v.iter_mut().zip(&self.sponge_factor) {
                *v *= g;
            }
        }
        let mut total = 0.0f64;
        for (urow, vrow) in self.u.chunks_exact_mut(nx).zip(self.v.chunks_exact(nx)) {
            total += drift_row(urow, vrow, dt);
        }
        // Round-off makes Σv (and so the volume) wander; the next kick
        // puts Σv back where the scheme keeps it exactly (f·Σv).
        self.momentum_fix = 0.0;
        if let Some(m) = self.momentum.as_mut() {
            *m *= f64::from(f);
            self.momentum_fix = (f64::from(f) * (*m - total) / (nx * nz) as f64) as f32;
        }
    }

    /// Poke the water at `(x, z)`: add `impulse·½(1 + cos(π r/radius))` to
    /// the velocity of the columns within `radius` (see the module docs).
    /// Points off the grid touch only the columns within reach, if any.
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `x`, `z`, `radius` (positive and
    /// finite) or `impulse` (finite, `|impulse| ≤` [`MAX_IMPULSE`]).
    pub fn disturb(&mut self, x: f32, z: f32, radius: f32, impulse: f32) -> Result<(), SimError> {
        validate::finite("x", f64::from(x))?;
        validate::finite("z", f64::from(z))?;
        validate::positive("radius", f64::from(radius))?;
        if !(impulse.is_finite() && impulse.abs() <= MAX_IMPULSE) {
            return validate::scalar(
                "impulse",
                "finite, at most 1e3 in magnitude",
                f64::from(impulse),
            );
        }
        self.bump(x, z, radius, impulse);
        Ok(())
    }

    fn bump(&mut self, x: f32, z: f32, radius: f32, impulse: f32) {
        let Some((i0, i1, j0, j1)) =
            self.index_box([x - radius, x + radius, z - radius, z + radius])
        else {
            return;
        };
        let h = self.options.spacing;
        let [x0, z0] = self.options.origin;
        for j in j0..=j1 {
            let dz = z0 + j as f32 * h - z;
            for i in i0..=i1 {
                let dx = x0 + i as f32 * h - x;
                let r = (dx * dx + dz * dz).sqrt();
                if r < radius {
                    let w = 0.5 * (1.0 + (std::f32::consts::PI * r / radius).cos());
                    self.v[j * self.nx + i] += impulse * w;
                }
            }
        }
        self.momentum = None;
        self.momentum_fix = 0.0;
    }

    /// The node index box `[i0, i1] × [j0, j1]` covering a ground rectangle,
    /// clipped to the grid; `None` when it misses the grid.
    fn index_box(&self, r: [f32; 4]) -> Option<(usize, usize, usize, usize)> {
        let h = self.options.spacing;
        let [x0, z0] = self.options.origin;
        let lo = |a: f32, o: f32| ((a - o) / h).ceil();
        let hi = |b: f32, o: f32| ((b - o) / h).floor();
        let (a0, a1) = (lo(r[0], x0).max(0.0), hi(r[1], x0).min((self.nx - 1) as f32));
        let (b0, b1) = (lo(r[2], z0).max(0.0), hi(r[3], z0).min((self.nz - 1) as f32));
        (a0 <= a1 && b0 <= b1).then_some((a0 as usize, a1 as usize, b0 as usize, b1 as usize))
    }

    /// Start (`Some`) or stop (`None`) rain; the drop sequence restarts from `rain.seed`.
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `rain.rate` (non-negative, finite),
    /// `rain.radius` (positive, finite) or `rain.impulse`;
    /// [`SimError::Limit`] when more than
    /// [`Limits::max_particles`](crate::limits::Limits::max_particles) drops
    /// would be expected in the longest step.
    pub fn set_rain(&mut self, rain: Option<Rain>) -> Result<(), SimError> {
        if let Some(r) = rain {
            validate::non_negative("rain.rate", f64::from(r.rate))?;
            validate::positive("rain.radius", f64::from(r.radius))?;
            if !(r.impulse.is_finite() && r.impulse.abs() <= MAX_IMPULSE) {
                return validate::scalar(
                    "rain.impulse",
                    "finite, at most 1e3 in magnitude",
                    f64::from(r.impulse),
                );
            }
            let e = self.extent();
            let expected = f64::from(r.rate)
                * f64::from(e.width())
                * f64::from(e.depth())
                * f64::from(crate::sim::MAX_TIME_STEP);
            Limits::check(
                "max_particles",
                "rain drops per step",
                expected.ceil() as u64,
                Limits::current().max_particles as u64,
            )?;
            self.rng = SplitMix64::new(r.seed);
            self.next_drop = self.time + self.exp_gap(r.rate);
        } else {
            self.next_drop = f64::INFINITY;
        }
        self.rain = rain;
        Ok(())
    }

    /// The time to the next drop: exponential with rate `rate × area`.
    fn exp_gap(&mut self, rate: f32) -> f64 {
        let e = self.extent();
        let lambda = f64::from(rate) * f64::from(e.width()) * f64::from(e.depth());
        if lambda <= 0.0 {
            return f64::INFINITY;
        }
        -(1.0 - self.rng.next_f64()).ln() / lambda
    }

    /// The drops that fall in `[time, time + dt)`, each a disturbance.
    fn rain_fall(&mut self, dt: f64) -> u32 {
        let Some(r) = self.rain else { return 0 };
        let end = self.time + dt;
        let e = self.extent();
        let mut drops = 0;
        while self.next_drop < end {
            let x = self.rng.f32_in(e.x[0], e.x[1]);
            let z = self.rng.f32_in(e.z[0], e.z[1]);
            self.bump(x, z, r.radius, r.impulse);
            drops += 1;
            self.next_drop += self.exp_gap(r.rate);
        }
        drops
    }

    /// Where the pushing bodies are now. The next [`WaveGrid::step`] moves
    /// them from where they were at the last step to here (linearly over its
    /// substeps) and moves the water by the change of their submerged depth;
    /// a different number of bodies starts again from these positions (the
    /// water they already displaced stays displaced until they move). An
    /// empty slice lets the water flow back on the next step.
    ///
    /// # Errors
    /// [`SimError::NotFinite`] (field `"pushers"`) for a point that is not
    /// finite or beyond [`MAX_PUSHER_COORDINATE`];
    /// [`SimError::Parameter`] naming `pushers[].radius`.
    pub fn set_pushers(&mut self, pushers: &[Pusher]) -> Result<(), SimError> {
        for (k, p) in pushers.iter().enumerate() {
            p.validate(k)?;
        }
        if pushers.len() != self.pushers_to.len() {
            self.pushers_from = pushers.to_vec();
        }
        self.pushers_to = pushers.to_vec();
        Ok(())
    }

    /// Move water by the change in the bodies' depth at fraction `t` of
    /// the step (see the module docs).
    fn push(&mut self, t: f32) {
        let bodies: Vec<Pusher> = self
            .pushers_to
            .iter()
            .enumerate()
            .map(|(k, to)| self.pushers_from.get(k).map_or(*to, |from| from.lerp(to, t)))
            .collect();
        // The union of the old footprint (where water is displaced now) and
        // the new one, one column wider for the ring.
        let mut rect = [f32::INFINITY, f32::NEG_INFINITY, f32::INFINITY, f32::NEG_INFINITY];
        let mut grow = |r: [f32; 4]| {
            rect = [rect[0].min(r[0]), rect[1].max(r[1]), rect[2].min(r[2]), rect[3].max(r[3])];
        };
        for b in &bodies {
            if b.bottom() < 0.0 {
                grow(b.footprint());
            }
        }
        if let Some(r) = self.displaced_rect {
            grow(r);
        }
        let h = self.options.spacing;
        let Some((i0, i1, j0, j1)) = self.index_box([
            rect[0] - 1.5 * h,
            rect[1] + 1.5 * h,
            rect[2] - 1.5 * h,
            rect[3] + 1.5 * h,
        ]) else {
            return;
        };
        let nx = self.nx;
        let [x0, z0] = self.options.origin;
        let mut removed = 0.0f64;
        let mut new_rect = None::<[f32; 4]>;
        for j in j0..=j1 {
            let z = z0 + j as f32 * h;
            for i in i0..=i1 {
                let x = x0 + i as f32 * h;
                let d: f32 = bodies.iter().map(|b| b.depth(x, z)).sum();
                let k = j * nx + i;
                self.scratch[k] = d;
                let delta = d - self.displaced[k];
                if delta != 0.0 {
                    let before = self.u[k];
                    self.u[k] -= delta;
                    // What the column actually lost, round-off included.
                    removed += f64::from(before) - f64::from(self.u[k]);
                }
                if d > 0.0 {
                    let r = new_rect.get_or_insert([x, x, z, z]);
                    *r = [r[0].min(x), r[1].max(x), r[2].min(z), r[3].max(z)];
                }
            }
        }
        // The ring: columns outside both footprints next to either.
        self.ring.clear();
        for j in j0..=j1 {
            for i in i0..=i1 {
                let k = j * nx + i;
                if self.scratch[k] > 0.0 || self.displaced[k] > 0.0 {
                    continue;
                }
                let near = (j.saturating_sub(1)..=(j + 1).min(self.nz - 1)).any(|jj| {
                    (i.saturating_sub(1)..=(i + 1).min(nx - 1)).any(|ii| {
                        let q = jj * nx + ii;
                        self.scratch[q] > 0.0 || self.displaced[q] > 0.0
                    })
                });
                if near {
                    self.ring.push(k);
                }
            }
        }
        if self.ring.is_empty() && removed != 0.0 {
            // The bodies cover the whole box: give the water back where it was.
            for j in j0..=j1 {
                for i in i0..=i1 {
                    self.ring.push(j * nx + i);
                }
            }
        }
        if !self.ring.is_empty() && removed != 0.0 {
            let share = (removed / self.ring.len() as f64) as f32;
            let mut added = 0.0f64;
            for &k in &self.ring {
                let before = self.u[k];
                self.u[k] += share;
                added += f64::from(self.u[k]) - f64::from(before);
            }
            // Round-off of the shares goes to the first ring column.
            let rest = (removed - added) as f32;
            self.u[self.ring[0]] += rest;
        }
        for j in j0..=j1 {
            let row = j * nx;
            self.displaced[row + i0..=row + i1].copy_from_slice(&self.scratch[row + i0..=row + i1]);
        }
        self.displaced_rect = new_rect;
    }

    /// Set every column: heights `u` (m) and velocities `v` (m/s),
    /// row-major (index `j·nx + i`).
    ///
    /// # Errors
    /// [`SimError::Count`] for a length other than `nx·nz`;
    /// [`SimError::NotFinite`] (`"heights"`, `"velocities"`) for a value
    /// that is not finite.
    pub fn set_state(&mut self, heights: &[f32], velocities: &[f32]) -> Result<(), SimError> {
        let n = self.nx * self.nz;
        for (field, a) in [("heights", heights), ("velocities", velocities)] {
            if a.len() != n {
                return Err(SimError::Count { field, expected: n, got: a.len() });
            }
            if let Some(index) = a.iter().position(|x| !x.is_finite()) {
                return Err(SimError::NotFinite { field, index, value: [a[index], 0.0, 0.0] });
            }
        }
        self.u.copy_from_slice(heights);
        self.v.copy_from_slice(velocities);
        self.momentum = None;
        self.momentum_fix = 0.0;
        Ok(())
    }

    /// The heights `u` (m), row-major (index `j·nx + i`).
    #[must_use]
    pub fn heights(&self) -> &[f32] {
        &self.u
    }

    /// The vertical velocities `v` (m/s), row-major.
    #[must_use]
    pub fn velocities(&self) -> &[f32] {
        &self.v
    }

    /// Seconds simulated.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The volume above the rest level, `Σ u·h²` (m³), summed in f64.
    #[must_use]
    pub fn volume(&self) -> f64 {
        let h = f64::from(self.options.spacing);
        self.u.iter().map(|&u| f64::from(u)).sum::<f64>() * h * h
    }

    /// The modified energy `h²/2 · (Σv² + uᵀKu − Δt·vᵀKu)` the scheme
    /// conserves with no damping (module docs), for the last substep length
    /// `Δt` (the stable step before any step), in m⁴/s² (per unit density).
    #[must_use]
    pub fn energy(&self) -> f64 {
        let (nx, nz) = (self.nx, self.nz);
        let h = f64::from(self.options.spacing);
        let c2 = f64::from(self.options.speed).powi(2) / (h * h);
        let dt = f64::from(self.last_substep);
        let periodic = self.options.boundary == Boundary::Periodic;
        let (mut kin, mut pot, mut cross) = (0.0f64, 0.0f64, 0.0f64);
        for j in 0..nz {
            let (ju, jd) = if periodic {
                ((j + nz - 1) % nz, (j + 1) % nz)
            } else {
                (j.saturating_sub(1), (j + 1).min(nz - 1))
            };
            for i in 0..nx {
                let (il, ir) = if periodic {
                    ((i + nx - 1) % nx, (i + 1) % nx)
                } else {
                    (i.saturating_sub(1), (i + 1).min(nx - 1))
                };
                let k = j * nx + i;
                let c = f64::from(self.u[k]);
                let lap = f64::from(self.u[j * nx + il])
                    + f64::from(self.u[j * nx + ir])
                    + f64::from(self.u[ju * nx + i])
                    + f64::from(self.u[jd * nx + i])
                    - 4.0 * c;
                let v = f64::from(self.v[k]);
                kin += v * v;
                // uᵀKu = −c² Σ u·∇²u; vᵀKu = −c² Σ v·∇²u.
                pot -= c * lap;
                cross -= v * lap;
            }
        }
        0.5 * h * h * (kin + c2 * pot - dt * c2 * cross)
    }

    /// The height and its central-difference slopes `(u, ∂u/∂x, ∂u/∂z)` at
    /// node `(i, j)`.
    fn node(&self, i: usize, j: usize) -> (f32, f32, f32) {
        let (nx, nz) = (self.nx, self.nz);
        let periodic = self.options.boundary == Boundary::Periodic;
        let (il, ir, ju, jd) = if periodic {
            ((i + nx - 1) % nx, (i + 1) % nx, (j + nz - 1) % nz, (j + 1) % nz)
        } else {
            (i.saturating_sub(1), (i + 1).min(nx - 1), j.saturating_sub(1), (j + 1).min(nz - 1))
        };
        let inv = 0.5 / self.options.spacing;
        let row = j * nx;
        (
            self.u[row + i],
            (self.u[row + ir] - self.u[row + il]) * inv,
            (self.u[jd * nx + i] - self.u[ju * nx + i]) * inv,
        )
    }

    /// The cell and fraction of a coordinate along one axis.
    fn locate(s: f32, origin: f32, h: f32, n: usize) -> (usize, f32) {
        let t = ((s - origin) / h).clamp(0.0, (n - 1) as f32);
        let i = (t as usize).min(n - 2);
        (i, t - i as f32)
    }

    /// The water at ground point `(x, z)` (clamped to the extent): bilinear
    /// height, bilinearly interpolated central-difference slopes.
    #[must_use]
    pub fn sample(&self, x: f32, z: f32) -> WaterSample {
        let h = self.options.spacing;
        let [x0, z0] = self.options.origin;
        let (i, fx) = Self::locate(x, x0, h, self.nx);
        let (j, fz) = Self::locate(z, z0, h, self.nz);
        let (y, sx, sz) = self.interpolate(i, fx, j, fz);
        let e = self.extent();
        WaterSample::height(x.clamp(e.x[0], e.x[1]), z.clamp(e.z[0], e.z[1]), y, sx, sz)
    }

    fn interpolate(&self, i: usize, fx: f32, j: usize, fz: f32) -> (f32, f32, f32) {
        let a = self.node(i, j);
        let b = self.node(i + 1, j);
        let c = self.node(i, j + 1);
        let d = self.node(i + 1, j + 1);
        let bl = |p: f32, q: f32, r: f32, s: f32| {
            (p + (q - p) * fx) * (1.0 - fz) + (r + (s - r) * fx) * fz
        };
        (bl(a.0, b.0, c.0, d.0), bl(a.1, b.1, c.1, d.1), bl(a.2, b.2, c.2, d.2))
    }
}

/// The kick of one row: `v ← f·v + k·∇²u` with the row's neighbours `up`
/// and `dn` (already chosen by the boundary rule); the interior runs over
/// zipped slices (no bounds checks), the two end columns outside it.
fn kick_row(v: &mut [f32], row: &[f32], up: &[f32], dn: &[f32], kfa: [f32; 3], periodic: bool) {
    let [k, f, add] = kfa;
    let n = row.len();
    let lap_end = |i: usize, l: usize, r: usize| row[l] + row[r] + up[i] + dn[i] - 4.0 * row[i];
    let (l0, rn) = if periodic { (n - 1, 0) } else { (0, n - 1) };
    let first = lap_end(0, l0, 1);
    let last = lap_end(n - 1, n - 2, rn);
    v[0] = f * v[0] + k * first + add;
    v[n - 1] = f * v[n - 1] + k * last + add;
    if n > 2 {
        for (((((vv, &w), &c), &e), &a), &b) in v[1..n - 1]
            .iter_mut()
            .zip(&row[..n - 2])
            .zip(&row[1..n - 1])
            .zip(&row[2..])
            .zip(&up[1..n - 1])
            .zip(&dn[1..n - 1])
        {
            let lap = (w + e) + (a + b) - 4.0 * c;
            *vv = f * *vv + k * lap + add;
        }
    }
}

/// The drift of one row, `u ← u + Δt·v`, returning `Σv` (summed in eight
/// f32 lanes, then in f64).
fn drift_row(u: &mut [f32], v: &[f32], dt: f32) -> f64 {
    let mut lanes = [0.0f32; 8];
    let mut uc = u.chunks_exact_mut(8);
    let mut vc = v.chunks_exact(8);
    for (a, b) in (&mut uc).zip(&mut vc) {
        for ((x, &y), l) in a.iter_mut().zip(b).zip(lanes.iter_mut()) {
            *x += dt * y;
            *l += y;
        }
    }
    let mut total: f64 = lanes.iter().map(|&l| f64::from(l)).sum();
    for (x, &y) in uc.into_remainder().iter_mut().zip(vc.remainder()) {
        *x += dt * y;
        total += f64::from(y);
    }
    total
}

impl Surface for WaveGrid {
    fn domain(&self) -> SurfaceDomain {
        SurfaceDomain::UNIT
    }

    fn partials(&self, u: f64, v: f64) -> Partials {
        let e = self.extent();
        let (x, z) = e.world(u, v);
        let s = self.sample(x, z);
        Partials {
            point: s.position.as_dvec3(),
            du: (s.d_z * e.depth()).as_dvec3(),
            dv: (s.d_x * e.width()).as_dvec3(),
        }
    }

    fn point(&self, u: f64, v: f64) -> DVec3 {
        let e = self.extent();
        let (x, z) = e.world(u, v);
        self.sample(x, z).position.as_dvec3()
    }

    fn normal(&self, u: f64, v: f64) -> DVec3 {
        let e = self.extent();
        let (x, z) = e.world(u, v);
        self.sample(x, z).normal().as_dvec3()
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
        let e = self.extent();
        let h = self.options.spacing;
        let [x0, z0] = self.options.origin;
        for &u in us {
            let (_, z) = e.world(u, 0.0);
            let (j, fz) = Self::locate(z, z0, h, self.nz);
            for &v in vs {
                let (x, _) = e.world(0.0, v);
                let (i, fx) = Self::locate(x, x0, h, self.nx);
                let (y, sx, sz) = self.interpolate(i, fx, j, fz);
                let n = Vec3::new(-sx, 1.0, -sz).normalize_or(Vec3::Y);
                points.push(DVec3::new(f64::from(x), f64::from(y), f64::from(z)));
                normals.push(n.as_dvec3());
            }
        }
    }
}

#[cfg(test)]
#[path = "wave_grid_tests.rs"]
mod tests;
