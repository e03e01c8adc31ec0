//! Chapter 21's 2-D pinned rods in maximal coordinates.
//!
//! Chapter 21, "Modeling Techniques" (its Figure 21.9), joins two bones by a
//! pin: each bone has a linear and an angular velocity, a mass and a moment
//! of inertia, the pin's velocity must be the same for both bones, and
//! energy, linear and angular momentum are conserved. The chapter solves
//! for the velocities and warns that numerical error then lets the bones
//! drift apart. [`PinnedRods`] generalises the velocity solve to any number
//! of bodies and pins (a dense effective-mass system `K λ = −J v`,
//! `K = J M⁻¹ Jᵀ`), and offers two integrators ([`Projection`]): the
//! chapter's naive one, whose pins drift apart, and RATTLE (Andersen 1983,
//! "Rattle: a velocity version of the Shake algorithm"; SHAKE: Ryckaert,
//! Ciccotti and Berendsen 1977; Hairer–Lubich–Wanner, "Geometric Numerical
//! Integration", VII.1), which keeps them together.
//!
//! ## Line of action of the pin impulses
//!
//! The impulse of a pin between two bodies acts on both at the midpoint of
//! the two bodies' pin points, equal and opposite, so it changes neither
//! the linear momentum nor the angular momentum about any point — also when
//! the pin has drifted open. The velocity solve makes the two bodies'
//! velocities at that midpoint equal; when the pin is closed (RATTLE) the
//! midpoint is the pin point and this is the chapter's condition exactly.
//! A pin to the world (`b == None`) acts at the body's pin point and is an
//! external impulse.

use crate::error::SimError;
use crate::limits::Limits;
use crate::validate;
use glam::DVec2;

/// The most pins of one [`PinnedRods`]: the velocity solve assembles and
/// factors a dense `2P × 2P` matrix (`P = 512`: 8 MiB, `~3·10⁸` flops).
pub const MAX_PINS: usize = 512;

/// Relative slack of the "pin inside the body" check.
const EXTENT_SLACK: f64 = 1e-9;

/// One rigid body in the plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body2 {
    /// Mass, kg.
    pub mass: f64,
    /// Moment of inertia about the centre, kg·m².
    pub inertia: f64,
    /// Radius of the body about its centre, m: pins must lie within it.
    pub extent: f64,
    /// Centre (of mass), m.
    pub position: DVec2,
    /// Orientation, radians (counter-clockwise).
    pub angle: f64,
    /// Velocity of the centre, m/s.
    pub velocity: DVec2,
    /// Angular velocity, rad/s (counter-clockwise).
    pub angular_velocity: f64,
}

/// `ω × r` in the plane for unit `ω`: `(−r.y, r.x)`.
fn perp(r: DVec2) -> DVec2 {
    DVec2::new(-r.y, r.x)
}

fn field(field: String, expected: &'static str, value: String) -> SimError {
    SimError::Field { field, expected, value }
}

impl Body2 {
    /// A thin uniform rod of `mass` (kg) and `length` (m) along its local
    /// `+x`, centred at `center`, turned by `angle`: `I = m l²/12`,
    /// `extent = l/2`, at rest.
    ///
    /// # Errors
    /// [`SimError::Parameter`] for a mass or length that is not positive and
    /// finite, or a centre or angle that is not finite.
    pub fn rod(mass: f64, length: f64, center: DVec2, angle: f64) -> Result<Self, SimError> {
        let m = validate::positive("mass", mass)?;
        let l = validate::positive("length", length)?;
        if !center.is_finite() {
            return validate::vector("center", "finite", &center.to_array());
        }
        let angle = validate::finite("angle", angle)?;
        Ok(Self {
            mass: m,
            inertia: m * l * l / 12.0,
            extent: 0.5 * l,
            position: center,
            angle,
            velocity: DVec2::ZERO,
            angular_velocity: 0.0,
        })
    }

    /// The world offset of a local point from the centre.
    #[must_use]
    pub fn arm(&self, local: DVec2) -> DVec2 {
        DVec2::from_angle(self.angle).rotate(local)
    }

    /// The world point of a local point.
    #[must_use]
    pub fn point(&self, local: DVec2) -> DVec2 {
        self.position + self.arm(local)
    }

    /// The world velocity of a local point, `v + ω × r`.
    #[must_use]
    pub fn point_velocity(&self, local: DVec2) -> DVec2 {
        self.velocity + perp(self.arm(local)) * self.angular_velocity
    }

    /// The velocity of the body's material point at the world point `p`.
    fn velocity_at(&self, p: DVec2) -> DVec2 {
        self.velocity + perp(p - self.position) * self.angular_velocity
    }

    fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * self.velocity.length_squared()
            + 0.5 * self.inertia * self.angular_velocity * self.angular_velocity
    }
}

/// A pin joining body `a`'s local point `local_a` to body `b`'s local point
/// `local_b`, or, with `b == None`, to the fixed world point `local_b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pin2 {
    /// The first body.
    pub a: usize,
    /// The pin point in `a`'s frame, m.
    pub local_a: DVec2,
    /// The second body, or `None` for a pivot fixed in the world.
    pub b: Option<usize>,
    /// The pin point in `b`'s frame, or the world pivot when `b` is `None`, m.
    pub local_b: DVec2,
}

/// How [`PinnedRods::step`] keeps the pins together.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// The chapter's naive method: `v += g dt`, the velocity solve, then
    /// `x += v dt`, `θ += ω dt`. Nothing pulls drifted pins back: the gap
    /// grows.
    None,
    /// RATTLE: position corrections (SHAKE) along the constraint Jacobian of
    /// the configuration at the start of the step until every pin's gap is
    /// below `tolerance` (m), then the velocity projection. A step that does
    /// not converge within `max_iterations` fails with an error and leaves
    /// the state unchanged.
    Rattle {
        /// The largest pin gap accepted, m (finite, positive).
        tolerance: f64,
        /// The most correction iterations per step (1 ..= 1024).
        max_iterations: usize,
    },
}

/// Gravity and integrator of a [`PinnedRods`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinnedOptions {
    /// Uniform gravity, m/s².
    pub gravity: DVec2,
    /// The integrator.
    pub projection: Projection,
}

impl PinnedOptions {
    /// Gravity `(0, −9.81)` m/s² and RATTLE to `1e-12` m in at most 50
    /// iterations.
    pub const DEFAULT: Self = Self {
        gravity: DVec2::new(0.0, -9.81),
        projection: Projection::Rattle { tolerance: 1e-12, max_iterations: 50 },
    };
}

impl Default for PinnedOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What one [`PinnedRods::step`] measured, after the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinnedReport {
    /// The largest pin gap, m.
    pub separation: f64,
    /// The largest difference of the two bodies' velocities at their pin
    /// points, m/s.
    pub velocity_mismatch: f64,
    /// RATTLE's position-correction iterations (0 for [`Projection::None`]).
    pub iterations: usize,
    /// Total energy (kinetic + potential), J.
    pub energy: f64,
}

/// Bodies in the plane joined by pins, in maximal coordinates.
#[derive(Debug, Clone)]
pub struct PinnedRods {
    bodies: Vec<Body2>,
    pins: Vec<Pin2>,
    options: PinnedOptions,
}

/// One body's share of one pin's Jacobian: `sign · [1, perp(r)]`.
#[derive(Debug, Clone, Copy)]
struct Entry {
    pin: usize,
    sign: f64,
    u: DVec2,
}

/// A dense LU factorisation with complete pivoting (Golub & Van Loan,
/// "Matrix Computations", 3.4.9); pivots below a relative threshold end the
/// elimination, and the unknowns left (redundant pins) get zero.
struct Lu {
    n: usize,
    a: Vec<f64>,
    rows: Vec<usize>,
    cols: Vec<usize>,
    rank: usize,
}

impl Lu {
    fn new(n: usize, mut a: Vec<f64>) -> Self {
        let mut rows: Vec<usize> = (0..n).collect();
        let mut cols: Vec<usize> = (0..n).collect();
        let scale = (0..n).fold(0.0_f64, |m, i| m.max(a[i * n + i].abs()));
        let threshold = 1e-13 * scale;
        let mut rank = 0;
        for k in 0..n {
            let (mut pi, mut pj, mut best) = (k, k, -1.0);
            for i in k..n {
                for j in k..n {
                    let v = a[rows[i] * n + cols[j]].abs();
                    if v > best {
                        (pi, pj, best) = (i, j, v);
                    }
                }
            }
            if !(best > threshold) {
                break;
            }
            rows.swap(k, pi);
            cols.swap(k, pj);
            rank = k + 1;
            let rk = rows[k];
            let pivot = a[rk * n + cols[k]];
            for &ri in &rows[k + 1..] {
                let f = a[ri * n + cols[k]] / pivot;
                a[ri * n + cols[k]] = f;
                if f != 0.0 {
                    for &cj in &cols[k + 1..] {
                        a[ri * n + cj] -= f * a[rk * n + cj];
                    }
                }
            }
        }
        Self { n, a, rows, cols, rank }
    }

    fn solve(&self, b: &[f64]) -> Vec<f64> {
        let (n, r) = (self.n, self.rank);
        let mut y: Vec<f64> = self.rows.iter().map(|&ri| b[ri]).collect();
        for k in 0..r {
            for i in (k + 1)..n {
                y[i] -= self.a[self.rows[i] * n + self.cols[k]] * y[k];
            }
        }
        let mut z = vec![0.0; n];
        for k in (0..r).rev() {
            let rk = self.rows[k];
            let mut s = y[k];
            for j in (k + 1)..r {
                s -= self.a[rk * n + self.cols[j]] * z[j];
            }
            z[k] = s / self.a[rk * n + self.cols[k]];
        }
        let mut x = vec![0.0; n];
        for k in 0..n {
            x[self.cols[k]] = z[k];
        }
        x
    }
}

impl PinnedRods {
    /// Checked bodies and pins.
    ///
    /// # Errors
    /// [`SimError::Limit`] for more bodies than `max_particles` or more pins
    /// than `max_constraints` of [`Limits::current`]; [`SimError::Parameter`]
    /// for more than [`MAX_PINS`] pins, non-finite gravity, or a RATTLE
    /// tolerance / iteration count out of range; [`SimError::Field`] naming
    /// `"bodies[i].mass"`, `".inertia"`, `".extent"` (not positive and
    /// finite), `".position"`, `".angle"`, `".velocity"`,
    /// `".angular_velocity"` (not finite), `"pins[i].b"` (the same body as
    /// `a`), `"pins[i].local_a"` / `"pins[i].local_b"` (outside the body's
    /// extent, or not finite); [`SimError::IndexOutOfRange`] for a pin's
    /// body index.
    pub fn new(
        bodies: Vec<Body2>,
        pins: Vec<Pin2>,
        options: PinnedOptions,
    ) -> Result<Self, SimError> {
        let limits = Limits::current();
        Limits::check("max_particles", "bodies", bodies.len() as u64, limits.max_particles as u64)?;
        Limits::check("max_constraints", "pins", pins.len() as u64, limits.max_constraints as u64)?;
        if pins.len() > MAX_PINS {
            return validate::count("pins", "at most 512 (the dense velocity solve)", pins.len());
        }
        if !options.gravity.is_finite() {
            return validate::vector("gravity", "finite", &options.gravity.to_array());
        }
        if let Projection::Rattle { tolerance, max_iterations } = options.projection {
            validate::positive("tolerance", tolerance)?;
            validate::count_in("max_iterations", "in 1..=1024", max_iterations, 1..=1024)?;
        }
        for (i, b) in bodies.iter().enumerate() {
            Self::check_body(i, b)?;
        }
        let n = bodies.len();
        for (i, p) in pins.iter().enumerate() {
            let index = |name: &str, k: usize| -> Result<(), SimError> {
                if k < n {
                    Ok(())
                } else {
                    Err(SimError::IndexOutOfRange {
                        field: format!("pins[{i}].{name}"),
                        index: k,
                        count: n,
                        what: "bodies",
                    })
                }
            };
            index("a", p.a)?;
            let inside = |name: &str, local: DVec2, body: &Body2| -> Result<(), SimError> {
                if local.is_finite() && local.length() <= body.extent * (1.0 + EXTENT_SLACK) {
                    Ok(())
                } else {
                    Err(field(
                        format!("pins[{i}].{name}"),
                        "finite and within the body's extent",
                        format!("{local:?} (|local| = {}, extent {})", local.length(), body.extent),
                    ))
                }
            };
            inside("local_a", p.local_a, &bodies[p.a])?;
            match p.b {
                Some(b) => {
                    index("b", b)?;
                    if b == p.a {
                        return Err(field(
                            format!("pins[{i}].b"),
                            "a body other than a",
                            b.to_string(),
                        ));
                    }
                    inside("local_b", p.local_b, &bodies[b])?;
                }
                None => {
                    if !p.local_b.is_finite() {
                        return Err(field(
                            format!("pins[{i}].local_b"),
                            "a finite world point",
                            format!("{:?}", p.local_b),
                        ));
                    }
                }
            }
        }
        Ok(Self { bodies, pins, options })
    }

    fn check_body(i: usize, b: &Body2) -> Result<(), SimError> {
        for (name, v) in [("mass", b.mass), ("inertia", b.inertia), ("extent", b.extent)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(field(
                    format!("bodies[{i}].{name}"),
                    "positive and finite",
                    v.to_string(),
                ));
            }
        }
        for (name, v) in [("position", b.position), ("velocity", b.velocity)] {
            if !v.is_finite() {
                return Err(field(format!("bodies[{i}].{name}"), "finite", format!("{v:?}")));
            }
        }
        for (name, v) in [("angle", b.angle), ("angular_velocity", b.angular_velocity)] {
            if !v.is_finite() {
                return Err(field(format!("bodies[{i}].{name}"), "finite", v.to_string()));
            }
        }
        Ok(())
    }

    /// The bodies.
    #[must_use]
    pub fn bodies(&self) -> &[Body2] {
        &self.bodies
    }

    /// The pins.
    #[must_use]
    pub fn pins(&self) -> &[Pin2] {
        &self.pins
    }

    /// The options.
    #[must_use]
    pub fn options(&self) -> &PinnedOptions {
        &self.options
    }

    /// The two world pin points of pin `p` (the second is the pivot for a
    /// world pin).
    fn pin_points(bodies: &[Body2], p: &Pin2) -> (DVec2, DVec2) {
        let pa = bodies[p.a].point(p.local_a);
        let pb = match p.b {
            Some(b) => bodies[b].point(p.local_b),
            None => p.local_b,
        };
        (pa, pb)
    }

    /// Each body's Jacobian entries at the configuration of `bodies`: the
    /// lever arms run to the midpoint of a pin's two points (to the body's
    /// own pin point for a world pin).
    fn jacobian(&self, bodies: &[Body2]) -> Vec<Vec<Entry>> {
        let mut per_body = vec![Vec::new(); bodies.len()];
        for (k, p) in self.pins.iter().enumerate() {
            let (pa, pb) = Self::pin_points(bodies, p);
            match p.b {
                Some(b) => {
                    let m = 0.5 * (pa + pb);
                    per_body[p.a].push(Entry {
                        pin: k,
                        sign: 1.0,
                        u: perp(m - bodies[p.a].position),
                    });
                    per_body[b].push(Entry { pin: k, sign: -1.0, u: perp(m - bodies[b].position) });
                }
                None => {
                    per_body[p.a].push(Entry {
                        pin: k,
                        sign: 1.0,
                        u: perp(pa - bodies[p.a].position),
                    });
                }
            }
        }
        per_body
    }

    /// `K = J M⁻¹ Jᵀ`, dense, row-major, `2P × 2P`.
    fn effective_mass(&self, bodies: &[Body2], jac: &[Vec<Entry>]) -> Lu {
        let n = 2 * self.pins.len();
        let mut k = vec![0.0; n * n];
        for (body, entries) in bodies.iter().zip(jac) {
            let (im, ii) = (1.0 / body.mass, 1.0 / body.inertia);
            for ep in entries {
                for eq in entries {
                    let s = ep.sign * eq.sign;
                    for r in 0..2 {
                        for c in 0..2 {
                            let delta = if r == c { im } else { 0.0 };
                            k[(2 * ep.pin + r) * n + 2 * eq.pin + c] +=
                                s * (delta + ii * ep.u[r] * eq.u[c]);
                        }
                    }
                }
            }
        }
        Lu::new(n, k)
    }

    /// `J v`: per pin, the first body's velocity minus the second's at the
    /// Jacobian's points.
    fn jv(&self, bodies: &[Body2], jac: &[Vec<Entry>]) -> Vec<f64> {
        let mut out = vec![0.0; 2 * self.pins.len()];
        for (body, entries) in bodies.iter().zip(jac) {
            for e in entries {
                let v = (body.velocity + e.u * body.angular_velocity) * e.sign;
                out[2 * e.pin] += v.x;
                out[2 * e.pin + 1] += v.y;
            }
        }
        out
    }

    /// Per body, `M⁻¹ Jᵀ λ` as (Δv, Δω).
    fn apply(bodies: &[Body2], jac: &[Vec<Entry>], lambda: &[f64]) -> Vec<(DVec2, f64)> {
        bodies
            .iter()
            .zip(jac)
            .map(|(body, entries)| {
                let (mut dp, mut dl) = (DVec2::ZERO, 0.0);
                for e in entries {
                    let l = DVec2::new(lambda[2 * e.pin], lambda[2 * e.pin + 1]) * e.sign;
                    dp += l;
                    dl += e.u.dot(l);
                }
                (dp / body.mass, dl / body.inertia)
            })
            .collect()
    }

    /// The velocity solve on `bodies` (which may be a trial state).
    fn project_velocities(&self, bodies: &mut [Body2]) {
        if self.pins.is_empty() {
            return;
        }
        let jac = self.jacobian(bodies);
        let lu = self.effective_mass(bodies, &jac);
        let rhs: Vec<f64> = self.jv(bodies, &jac).iter().map(|v| -v).collect();
        let lambda = lu.solve(&rhs);
        let deltas = Self::apply(bodies, &jac, &lambda);
        for (body, (dv, dw)) in bodies.iter_mut().zip(deltas) {
            body.velocity += dv;
            body.angular_velocity += dw;
        }
    }

    /// The chapter's velocity solve for every pin at once: the pin impulses
    /// `λ` (two per pin) with `K λ = −J v`, `K = J M⁻¹ Jᵀ`, then
    /// `v += M⁻¹ Jᵀ λ`, so that both bodies' velocities at each pin (at the
    /// midpoint of a drifted pin) are equal and world-pinned points are at
    /// rest. Internal impulses are equal, opposite and collinear, so linear
    /// and angular momentum are unchanged for pins between bodies.
    /// Redundant pins (a singular `K`) get the impulses of an independent
    /// subset.
    pub fn solve_velocities(&mut self) {
        let mut bodies = self.bodies.clone();
        self.project_velocities(&mut bodies);
        if bodies.iter().enumerate().all(|(i, b)| Self::check_body(i, b).is_ok()) {
            self.bodies = bodies;
        }
    }

    fn gaps(&self, bodies: &[Body2]) -> Vec<DVec2> {
        self.pins
            .iter()
            .map(|p| {
                let (pa, pb) = Self::pin_points(bodies, p);
                pa - pb
            })
            .collect()
    }

    /// One step of `dt` seconds with the integrator of
    /// [`PinnedOptions::projection`]; see [`Projection`].
    ///
    /// With RATTLE the step is: `v += g dt/2`; a trial drift `x += v dt`,
    /// `θ += ω dt`; then, while a pin's gap is above the tolerance, solve
    /// `K₀ δ = −C` with the effective mass `K₀` of the configuration at the
    /// start of the step and move the positions by `M⁻¹ J₀ᵀ δ` and the
    /// velocities by `M⁻¹ J₀ᵀ δ / dt` (the SHAKE impulse); then `v += g dt/2`
    /// and the velocity solve at the new configuration. The method is second order,
    /// symplectic and time-reversible, so its energy error stays bounded
    /// and scales as `dt²`.
    ///
    /// # Errors
    /// [`SimError::TimeStep`] for a bad `dt`; [`SimError::Field`] naming
    /// `"projection.max_iterations"` when RATTLE does not converge, or a
    /// body field that is not finite after the step (the state is then left
    /// unchanged), or out of range before it (public fields edited through
    /// [`PinnedRods::bodies_mut`]).
    pub fn step(&mut self, dt: f64) -> Result<PinnedReport, SimError> {
        let dt = super::check_step(dt)?;
        for (i, b) in self.bodies.iter().enumerate() {
            Self::check_body(i, b)?;
        }
        let g = self.options.gravity;
        let mut bodies = self.bodies.clone();
        // The naive method kicks by the whole step; RATTLE by half a step
        // before the drift and half after (Störmer–Verlet).
        let first_kick = match self.options.projection {
            Projection::None => dt,
            Projection::Rattle { .. } => 0.5 * dt,
        };
        for b in &mut bodies {
            b.velocity += g * first_kick;
        }
        let mut iterations = 0;
        match self.options.projection {
            Projection::None => {
                self.project_velocities(&mut bodies);
                drift(&mut bodies, dt);
            }
            Projection::Rattle { tolerance, max_iterations } => {
                let jac0 = self.jacobian(&self.bodies);
                let lu = (!self.pins.is_empty()).then(|| self.effective_mass(&self.bodies, &jac0));
                drift(&mut bodies, dt);
                if let Some(lu) = lu {
                    loop {
                        let gaps = self.gaps(&bodies);
                        let worst = gaps.iter().fold(0.0_f64, |m, g| m.max(g.length()));
                        if worst < tolerance {
                            break;
                        }
                        if iterations >= max_iterations || !worst.is_finite() {
                            return Err(field(
                                "projection.max_iterations".to_string(),
                                "enough iterations for RATTLE to converge",
                                format!(
                                    "{max_iterations} (largest pin gap {worst} m after {iterations})"
                                ),
                            ));
                        }
                        let rhs: Vec<f64> = gaps.iter().flat_map(|g| [-g.x, -g.y]).collect();
                        let delta = lu.solve(&rhs);
                        for (b, (dx, da)) in
                            bodies.iter_mut().zip(Self::apply(&self.bodies, &jac0, &delta))
                        {
                            b.position += dx;
                            b.angle += da;
                            b.velocity += dx / dt;
                            b.angular_velocity += da / dt;
                        }
                        iterations += 1;
                    }
                }
                for b in &mut bodies {
                    b.velocity += g * (0.5 * dt);
                }
                self.project_velocities(&mut bodies);
            }
        }
        for (i, b) in bodies.iter().enumerate() {
            Self::check_body(i, b)?;
        }
        self.bodies = bodies;
        Ok(PinnedReport {
            separation: self.pin_separation(),
            velocity_mismatch: self.pin_velocity_mismatch(),
            iterations,
            energy: self.energy(),
        })
    }

    /// Mutable access to the bodies (to set velocities); [`PinnedRods::step`]
    /// re-checks them.
    pub fn bodies_mut(&mut self) -> &mut [Body2] {
        &mut self.bodies
    }

    /// The largest pin gap, m (0 without pins).
    #[must_use]
    pub fn pin_separation(&self) -> f64 {
        self.gaps(&self.bodies).iter().fold(0.0, |m, g| m.max(g.length()))
    }

    /// The largest difference of the two bodies' velocities at their own
    /// pin points (the first body's pin point's velocity for a world pin),
    /// m/s.
    #[must_use]
    pub fn pin_velocity_mismatch(&self) -> f64 {
        self.pins.iter().fold(0.0, |m, p| {
            let va = self.bodies[p.a].point_velocity(p.local_a);
            let vb = p.b.map_or(DVec2::ZERO, |b| self.bodies[b].point_velocity(p.local_b));
            m.max((va - vb).length())
        })
    }

    /// The largest difference of the two bodies' velocities at the points
    /// where the velocity solve matches them (the midpoint of each pin's
    /// two points), m/s: zero to rounding after [`PinnedRods::solve_velocities`]
    /// even for drifted pins.
    #[must_use]
    pub fn pin_velocity_mismatch_at_midpoints(&self) -> f64 {
        self.pins.iter().fold(0.0, |m, p| {
            let (pa, pb) = Self::pin_points(&self.bodies, p);
            let d = match p.b {
                Some(b) => {
                    let mid = 0.5 * (pa + pb);
                    self.bodies[p.a].velocity_at(mid) - self.bodies[b].velocity_at(mid)
                }
                None => self.bodies[p.a].velocity_at(pa),
            };
            m.max(d.length())
        })
    }

    /// The centre of mass, m (the origin without bodies).
    #[must_use]
    pub fn center_of_mass(&self) -> DVec2 {
        let m: f64 = self.bodies.iter().map(|b| b.mass).sum();
        if m > 0.0 {
            self.bodies.iter().fold(DVec2::ZERO, |s, b| s + b.position * b.mass) / m
        } else {
            DVec2::ZERO
        }
    }

    /// Total linear momentum `Σ m v`, kg·m/s.
    #[must_use]
    pub fn linear_momentum(&self) -> DVec2 {
        self.bodies.iter().fold(DVec2::ZERO, |s, b| s + b.velocity * b.mass)
    }

    /// Total angular momentum about `about`, `Σ I ω + (x − about) × m v`,
    /// kg·m²/s.
    #[must_use]
    pub fn angular_momentum(&self, about: DVec2) -> f64 {
        self.bodies
            .iter()
            .map(|b| {
                b.inertia * b.angular_velocity + (b.position - about).perp_dot(b.velocity * b.mass)
            })
            .sum()
    }

    /// Kinetic plus potential energy under [`PinnedOptions::gravity`]
    /// (`−Σ m g·x`, zero at the origin), J.
    #[must_use]
    pub fn energy(&self) -> f64 {
        let g = self.options.gravity;
        self.bodies.iter().map(|b| b.kinetic_energy() - b.mass * g.dot(b.position)).sum()
    }
}

/// `x += v dt`, `θ += ω dt`.
fn drift(bodies: &mut [Body2], dt: f64) {
    for b in bodies {
        b.position += b.velocity * dt;
        b.angle += b.angular_velocity * dt;
    }
}

#[cfg(test)]
#[path = "pinned_tests.rs"]
mod tests;
