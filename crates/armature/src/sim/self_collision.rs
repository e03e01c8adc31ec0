//! Particle–particle self-collision of cloth, rope and hair: a spatial hash
//! finds the pairs of particles closer than the thickness, and each pair is
//! pushed apart along the line joining it, shared by inverse mass: the
//! distance constraint of Müller et al. 2007 "Position Based Dynamics" as
//! an inequality, `|x_i − x_j| ≥ thickness`. Cells are hashed with the
//! function of Teschner et al. 2003 "Optimized Spatial Hashing for
//! Collision Detection of Deformable Objects", into one flat table filled by
//! a counting sort.
//!
//! ## The hash
//!
//! The grid's cells are cubes of side `thickness`, so two particles closer
//! than it lie in the same or adjacent cells: each particle looks at the 27
//! cells around its own. Cells are hashed into a table of at least twice as
//! many slots as particles; [`SelfCollision::resolve`] rebuilds the table
//! from the positions it is given (once per substep) into arrays it keeps,
//! so after the first call it does not allocate. A slot shared by several
//! cells only costs distance tests; the same particle is never visited twice
//! for one query (a mark per particle says which query last listed it).
//!
//! ## Exclusions
//!
//! Pairs whose rest distance (in the positions given to
//! [`SelfCollision::new`]) is below the thickness never collide: they are
//! neighbours that the cloth's own constraints keep at their spacing, and
//! pushing them to the thickness would fight those constraints.
//!
//! ## What particle–particle collision misses
//!
//! Only particles are tested against particles, at the end of the substep.
//! A thin sheet is a surface between its particles, and nothing here sees
//! that surface: a particle can pass through a triangle between three
//! others (point–triangle), and two edges can pass through each other
//! (edge–edge), whenever the particles' spacing exceeds the thickness; and
//! two particles that move past each other by more than the thickness in one
//! substep are not seen (there is no sweep). Keeping the thickness above the
//! spacing and the substep short makes both rare; neither is prevented.
//! Pairs close at rest never collide, even when the cloth folds them far
//! apart and back.
//!
//! ```
//! use armature::sim::self_collision::SelfCollision;
//! use glam::Vec3;
//! let rest = [Vec3::ZERO, Vec3::X];
//! let mut hash = SelfCollision::new(&rest, 0.1)?;
//! let mut x = [Vec3::new(0.5, 0.0, 0.0), Vec3::new(0.54, 0.0, 0.0)];
//! assert_eq!(hash.resolve(&mut x, &[1.0, 1.0]), 1);
//! assert!(((x[1] - x[0]).length() - 0.1).abs() < 1e-6);
//! assert!((x[0].x + x[1].x - 1.04).abs() < 1e-6); // equal masses: the middle stays
//! # Ok::<(), armature::ParameterError>(())
//! ```

use crate::error::ParameterError;
use crate::validate;
use glam::{IVec3, Vec3};

#[cfg(test)]
mod tests;

/// The relative shortfall below the thickness that [`SelfCollision::resolve`]
/// leaves alone.
pub const RESOLVED: f32 = 1e-6;

/// Particle–particle collision by a spatial hash; see the [module docs](self).
#[derive(Debug, Clone)]
pub struct SelfCollision {
    thickness: f32,
    inv_cell: f32,
    rest: Vec<Vec3>,
    /// `start[k] .. start[k + 1]` index `entries` for table slot `k`.
    start: Vec<u32>,
    /// Particle indices, grouped by slot.
    entries: Vec<u32>,
    /// The slot of each particle.
    slot: Vec<u32>,
    /// For each particle, the last query that listed it (no particle twice
    /// in one query, though several of the 27 cells share a slot).
    mark: Vec<u32>,
    /// The candidates of the current query.
    near: Vec<u32>,
}

impl SelfCollision {
    /// A hash for particles whose rest positions are `rest_positions`
    /// (one per particle, in the solver's order) colliding at `thickness`
    /// (the smallest distance two particles may keep, length units).
    ///
    /// # Errors
    /// [`ParameterError::Scalar`] naming `thickness` (not positive or not
    /// finite), [`ParameterError::Vector`] naming `rest_positions` for a
    /// non-finite position, [`ParameterError::Count`] naming
    /// `rest_positions` for more than `u32::MAX / 2` particles.
    pub fn new(rest_positions: &[Vec3], thickness: f32) -> Result<Self, ParameterError> {
        validate::positive("thickness", f64::from(thickness))?;
        let inv_cell = 1.0 / thickness;
        if !inv_cell.is_finite() {
            return validate::scalar(
                "thickness",
                "at least the reciprocal of f32::MAX",
                f64::from(thickness),
            );
        }
        if rest_positions.len() > (u32::MAX / 2) as usize {
            return validate::count(
                "rest_positions",
                "at most 2147483647 particles",
                rest_positions.len(),
            );
        }
        if let Some(p) = rest_positions.iter().find(|p| !p.is_finite()) {
            return validate::vector("rest_positions", "finite", &p.as_dvec3().to_array());
        }
        Ok(Self {
            thickness,
            inv_cell,
            rest: rest_positions.to_vec(),
            start: Vec::new(),
            entries: Vec::new(),
            slot: Vec::new(),
            mark: Vec::new(),
            near: Vec::new(),
        })
    }

    /// The collision distance.
    #[must_use]
    pub fn thickness(&self) -> f32 {
        self.thickness
    }

    /// The number of particles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.rest.len()
    }

    /// Whether there are no particles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.rest.is_empty()
    }

    /// Whether the pair `(i, j)` never collides: the same particle, or
    /// closer than the thickness at rest (or an index out of range).
    #[must_use]
    pub fn is_excluded(&self, i: usize, j: usize) -> bool {
        match (self.rest.get(i), self.rest.get(j)) {
            (Some(a), Some(b)) => {
                i == j || a.distance_squared(*b) < self.thickness * self.thickness
            }
            _ => true,
        }
    }

    /// Push apart every pair closer than the thickness (by more than a
    /// relative [`RESOLVED`], so that a pair parted to the thickness stays
    /// done despite rounding) to exactly the thickness, once each, in
    /// place (Gauss–Seidel: a later pair sees the earlier corrections).
    /// Particle `i` moves by `w_i / (w_i + w_j)` of the overlap along the
    /// join, `w` the inverse masses, so the pair's momentum is kept and a
    /// pinned particle (`w = 0`; negative or NaN reads as 0) does not move;
    /// two pinned particles are left alone. Coincident particles part along
    /// their rest join. Returns the number of pairs corrected. `x` and
    /// `inv_mass` are read up to the shortest of them and the rest
    /// positions; non-finite positions are skipped.
    pub fn resolve(&mut self, x: &mut [Vec3], inv_mass: &[f32]) -> usize {
        let n = x.len().min(inv_mass.len()).min(self.rest.len());
        self.build(&x[..n]);
        let h = self.thickness;
        // Pairs that rounding left a hair short of the thickness are done.
        let limit2 = (h * (1.0 - RESOLVED)).powi(2);
        let mut corrected = 0;
        for i in 0..n {
            self.gather(i, x[i]);
            for t in 0..self.near.len() {
                let j = self.near[t] as usize;
                if self.is_excluded(i, j) {
                    continue;
                }
                let delta = x[i] - x[j];
                let d2 = delta.length_squared();
                if !(d2 < limit2) {
                    continue;
                }
                let wi = inv_mass[i].max(0.0);
                let wj = inv_mass[j].max(0.0);
                let w = wi + wj;
                if !(w > 0.0) {
                    continue;
                }
                let d = d2.sqrt();
                let dir = if d > 0.0 {
                    delta / d
                } else {
                    (self.rest[i] - self.rest[j]).try_normalize().unwrap_or(Vec3::X)
                };
                let push = dir * (h - d);
                x[i] += push * (wi / w);
                x[j] -= push * (wj / w);
                corrected += 1;
            }
        }
        corrected
    }

    /// Every pair `[i, j]`, `i < j`, of particles closer than the
    /// thickness that is not excluded, into `out` (cleared first; sorted).
    /// The same search [`SelfCollision::resolve`] runs, without moving
    /// anything.
    pub fn find_pairs(&mut self, x: &[Vec3], out: &mut Vec<[u32; 2]>) {
        out.clear();
        let n = x.len().min(self.rest.len());
        self.build(&x[..n]);
        let h2 = self.thickness * self.thickness;
        for i in 0..n {
            self.gather(i, x[i]);
            for t in 0..self.near.len() {
                let j = self.near[t] as usize;
                if !self.is_excluded(i, j) && x[i].distance_squared(x[j]) < h2 {
                    out.push([i as u32, j as u32]);
                }
            }
        }
        out.sort_unstable();
    }

    /// The grid cell of `p` (saturating for far or non-finite points).
    fn cell(&self, p: Vec3) -> IVec3 {
        let c = (p * self.inv_cell).floor();
        IVec3::new(c.x as i32, c.y as i32, c.z as i32)
    }

    /// The table slot of a cell (Teschner et al. 2003's primes).
    fn hash(&self, c: IVec3) -> u32 {
        let h = (c.x.wrapping_mul(73_856_093))
            ^ (c.y.wrapping_mul(19_349_663))
            ^ (c.z.wrapping_mul(83_492_791));
        // The table length is a power of two.
        (h as u32) & (self.start.len() as u32 - 2)
    }

    /// The particles `j > i` listed in the 27 cells around `p`'s, each once,
    /// into `self.near`.
    fn gather(&mut self, i: usize, p: Vec3) {
        self.near.clear();
        let c = self.cell(p);
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let k = self.hash(IVec3::new(
                        c.x.saturating_add(dx),
                        c.y.saturating_add(dy),
                        c.z.saturating_add(dz),
                    )) as usize;
                    let (a, b) = (self.start[k] as usize, self.start[k + 1] as usize);
                    for &j in &self.entries[a..b] {
                        if j as usize > i && self.mark[j as usize] != i as u32 {
                            self.mark[j as usize] = i as u32;
                            self.near.push(j);
                        }
                    }
                }
            }
        }
    }

    /// Fill the table from `x` (counting sort by slot), reusing the arrays.
    fn build(&mut self, x: &[Vec3]) {
        let n = x.len();
        let size = (2 * n).max(2).next_power_of_two();
        self.start.clear();
        self.start.resize(size + 1, 0);
        self.slot.clear();
        for p in x {
            let k = self.hash(self.cell(*p));
            self.slot.push(k);
            self.start[k as usize] += 1;
        }
        // Inclusive prefix sums: `start[k]` is the end of slot k's range
        // (and `start[size]` is n).
        for k in 1..=size {
            self.start[k] += self.start[k - 1];
        }
        // Filling each range from its end leaves `start[k]` at its beginning.
        self.entries.clear();
        self.entries.resize(n, 0);
        self.mark.clear();
        self.mark.resize(n, u32::MAX);
        for (i, &k) in self.slot.iter().enumerate() {
            let k = k as usize;
            self.start[k] -= 1;
            self.entries[self.start[k] as usize] = i as u32;
        }
    }
}
