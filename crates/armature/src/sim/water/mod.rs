//! Water: Chapter 21's four levels ("Modeling Techniques" of the
//! game-mathematics book) and the three that go past it.
//!
//! The chapter models water as
//!
//! 1. a surface of **coupled oscillators** — columns pulled by their
//!    neighbours (gravity, pressure, surface tension as one wave speed):
//!    [`WaveGrid`], the height-field wave equation (Müller, "Fast Water
//!    Simulation for Games Using Height Fields", GDC 2008), with reflecting,
//!    absorbing and periodic edges, pokes, rain and bodies that push water;
//! 2. every vertex an independent **simple harmonic oscillator** with one
//!    frequency and an amplitude and phase from a function or a texture map:
//!    [`Harmonic`];
//! 3. **waves modelled directly**: parallel wave trains and circular waves
//!    from point sources, with strengths that change over time and splashes
//!    a game spawns: [`WaveTrains`];
//!
//! and notes that all of these lack crests and breakers. Past the chapter:
//!
//! 4. **Gerstner** (trochoidal) waves, whose horizontal displacement sharpens
//!    the crests: [`Gerstner`] (Tessendorf, "Simulating Ocean Water", 2001;
//!    Finch, GPU Gems 1, ch. 1);
//! 5. the **FFT ocean** of Tessendorf 2001: a Phillips (or JONSWAP) spectrum
//!    advanced by the dispersion relation and brought back by inverse FFTs:
//!    [`Ocean`];
//! 6. **shallow water** that slows, steepens and breaks on a beach: a
//!    well-balanced finite-volume solver of the shallow-water equations with
//!    wet and dry cells: [`ShallowWater`].
//!
//! ## One vocabulary
//!
//! Every model is a [`Surface`] over its rectangle of the ground plane, so
//! the tessellator, levels of detail, exporters and the studio take water
//! unchanged:
//!
//! * the analytic models ([`Harmonic`], [`WaveTrains`], [`Gerstner`]) are
//!   [`WaterField`]s, functions of place *and time*; [`WaterField::at`] fixes
//!   the time and gives the surface;
//! * the stepped models ([`WaveGrid`], [`ShallowWater`]) and the ocean
//!   ([`Ocean::set_time`]) hold a state and are surfaces of that state.
//!
//! The surface parameters follow the height map's tiles
//! ([`Tile`](crate::surface::Tile)): `(u, v) ∈ [0, 1]²`, `u` along z and `v`
//! along x, so `∂S/∂u × ∂S/∂v` points up (+y). [`WaterMesh`] writes any of
//! them into a [`Mesh`] of fixed topology, frame after frame, for baking
//! through [`MorphAnimation`](crate::io::MorphAnimation).
//!
//! Everything is `f32` (glam's [`Vec3`]), as the rest of [`crate::sim`], except
//! the shallow-water state, which is `f64`: its oracles (a lake at rest
//! stays at rest to 1e-10, volume to round-off) need it.
//!
//! ```
//! use armature::sim::water::{ParallelWave, WaterField, WaterMesh, WaveTrains, Extent};
//! let extent = Extent::new([-10.0, 10.0], [-10.0, 10.0])?;
//! let mut sea = WaveTrains::new(extent);
//! sea.add_parallel(ParallelWave::deep_water([1.0, 0.0], 4.0, 0.2)?)?;
//! let mut mesh = WaterMesh::new(33, 33)?;
//! mesh.update(&sea.at(1.5));
//! assert!(mesh.mesh().positions.iter().all(|p| p.y.abs() <= 0.2 + 1e-6));
//! # Ok::<(), armature::SimError>(())
//! ```

use crate::error::{ParameterError, SimError};
use crate::mesh::{Mesh, Topology};
use crate::surface::{Partials, Surface, SurfaceDomain};
use glam::{DVec3, Vec2, Vec3};

pub mod gerstner;
pub mod harmonic;
pub mod ocean;
pub mod shallow;
pub mod wave_grid;
pub mod waves;

pub use gerstner::{Gerstner, GerstnerWave, Steepness};
pub use harmonic::{Harmonic, HarmonicMap};
pub use ocean::{Ocean, OceanOptions, Spectrum};
pub use shallow::{
    ritter_dam_break, ShallowBoundary, ShallowOptions, ShallowStep, ShallowWater, WaveMaker,
    BREAKING_FROUDE, BREAKING_SLOPE,
};
pub use wave_grid::{Boundary, Pusher, Rain, WaveGrid, WaveGridOptions, WaveStep};
pub use waves::{CircularWave, Envelope, ParallelWave, WaveTrains};

/// Standard gravity (m/s²), the default of every model that needs one.
pub const GRAVITY: f32 = 9.81;

/// The rectangle of the ground plane (x, z; y is up) a water model covers.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Extent {
    /// `[x0, x1]`, x0 < x1.
    pub x: [f32; 2],
    /// `[z0, z1]`, z0 < z1.
    pub z: [f32; 2],
}

impl Extent {
    /// The rectangle `[x0, x1] × [z0, z1]`; each must be finite and
    /// increasing.
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `extent.x` or `extent.z`.
    pub fn new(x: [f32; 2], z: [f32; 2]) -> Result<Self, SimError> {
        let e = Self { x, z };
        e.validate()?;
        Ok(e)
    }

    /// The square `[-half, half]²` around the origin.
    ///
    /// # Errors
    /// [`SimError::Parameter`] when `half` is not positive and finite.
    pub fn centered(half: f32) -> Result<Self, SimError> {
        Self::new([-half, half], [-half, half])
    }

    /// Check the rectangle (descriptions deserialise without it).
    ///
    /// # Errors
    /// [`SimError::Parameter`] naming `extent.x` or `extent.z`.
    pub fn validate(&self) -> Result<(), SimError> {
        for (name, r) in [("extent.x", self.x), ("extent.z", self.z)] {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] < r[1]) {
                return Err(ParameterError::Vector {
                    name,
                    expected: "finite and increasing [min, max]",
                    value: vec![f64::from(r[0]), f64::from(r[1])],
                }
                .into());
            }
        }
        Ok(())
    }

    /// Width along x.
    #[must_use]
    pub fn width(&self) -> f32 {
        self.x[1] - self.x[0]
    }

    /// Depth along z.
    #[must_use]
    pub fn depth(&self) -> f32 {
        self.z[1] - self.z[0]
    }

    /// The ground point `(x, z)` of surface parameters `(u, v)` (`u` along
    /// z, `v` along x), clamped to the rectangle.
    #[must_use]
    pub fn world(&self, u: f64, v: f64) -> (f32, f32) {
        let (u, v) = (u.clamp(0.0, 1.0) as f32, v.clamp(0.0, 1.0) as f32);
        (self.x[0] + v * self.width(), self.z[0] + u * self.depth())
    }
}

/// A water point with its derivatives along the ground axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WaterSample {
    /// The displaced point: `(x + dx, h, z + dz)`.
    pub position: Vec3,
    /// `∂position/∂x`.
    pub d_x: Vec3,
    /// `∂position/∂z`.
    pub d_z: Vec3,
}

impl WaterSample {
    /// The sample of a pure height field: `(x, h, z)` with slopes `h_x`, `h_z`.
    #[must_use]
    pub fn height(x: f32, z: f32, h: f32, h_x: f32, h_z: f32) -> Self {
        Self {
            position: Vec3::new(x, h, z),
            d_x: Vec3::new(1.0, h_x, 0.0),
            d_z: Vec3::new(0.0, h_z, 1.0),
        }
    }

    /// The unit normal `∂/∂z × ∂/∂x` (up for a height field), or `+y` where
    /// it is degenerate.
    #[must_use]
    pub fn normal(&self) -> Vec3 {
        self.d_z.cross(self.d_x).try_normalize().unwrap_or(Vec3::Y)
    }
}

/// An analytic water model: the surface at any place and time.
///
/// Implementations never panic and never return a non-finite sample for
/// finite input; their constructors validate.
pub trait WaterField {
    /// The rectangle of the ground plane the model covers.
    fn extent(&self) -> Extent;

    /// The water at ground point `(x, z)` at time `t` (seconds).
    fn sample(&self, x: f32, z: f32, t: f32) -> WaterSample;

    /// The height `y` at ground point `(x, z)` (before any horizontal
    /// displacement) at time `t`. Override when cheaper than a sample.
    fn height(&self, x: f32, z: f32, t: f32) -> f32 {
        self.sample(x, z, t).position.y
    }

    /// A bound `B` with `|y| ≤ B` everywhere at all times (exact where the
    /// model says so: `Σ |Aᵢ|` for sums of waves).
    fn height_bound(&self) -> f32;

    /// The model at time `t` as a [`Surface`].
    fn at(&self, t: f32) -> At<'_, Self>
    where
        Self: Sized,
    {
        At { field: self, time: t }
    }
}

/// A [`WaterField`] at a fixed time: a [`Surface`] over the field's
/// [`Extent`] (`u` along z, `v` along x).
#[derive(Debug, Clone, Copy)]
pub struct At<'a, F: WaterField> {
    /// The field.
    pub field: &'a F,
    /// The time (s).
    pub time: f32,
}

impl<F: WaterField> Surface for At<'_, F> {
    fn domain(&self) -> SurfaceDomain {
        SurfaceDomain::UNIT
    }

    fn partials(&self, u: f64, v: f64) -> Partials {
        let e = self.field.extent();
        let (x, z) = e.world(u, v);
        let s = self.field.sample(x, z, self.time);
        Partials {
            point: s.position.as_dvec3(),
            du: (s.d_z * e.depth()).as_dvec3(),
            dv: (s.d_x * e.width()).as_dvec3(),
        }
    }

    fn point(&self, u: f64, v: f64) -> DVec3 {
        let e = self.field.extent();
        let (x, z) = e.world(u, v);
        self.field.sample(x, z, self.time).position.as_dvec3()
    }

    fn normal(&self, u: f64, v: f64) -> DVec3 {
        let e = self.field.extent();
        let (x, z) = e.world(u, v);
        self.field.sample(x, z, self.time).normal().as_dvec3()
    }
}

/// The largest grid side [`WaterMesh`] takes (vertices per side).
pub const MAX_MESH_SIDE: usize = 4096;

/// A grid mesh of fixed topology that any water surface writes itself into,
/// frame after frame, without reallocating: `nu × nv` vertices (`u` along z,
/// `v` along x), two triangles per cell, uvs the surface parameters.
#[derive(Debug, Clone)]
pub struct WaterMesh {
    nu: usize,
    nv: usize,
    us: Vec<f64>,
    vs: Vec<f64>,
    points: Vec<DVec3>,
    normals: Vec<DVec3>,
    mesh: Mesh,
}

impl WaterMesh {
    /// A grid of `nu × nv` vertices, each side in `2..=MAX_MESH_SIDE`,
    /// within [`crate::limits::Limits::max_vertices`].
    ///
    /// # Errors
    /// [`SimError::Parameter`] for a side out of range, [`SimError::Limit`]
    /// past the vertex limit.
    pub fn new(nu: usize, nv: usize) -> Result<Self, SimError> {
        for (name, n) in [("mesh.nu", nu), ("mesh.nv", nv)] {
            if !(2..=MAX_MESH_SIDE).contains(&n) {
                return Err(
                    ParameterError::Count { name, expected: "in 2..=4096", value: n }.into()
                );
            }
        }
        crate::limits::Limits::current().check_vertices("water mesh", (nu * nv) as u64)?;
        let us: Vec<f64> = (0..nu).map(|i| i as f64 / (nu - 1) as f64).collect();
        let vs: Vec<f64> = (0..nv).map(|j| j as f64 / (nv - 1) as f64).collect();
        let mut mesh = Mesh::new();
        mesh.topology = Topology::TriangleList;
        mesh.positions = vec![Vec3::ZERO; nu * nv];
        mesh.normals = vec![Vec3::Y; nu * nv];
        mesh.uvs = us
            .iter()
            .flat_map(|&u| vs.iter().map(move |&v| Vec2::new(v as f32, u as f32)))
            .collect();
        mesh.indices.reserve((nu - 1) * (nv - 1) * 6);
        for a in 0..nu - 1 {
            for b in 0..nv - 1 {
                let i = (a * nv + b) as u32;
                let (r, d, rd) = (i + 1, i + nv as u32, i + nv as u32 + 1);
                // Counter-clockwise seen from +y (u along z, v along x).
                mesh.indices.extend_from_slice(&[i, d, r, r, d, rd]);
            }
        }
        Ok(Self { nu, nv, us, vs, points: Vec::new(), normals: Vec::new(), mesh })
    }

    /// Vertices along `u` (z) and `v` (x).
    #[must_use]
    pub fn size(&self) -> (usize, usize) {
        (self.nu, self.nv)
    }

    /// Write `surface` (sampled on the grid through
    /// [`Surface::sample_grid`]) into the mesh. Non-finite points or normals
    /// (which the water models never produce) are written as the origin and
    /// `+y`, so no NaN reaches a mesh.
    pub fn update(&mut self, surface: &impl Surface) {
        surface.sample_grid(&self.us, &self.vs, &mut self.points, &mut self.normals);
        for ((dst, n), (p, q)) in self
            .mesh
            .positions
            .iter_mut()
            .zip(self.mesh.normals.iter_mut())
            .zip(self.points.iter().zip(&self.normals))
        {
            let p = p.as_vec3();
            *dst = if p.is_finite() { p } else { Vec3::ZERO };
            let q = q.as_vec3();
            *n = if q.is_finite() { q } else { Vec3::Y };
        }
    }

    /// The mesh as last written.
    #[must_use]
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }
}

/// Check a time step the way every stepped water model does: finite,
/// positive and at most [`crate::sim::MAX_TIME_STEP`].
///
/// # Errors
/// [`SimError::TimeStep`].
pub(crate) fn check_dt(dt: f32) -> Result<(), SimError> {
    if dt.is_finite() && dt > 0.0 && dt <= crate::sim::MAX_TIME_STEP {
        Ok(())
    } else {
        Err(SimError::TimeStep { dt, max: crate::sim::MAX_TIME_STEP })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Flat;
    impl WaterField for Flat {
        fn extent(&self) -> Extent {
            Extent::new([0.0, 2.0], [0.0, 1.0]).unwrap()
        }
        fn sample(&self, x: f32, z: f32, t: f32) -> WaterSample {
            WaterSample::height(x, z, 0.5 * x + t, 0.5, 0.0)
        }
        fn height_bound(&self) -> f32 {
            f32::INFINITY
        }
    }

    #[test]
    fn at_is_a_surface_facing_up_with_partials_of_the_extent() {
        let s = Flat.at(1.0);
        let p = s.partials(0.5, 0.25);
        assert_eq!(p.point, DVec3::new(0.5, 1.25, 0.5));
        assert_eq!(p.du, DVec3::new(0.0, 0.0, 1.0));
        assert_eq!(p.dv, DVec3::new(2.0, 1.0, 0.0));
        let n = s.normal(0.5, 0.25);
        assert!((n - DVec3::new(-0.5, 1.0, 0.0).normalize()).length() < 1e-6, "{n}");
        // The tessellator's normal from the partials agrees with the sample's.
        let from_partials = p.du.cross(p.dv).normalize();
        assert!((from_partials - n).length() < 1e-6);
    }

    #[test]
    fn water_mesh_has_fixed_topology_and_faces_up() {
        let mut m = WaterMesh::new(3, 4).unwrap();
        m.update(&Flat.at(0.0));
        let mesh = m.mesh();
        assert_eq!(mesh.positions.len(), 12);
        assert_eq!(mesh.indices.len(), 2 * 3 * 6);
        for t in mesh.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
            assert!((b - a).cross(c - a).y > 0.0, "triangle {t:?} faces down");
        }
        assert_eq!(mesh.positions[11], Vec3::new(2.0, 1.0, 1.0));
        assert!(WaterMesh::new(1, 4).is_err());
        assert!(Extent::new([1.0, 0.0], [0.0, 1.0]).is_err());
        assert!(Extent::new([0.0, f32::NAN], [0.0, 1.0]).is_err());
    }
}
