//! [`SimDescription::build`]: every field checked, with its path, before
//! the simulation objects are made.

use super::run::{Body, Drag, Motion, Simulation};
use super::{
    ColliderDescription, DragDescription, FabricDescription, MassDescription, ParticleDescription,
    PinDescription, SimDescription, SimKind, WindDescription,
};
use crate::desc::{DescError, DescErrorReason};
use crate::error::{ParameterError, SimError};
use crate::limits::Limits;
use crate::mesh::{tessellate, Mesh, MeshBvh, TessellationOptions};
use crate::sim::collider::Collider;
use crate::sim::{
    Cloth, ClothOptions, DragHandle, Fabric, GridIndex, Gusts, Hair, HairOptions, Mass, Rope,
    RopeOptions, Skin, SkinOptions, SolverOptions, WindField, WindOptions,
};
use crate::surface::{AnySurface, FrustumStack};
use glam::Vec3;
use std::fmt::Display;
use std::sync::Arc;

type Res<T> = Result<T, DescError>;

/// The default collision margin (m) of cloth, skin and rope.
pub(super) const THICKNESS: f64 = 0.01;
/// The default collision margin (m) of hair.
pub(super) const HAIR_THICKNESS: f64 = 0.002;
/// The default number of frusta of a lathe collider.
const LATHE_SLICES: usize = 64;
/// The default cells of a mesh collider's tessellation, per direction.
const MESH_SEGMENTS: usize = 32;
/// The most cells of a mesh collider's tessellation, per direction.
const MAX_MESH_SEGMENTS: usize = 4096;
/// The default drag stiffness (N/m).
const DRAG_STIFFNESS: f64 = 50.0;

/// The named pin sets of a cloth.
const CLOTH_PIN_SETS: &str =
    "a grid point [u, v], a particle index, or one of top_corners, top_edge, bottom_edge, left_edge, right_edge, corners";

fn value(field: impl Into<String>, expected: &'static str, v: impl Display) -> DescError {
    DescError::new(field, DescErrorReason::Value { expected, value: v.to_string() })
}

fn point_text(p: [f64; 3]) -> String {
    format!("[{:?}, {:?}, {:?}]", p[0], p[1], p[2])
}

/// `v` as a finite `f32`.
fn finite(field: &str, v: f64) -> Res<f32> {
    let f = v as f32;
    if v.is_finite() && f.is_finite() {
        Ok(f)
    } else {
        Err(value(field, "finite (and within f32)", format!("{v:?}")))
    }
}

fn non_negative(field: &str, v: f64) -> Res<f32> {
    let f =
        finite(field, v).map_err(|_| value(field, "non-negative and finite", format!("{v:?}")))?;
    if f >= 0.0 {
        Ok(f)
    } else {
        Err(value(field, "non-negative and finite", format!("{v:?}")))
    }
}

fn positive(field: &str, v: f64) -> Res<f32> {
    let f = finite(field, v).map_err(|_| value(field, "positive and finite", format!("{v:?}")))?;
    if f > 0.0 {
        Ok(f)
    } else {
        Err(value(field, "positive and finite", format!("{v:?}")))
    }
}

fn vec3(field: &str, p: [f64; 3]) -> Res<Vec3> {
    let q = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
    if p.iter().all(|c| c.is_finite()) && q.is_finite() {
        Ok(q)
    } else {
        Err(value(field, "three finite numbers (within f32)", point_text(p)))
    }
}

/// A [`ParameterError`] of a collider, its name under `at`.
fn param(at: &str, e: ParameterError) -> DescError {
    DescError::new(format!("{at}.{}", e.name()), e)
}

/// A [`SimError`] of building `kind`, naming the field a parameter error names.
fn sim(at: &str, e: SimError) -> DescError {
    match e {
        SimError::Parameter(p) => {
            let field = match p.name() {
                "gravity" => "gravity".to_owned(),
                n @ ("substeps" | "max_substep" | "damping" | "constraint_damping") => {
                    format!("solver.{n}")
                }
                n => format!("{at}.{n}"),
            };
            DescError::new(field, p)
        }
        SimError::Limit(l) if l.limit == "max_substeps" => DescError::new("solver.substeps", l),
        e => DescError::new(at, e),
    }
}

/// Which kinds use each kind-specific field.
fn check_fields(d: &SimDescription) -> Res<()> {
    use SimKind::{Cloth, Hair, Rope, Skin};
    let fields: [(&'static str, bool, &[SimKind]); 19] = [
        ("surface", d.surface.is_some(), &[Cloth, Skin, Hair]),
        ("rectangle", d.rectangle.is_some(), &[Cloth]),
        ("grid", d.grid.is_some(), &[Cloth, Skin]),
        ("fabric", d.fabric.is_some(), &[Cloth, Skin]),
        ("pins", d.pins.is_some(), &[Cloth, Rope]),
        ("tethers", d.tethers.is_some(), &[Cloth]),
        ("attach_compliance", d.attach_compliance.is_some(), &[Skin]),
        ("curve", d.curve.is_some(), &[Rope]),
        ("endpoints", d.endpoints.is_some(), &[Rope]),
        ("links", d.links.is_some(), &[Rope]),
        ("stretch", d.stretch.is_some(), &[Rope, Hair]),
        ("bend", d.bend.is_some(), &[Rope, Hair]),
        ("roots", d.roots.is_some(), &[Hair]),
        ("root_grid", d.root_grid.is_some(), &[Hair]),
        ("length", d.length.is_some(), &[Hair]),
        ("segments", d.segments.is_some(), &[Hair]),
        ("motion", d.motion.is_some(), &[Skin, Hair]),
        ("wind", d.wind.is_some(), &[Cloth, Skin]),
        ("self_collision", d.self_collision.is_some(), &[Cloth, Skin]),
    ];
    for (field, present, kinds) in fields {
        if present && !kinds.contains(&d.kind) {
            return Err(DescError::new(field, DescErrorReason::Foreign { kind: d.kind.name() }));
        }
    }
    let exclusive = |a: &'static str, pa: bool, b: &'static str, pb: bool, need: bool| {
        if pa && pb {
            Err(DescError::new(b, DescErrorReason::Exclusive { other: a }))
        } else if need && !pa && !pb {
            Err(DescError::new(a, DescErrorReason::Missing { kind: d.kind.name() }))
        } else {
            Ok(())
        }
    };
    match d.kind {
        Cloth => {
            exclusive("surface", d.surface.is_some(), "rectangle", d.rectangle.is_some(), true)
        }
        Skin | Hair if d.surface.is_none() => {
            Err(DescError::new("surface", DescErrorReason::Missing { kind: d.kind.name() }))
        }
        Hair => exclusive("roots", d.roots.is_some(), "root_grid", d.root_grid.is_some(), true),
        Rope => exclusive("curve", d.curve.is_some(), "endpoints", d.endpoints.is_some(), true),
        Skin => Ok(()),
    }
}

/// The solver settings: the kind's defaults, then the description's.
fn solver(d: &SimDescription, base: SolverOptions, thickness: f32) -> Res<SolverOptions> {
    let mut o = base.with_collision_thickness(thickness);
    if let Some(g) = d.gravity {
        o = o.with_gravity(vec3("gravity", g)?);
    }
    if let Some(s) = &d.solver {
        if let Some(n) = s.substeps {
            if n == 0 {
                return Err(value("solver.substeps", "at least 1", n));
            }
            o = o.with_substeps(n);
        }
        if let Some(h) = s.max_substep {
            o = o.with_max_substep(positive("solver.max_substep", h)?);
        }
        if let Some(k) = s.damping {
            o = o.with_damping(non_negative("solver.damping", k)?);
        }
        if let Some(b) = s.constraint_damping {
            o = o.with_constraint_damping(non_negative("solver.constraint_damping", b)?);
        }
    }
    o.validate().map_err(|e| sim("solver", e))?;
    Ok(o)
}

fn fabric(d: &SimDescription) -> Res<Fabric> {
    match &d.fabric {
        None => Ok(Fabric::COTTON),
        Some(FabricDescription::Preset(name)) => match name.as_str() {
            "cotton" => Ok(Fabric::COTTON),
            "trellis" => Ok(Fabric::TRELLIS),
            "rubber" => Ok(Fabric::RUBBER),
            _ => Err(value("fabric", "one of cotton, trellis, rubber", format!("{name:?}"))),
        },
        Some(FabricDescription::Compliances(c)) => Ok(Fabric::new(
            non_negative("fabric.warp", c.warp)?,
            non_negative("fabric.weft", c.weft)?,
            non_negative("fabric.bias", c.bias)?,
            non_negative("fabric.bend", c.bend)?,
        )),
    }
}

/// The lattice mass, or (`areal = false`) a total in kg.
fn mass(d: &SimDescription, areal: bool) -> Res<Option<Mass>> {
    match d.mass {
        None => Ok(None),
        Some(MassDescription { total: Some(_), density: Some(_) }) => {
            Err(DescError::new("mass.density", DescErrorReason::Exclusive { other: "total" }))
        }
        Some(MassDescription { total: Some(m), .. }) => {
            Ok(Some(Mass::Total(positive("mass.total", m)?)))
        }
        Some(MassDescription { density: Some(rho), .. }) if areal => {
            Ok(Some(Mass::Density(positive("mass.density", rho)?)))
        }
        Some(MassDescription { density: Some(_), .. }) => {
            Err(DescError::new("mass.density", DescErrorReason::Foreign { kind: d.kind.name() }))
        }
        Some(MassDescription { total: None, density: None }) => {
            Err(value("mass", "{\"total\": kg} or {\"density\": kg/m²}", "{}"))
        }
    }
}

fn grid(d: &SimDescription) -> Res<(usize, usize)> {
    let [nu, nv] = d.grid.unwrap_or([32, 32]);
    if nu < 2 || nv < 2 {
        return Err(value("grid", "[nu, nv], each at least 2", format!("[{nu}, {nv}]")));
    }
    let count = (nu as u64).saturating_mul(nv as u64);
    let max = Limits::current().max_particles as u64;
    Limits::check("max_particles", "particles (nu × nv)", count, max)
        .map_err(|e| DescError::new("grid", e))?;
    Ok((nu, nv))
}

fn cloth_pins(d: &SimDescription, nu: usize, nv: usize) -> Res<Vec<GridIndex>> {
    let mut out = Vec::new();
    for (k, p) in d.pins.iter().flatten().enumerate() {
        let field = format!("pins[{k}]");
        match p {
            PinDescription::Index(i) if *i < nu * nv => out.push(GridIndex::new(i / nv, i % nv)),
            PinDescription::Index(i) => {
                return Err(DescError::new(
                    field,
                    SimError::IndexOutOfRange {
                        field: "pin".to_owned(),
                        index: *i,
                        count: nu * nv,
                        what: "particles",
                    },
                ))
            }
            PinDescription::Grid([u, v]) if *u < nu && *v < nv => out.push(GridIndex::new(*u, *v)),
            PinDescription::Grid([u, v]) => {
                return Err(value(
                    field,
                    "a grid point [u, v] with u < nu and v < nv",
                    format!("[{u}, {v}] on a {nu} × {nv} grid"),
                ))
            }
            PinDescription::Named(name) => {
                let (top, right) = (nv - 1, nu - 1);
                match name.as_str() {
                    "top_corners" => {
                        out.extend([GridIndex::new(0, top), GridIndex::new(right, top)])
                    }
                    "top_edge" => out.extend((0..nu).map(|u| GridIndex::new(u, top))),
                    "bottom_edge" => out.extend((0..nu).map(|u| GridIndex::new(u, 0))),
                    "left_edge" => out.extend((0..nv).map(|v| GridIndex::new(0, v))),
                    "right_edge" => out.extend((0..nv).map(|v| GridIndex::new(right, v))),
                    "corners" => out.extend([
                        GridIndex::new(0, 0),
                        GridIndex::new(right, 0),
                        GridIndex::new(0, top),
                        GridIndex::new(right, top),
                    ]),
                    _ => return Err(value(field, CLOTH_PIN_SETS, format!("{name:?}"))),
                }
            }
        }
    }
    out.sort_by_key(|g| (g.u, g.v));
    out.dedup();
    Ok(out)
}

fn rope_pins(d: &SimDescription, particles: usize) -> Res<Vec<usize>> {
    let Some(pins) = &d.pins else {
        return Ok(vec![0]);
    };
    let mut out = Vec::new();
    for (k, p) in pins.iter().enumerate() {
        let field = format!("pins[{k}]");
        match p {
            PinDescription::Index(i) if *i < particles => out.push(*i),
            PinDescription::Index(i) => {
                return Err(DescError::new(
                    field,
                    SimError::IndexOutOfRange {
                        field: "pin".to_owned(),
                        index: *i,
                        count: particles,
                        what: "particles (links + 1)",
                    },
                ))
            }
            PinDescription::Named(n) if n == "start" => out.push(0),
            PinDescription::Named(n) if n == "end" => out.push(particles - 1),
            PinDescription::Named(n) => {
                return Err(value(
                    field,
                    "a particle index, \"start\" or \"end\"",
                    format!("{n:?}"),
                ))
            }
            PinDescription::Grid([u, v]) => {
                return Err(value(
                    field,
                    "a particle index, \"start\" or \"end\"",
                    format!("[{u}, {v}]"),
                ))
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

fn collider(d: &SimDescription, k: usize, c: &ColliderDescription) -> Res<Collider> {
    let at = format!("colliders[{k}]");
    let (built, friction) = match c {
        ColliderDescription::Plane { point, normal, friction } => (
            Collider::plane(
                vec3(&format!("{at}.point"), *point)?,
                vec3(&format!("{at}.normal"), *normal)?,
            )
            .map_err(|e| param(&at, e))?,
            friction,
        ),
        ColliderDescription::Sphere { center, radius, friction } => (
            Collider::sphere(
                vec3(&format!("{at}.center"), *center)?,
                non_negative(&format!("{at}.radius"), *radius)?,
            )
            .map_err(|e| param(&at, e))?,
            friction,
        ),
        ColliderDescription::Capsule { a, b, radius, friction } => (
            Collider::capsule(
                vec3(&format!("{at}.a"), *a)?,
                vec3(&format!("{at}.b"), *b)?,
                non_negative(&format!("{at}.radius"), *radius)?,
            )
            .map_err(|e| param(&at, e))?,
            friction,
        ),
        ColliderDescription::Lathe { lathe, slices, friction } => {
            let shape = lathe.build().map_err(|e| DescError::new(format!("{at}.lathe"), e))?;
            let stack = FrustumStack::new(&shape, slices.unwrap_or(LATHE_SLICES))
                .map_err(|e| DescError::new(format!("{at}.slices"), e))?;
            (Collider::lathe(Arc::new(stack)), friction)
        }
        ColliderDescription::Mesh { surface, segments, friction } => {
            let s = surface.to_surface().map_err(|e| e.within(&format!("{at}.surface")))?;
            let [u, v] = segments.unwrap_or([MESH_SEGMENTS; 2]);
            if !(1..=MAX_MESH_SEGMENTS).contains(&u) || !(1..=MAX_MESH_SEGMENTS).contains(&v) {
                return Err(value(
                    format!("{at}.segments"),
                    "[u, v], each between 1 and 4096",
                    format!("[{u}, {v}]"),
                ));
            }
            let mut mesh = Mesh::new();
            let sample = |e: crate::MeshError| {
                DescError::new(format!("{at}.surface"), SimError::Sample { what: e.to_string() })
            };
            tessellate(s.as_dyn(), &TessellationOptions::uniform(u, v), &mut mesh)
                .map_err(sample)?;
            let bvh = MeshBvh::new(&mesh).map_err(sample)?;
            (Collider::mesh(Arc::new(bvh)), friction)
        }
    };
    let (mu, field) = match friction {
        Some(mu) => (*mu, format!("{at}.friction")),
        None => (d.friction.unwrap_or(0.0), "friction".to_owned()),
    };
    let mu = non_negative(&field, mu)?;
    built.with_friction(mu).map_err(|e| DescError::new(field, e))
}

fn wind(w: &WindDescription) -> Res<(WindField, WindOptions)> {
    let velocity = vec3("wind.velocity", w.velocity)?;
    let field = match w.gust {
        None => {
            for (name, present) in
                [("wind.period", w.period.is_some()), ("wind.seed", w.seed.is_some())]
            {
                if present {
                    return Err(value(name, "given only with wind.gust", "a value"));
                }
            }
            WindField::Constant(velocity)
        }
        Some(g) => {
            let gust = vec3("wind.gust", g)?;
            if gust.min_element() < 0.0 {
                return Err(value("wind.gust", "non-negative per axis", point_text(g)));
            }
            WindField::Gusting(Gusts {
                mean: velocity,
                gust,
                period: positive("wind.period", w.period.unwrap_or(1.0))?,
                seed: w.seed.unwrap_or(0),
            })
        }
    };
    let mut o = WindOptions::DEFAULT;
    if let Some(rho) = w.air_density {
        o = o.with_air_density(non_negative("wind.air_density", rho)?);
    }
    if let Some(c) = w.drag {
        o = o.with_drag(non_negative("wind.drag", c)?);
    }
    if let Some(c) = w.lift {
        o = o.with_lift(non_negative("wind.lift", c)?);
    }
    Ok((field, o))
}

fn drag(
    k: usize,
    d: &DragDescription,
    particle_of: &dyn Fn(&str, ParticleDescription) -> Res<usize>,
) -> Res<Drag> {
    let at = format!("drags[{k}]");
    let particle = particle_of(&format!("{at}.particle"), d.particle)?;
    if d.keys.is_empty() {
        return Err(value(format!("{at}.keys"), "at least one {time, point} key", "[]"));
    }
    let mut keys = Vec::with_capacity(d.keys.len());
    for (i, key) in d.keys.iter().enumerate() {
        let field = format!("{at}.keys[{i}].time");
        if !key.time.is_finite() {
            return Err(value(field, "finite", key.time));
        }
        if let Some(&(before, _)) = keys.last() {
            if key.time <= before {
                return Err(value(
                    field,
                    "greater than the previous key's time (times strictly increasing)",
                    format!("{:?} after {before:?}", key.time),
                ));
            }
        }
        keys.push((key.time, vec3(&format!("{at}.keys[{i}].point"), key.point)?));
    }
    let stiffness =
        non_negative(&format!("{at}.stiffness"), d.stiffness.unwrap_or(DRAG_STIFFNESS))?;
    let max_force = non_negative(&format!("{at}.max_force"), d.max_force)?;
    let release = match d.release {
        None => f64::INFINITY,
        Some(t) if t.is_finite() => t,
        Some(t) => return Err(value(format!("{at}.release"), "finite", t)),
    };
    let mut handle =
        DragHandle::new(particle, keys[0].1, stiffness, max_force).map_err(|e| sim(&at, e))?;
    handle.release();
    Ok(Drag { handle, keys, release })
}

fn motion(d: &SimDescription) -> Res<Option<Motion>> {
    d.motion
        .map(|m| {
            Ok(Motion {
                amplitude: vec3("motion.amplitude", m.amplitude)?,
                period: f64::from(positive("motion.period", m.period)?),
            })
        })
        .transpose()
}

fn surface(d: &SimDescription) -> Res<AnySurface> {
    match &d.surface {
        Some(s) => s.to_surface().map_err(|e| e.within("surface")),
        None => Err(DescError::new("surface", DescErrorReason::Missing { kind: d.kind.name() })),
    }
}

/// A cloth or skin particle: an index, or a grid point.
fn grid_particle(field: &str, p: ParticleDescription, nu: usize, nv: usize) -> Res<usize> {
    match p {
        ParticleDescription::Index(i) if i < nu * nv => Ok(i),
        ParticleDescription::Grid([u, v]) if u < nu && v < nv => Ok(u * nv + v),
        ParticleDescription::Index(i) => Err(value(
            field,
            "a particle index below nu × nv",
            format!("{i} on a {nu} × {nv} grid"),
        )),
        ParticleDescription::Grid([u, v]) => Err(value(
            field,
            "a grid point [u, v] with u < nu and v < nv",
            format!("[{u}, {v}] on a {nu} × {nv} grid"),
        )),
    }
}

fn chain_particle(field: &str, p: ParticleDescription, count: usize) -> Res<usize> {
    match p {
        ParticleDescription::Index(i) if i < count => Ok(i),
        ParticleDescription::Index(i) => Err(value(
            field,
            "a particle index below the particle count",
            format!("{i} of {count}"),
        )),
        ParticleDescription::Grid([u, v]) => Err(value(
            field,
            "a particle index (grid points are for cloth and skin)",
            format!("[{u}, {v}]"),
        )),
    }
}

impl SimDescription {
    /// Validate every field and build the simulation.
    ///
    /// # Errors
    /// A [`DescError`] naming the field path (`grid`, `pins[2]`,
    /// `colliders[0].radius`, `drags[1].keys[3].time`, `surface.radius`)
    /// and why: a field of another kind, a missing or doubled alternative,
    /// a value out of range or beyond `f32`, an index off the grid, a
    /// request above the [`Limits`] in force, or the error of the curve,
    /// surface or simulation it builds.
    pub fn build(&self) -> Result<Simulation, DescError> {
        let d = self;
        check_fields(d)?;
        let default_thickness = if d.kind == SimKind::Hair { HAIR_THICKNESS } else { THICKNESS };
        let thickness = non_negative("thickness", d.thickness.unwrap_or(default_thickness))?;
        if let Some(mu) = d.friction {
            non_negative("friction", mu)?;
        }
        let colliders = d
            .colliders
            .iter()
            .enumerate()
            .map(|(k, c)| collider(d, k, c))
            .collect::<Res<Vec<_>>>()?;
        let motion = motion(d)?;
        let kind = d.kind.name();
        let (body, lattice) = match d.kind {
            SimKind::Cloth => {
                let (nu, nv) = grid(d)?;
                let mut o = ClothOptions::DEFAULT
                    .with_grid(nu, nv)
                    .with_fabric(fabric(d)?)
                    .with_pins(cloth_pins(d, nu, nv)?)
                    .with_tethers(d.tethers.unwrap_or(0));
                let options = solver(d, o.solver, thickness)?;
                o = o.with_solver(options);
                if let Some(m) = mass(d, true)? {
                    o = o.with_mass(m);
                }
                let cloth = match (&d.rectangle, &d.surface) {
                    (Some(r), _) => Cloth::rectangle(
                        vec3("rectangle.origin", r.origin)?,
                        vec3("rectangle.edge_u", r.edge_u)?,
                        vec3("rectangle.edge_v", r.edge_v)?,
                        &o,
                    )
                    .map_err(|e| sim("rectangle", e))?,
                    _ => Cloth::from_surface(surface(d)?.as_dyn(), &o).map_err(|e| sim(kind, e))?,
                };
                (Body::Cloth(cloth), Some((nu, nv)))
            }
            SimKind::Skin => {
                let (nu, nv) = grid(d)?;
                let s = surface(d)?;
                let mut o = SkinOptions::DEFAULT.with_grid(nu, nv).with_fabric(fabric(d)?);
                let options = solver(d, o.solver, thickness)?;
                o = o.with_solver(options);
                if let Some(m) = mass(d, true)? {
                    o = o.with_mass(m);
                }
                if let Some(c) = d.attach_compliance {
                    o = o.with_attach_compliance(non_negative("attach_compliance", c)?);
                }
                let skin = Skin::from_surface(s.as_dyn(), &o).map_err(|e| sim(kind, e))?;
                (Body::Skin(skin), Some((nu, nv)))
            }
            SimKind::Rope => {
                let links = d.links.unwrap_or(RopeOptions::DEFAULT.segments);
                if links == 0 {
                    return Err(value("links", "at least 1", 0));
                }
                let max = Limits::current().max_particles as u64;
                Limits::check("max_particles", "particles (links + 1)", links as u64 + 1, max)
                    .map_err(|e| DescError::new("links", e))?;
                let mut o = RopeOptions::DEFAULT.with_segments(links).with_pins(false, false);
                let options = solver(d, o.solver, thickness)?;
                o = o.with_solver(options);
                if let Some(Mass::Total(m)) = mass(d, false)? {
                    o = o.with_mass(m);
                }
                if let Some(s) = d.stretch {
                    o = o.with_stretch(non_negative("stretch", s)?);
                }
                if let Some(b) = d.bend {
                    o = o.with_bend(Some(non_negative("bend", b)?));
                }
                let pins = rope_pins(d, links + 1)?;
                let mut rope = match (&d.curve, d.endpoints) {
                    (Some(c), _) => {
                        let curve = c.to_curve3().map_err(|e| e.within("curve"))?;
                        Rope::from_curve(&curve, &o).map_err(|e| sim("curve", e))?
                    }
                    (None, Some([a, b])) => {
                        let (a, b) = (vec3("endpoints[0]", a)?, vec3("endpoints[1]", b)?);
                        if a == b {
                            return Err(value(
                                "endpoints",
                                "two different points",
                                point_text(d.endpoints.unwrap_or_default()[0]),
                            ));
                        }
                        let points: Vec<Vec3> =
                            (0..=links).map(|k| a.lerp(b, k as f32 / links as f32)).collect();
                        Rope::from_points(&points, &o).map_err(|e| sim("endpoints", e))?
                    }
                    (None, None) => {
                        return Err(DescError::new("curve", DescErrorReason::Missing { kind }))
                    }
                };
                for p in pins {
                    rope.solver_mut().set_mass(p, 0.0).map_err(|e| sim("pins", e))?;
                }
                (Body::Rope(rope), None)
            }
            SimKind::Hair => {
                let s = surface(d)?;
                let dom = s.as_dyn().domain();
                let roots: Vec<[f64; 2]> = match (&d.roots, d.root_grid) {
                    (Some(r), _) => {
                        for (k, &[u, v]) in r.iter().enumerate() {
                            if !dom.contains(u, v) {
                                return Err(value(
                                    format!("roots[{k}]"),
                                    "(u, v) inside the surface's domain",
                                    format!(
                                        "[{u}, {v}] outside [{}, {}] × [{}, {}]",
                                        dom.u.0, dom.u.1, dom.v.0, dom.v.1
                                    ),
                                ));
                            }
                        }
                        r.clone()
                    }
                    (None, Some([nu, nv])) => {
                        if nu == 0 || nv == 0 {
                            return Err(value(
                                "root_grid",
                                "[nu, nv], each at least 1",
                                format!("[{nu}, {nv}]"),
                            ));
                        }
                        let max = Limits::current().max_particles as u64;
                        Limits::check(
                            "max_particles",
                            "roots (nu × nv)",
                            (nu as u64).saturating_mul(nv as u64),
                            max,
                        )
                        .map_err(|e| DescError::new("root_grid", e))?;
                        let at = |k: usize, n: usize, (a, b): (f64, f64)| {
                            a + (b - a) * (k as f64 + 0.5) / n as f64
                        };
                        (0..nu)
                            .flat_map(|i| {
                                (0..nv).map(move |j| [at(i, nu, dom.u), at(j, nv, dom.v)])
                            })
                            .collect()
                    }
                    (None, None) => {
                        return Err(DescError::new("roots", DescErrorReason::Missing { kind }))
                    }
                };
                if roots.is_empty() {
                    return Err(value("roots", "at least one root", "[]"));
                }
                let mut o = HairOptions::DEFAULT;
                if let Some(l) = d.length {
                    o = o.with_length(positive("length", l)?);
                }
                if let Some(n) = d.segments {
                    if n < 2 {
                        return Err(value("segments", "at least 2", n));
                    }
                    o = o.with_segments(n);
                }
                let count = (roots.len() as u64).saturating_mul(o.segments as u64 + 1);
                let max = Limits::current().max_particles as u64;
                Limits::check("max_particles", "particles (roots × (segments + 1))", count, max)
                    .map_err(|e| DescError::new("segments", e))?;
                let options = solver(d, o.solver, thickness)?;
                o = o.with_solver(options);
                if let Some(Mass::Total(m)) = mass(d, false)? {
                    o.mass = m;
                }
                if let Some(st) = d.stretch {
                    o.stretch = non_negative("stretch", st)?;
                }
                if let Some(b) = d.bend {
                    o = o.with_bend(Some(non_negative("bend", b)?));
                }
                let hair = Hair::grow(s.as_dyn(), &roots, &o).map_err(|e| sim(kind, e))?;
                (Body::Hair { hair, surface: s }, None)
            }
        };
        let particles = body.solver().particles().len();
        let wind = match &d.wind {
            Some(w) => {
                let (field, options) = wind(w)?;
                let built = match &body {
                    Body::Cloth(c) => c.wind(field, &options),
                    Body::Skin(s) => s.cloth().wind(field, &options),
                    _ => unreachable_wind(kind),
                };
                Some(built.map_err(|e| sim("wind", e))?)
            }
            None => None,
        };
        let particle_of = |field: &str, p: ParticleDescription| match lattice {
            Some((nu, nv)) => grid_particle(field, p, nu, nv),
            None => chain_particle(field, p, particles),
        };
        let drags = d
            .drags
            .iter()
            .enumerate()
            .map(|(k, g)| drag(k, g, &particle_of))
            .collect::<Res<Vec<_>>>()?;
        let mut body = body;
        if d.self_collision.unwrap_or(false) {
            if !(thickness > 0.0) {
                return Err(value("thickness", "positive with self_collision", thickness));
            }
            body.solver_mut()
                .enable_self_collision(2.0 * thickness)
                .map_err(|e| DescError::new("thickness", e))?;
        }
        body.solver_mut().set_colliders(colliders);
        Ok(Simulation::new(d.kind, body, wind, drags, motion, thickness))
    }
}

/// Wind is checked to belong to cloth and skin before any body is built.
fn unreachable_wind(kind: &'static str) -> Result<crate::sim::Wind, SimError> {
    Err(SimError::Sample {
        what: format!("wind acts on a surface's triangles, and {kind} has none"),
    })
}
