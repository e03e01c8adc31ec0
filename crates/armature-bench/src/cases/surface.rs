//! Surface evaluation against curvo 0.3.3.
//!
//! All cases use [`SurfaceData::bicubic12`] (degrees 3 × 3, a 12 × 12 net,
//! non-uniform clamped knots with one double knot per direction, weights in
//! `[0.5, 2)`), built once in each library from the same numbers.
//!
//! * **Single points** take `n` uniform random `(u, v)` pairs. curvo's side
//!   goes through its `SurfaceEvaluator` (`surface.evaluator()`, made once
//!   per batch), which remembers the last knot spans; on random pairs that
//!   rarely helps, and it returns exactly what `NurbsSurface::point_at` etc.
//!   return.
//! * **Grids** are `g × g` samples (`g = 1000`, quick runs 50) at the
//!   parameters curvo's `regular_sample_points(g - 1, g - 1)` uses, bit for
//!   bit ([`regular_params`]). `regular_sample_points` returns the points as
//!   `Vec<Vec<Point3>>` (`[i][j]`, `i` along u), the layout of our
//!   row-major `sample_points_grid`, and no normals. A curvo user gets unit normals
//!   on that grid in one of two ways, both timed: `normal_at(u, v)` per
//!   sample (through the evaluator, which the grid order lets skip every span
//!   search) normalised, since curvo's `normal_at` is `S_u × S_v`
//!   unnormalised; or `regular_sample_normals(g - 1, g - 1)`, which
//!   precomputes the basis derivatives of the grid and normalises. Ours is
//!   `NurbsSurface::sample_grid` on one thread into reused buffers; curvo has
//!   no multi-threaded sampling (its `rayon` feature only touches the
//!   advancing-front mesher, and it is off here), so the single-threaded
//!   pair is the headline and `par_sample_grid` is reported on its own.
//!
//! Before any timing each pair is checked to agree to
//! [`AGREEMENT_TOL`](crate::harness::AGREEMENT_TOL) relative on every
//! point, partial and normal.
//!
//! # Flop counts
//!
//! The cases carry a hand count of our algorithm's floating-point
//! operations per evaluation (an add, a multiply, a division, a square root
//! each count one; there are no FMAs in the default build) for the compute
//! bound the table prints (see
//! [`PEAK_FLOP_PER_NS`](crate::harness::PEAK_FLOP_PER_NS)).
//!
//! * A degree-3 basis (A2.2 with the reciprocal knot differences stored per
//!   span, so no division): 6 differences `u - u_i`, `u_i - u`, then 6
//!   triangle steps of 4 = 30; with first derivatives 9 more = 39.
//! * A point: two bases (60), the 16 homogeneous `DVec4` terms of the
//!   4 × 4 patch (128) and the 4 row sums (32), the projection (a division
//!   and 3 products): **224**, the "about 220 flops per rational bicubic
//!   point" usually quoted for a rational bicubic.
//! * A batch point ([`NurbsSurface::points_into`], Bézier patches): the
//!   two buckets and local parameters (2 × 4), two Bernstein rows without
//!   binomials (`1 − t`, two powers of each, two products: 2 × 7), the 16
//!   homogeneous terms and 4 row sums as above (160), the projection (4):
//!   **186**. Building the patches (a `4 × 4 × 4` product each way, 1024
//!   flops a patch, 64 patches) adds about 6.5 flops a point at 10⁴
//!   points and 0.07 at 10⁶, not counted.
//! * Point and partials: two `d1` bases (78), two sums per patch term (256),
//!   three row sums (96), the quotient rule (22): **452**; the unit normal of
//!   `Surface::normal` (`unit_cross`: two lengths, the cross product, its
//!   length, the division) adds 34: **486**.
//! * A grid sample: the bases and the collapse of the net to the row's
//!   iso-curve are paid once per column or row (under 1 flop a sample at
//!   1000 × 1000; a few more in quick runs); a point costs 4 `DVec4` terms
//!   and the projection, **36**; with normals 12 terms (96), the numerators
//!   of `S_u`, `S_v` (18), the projection (4), cross product, squared
//!   lengths and regularity test (28), the reciprocal length and scaling (5):
//!   **152** with the row share.

use crate::fixtures::{random_params, regular_params, SurfaceData};
use crate::harness::{check_agree, Batch, BenchError, Case, Config, Peer};
use armature::surface::{NurbsSurface, Partials, Surface};
use glam::{DVec2, DVec3};
use nalgebra::{Point3, Vector3};
use std::hint::black_box;
use std::rc::Rc;

use super::curve::CURVO;

type Curvo = curvo::prelude::NurbsSurface3D<f64>;

/// Seeds of the random `u` and `v` sequences.
const SEED_U: u64 = 0x5EED_0101;
const SEED_V: u64 = 0x5EED_0102;
/// Grid side of a full run.
pub const FULL_GRID: usize = 1000;
/// Grid side of a quick run.
pub const QUICK_GRID: usize = 50;

/// Flops per evaluation, counted as in the module docs.
const FLOPS_POINT: f64 = 224.0;
const FLOPS_POINTS_INTO: f64 = 186.0;
const FLOPS_PARTIALS: f64 = 452.0;
const FLOPS_NORMAL: f64 = 486.0;
pub(crate) const FLOPS_GRID_POINT: f64 = 36.0;
pub(crate) const FLOPS_GRID_NORMAL: f64 = 152.0;

/// Shared inputs of the surface cases.
struct Inputs {
    ours: Rc<NurbsSurface>,
    peer: Rc<Curvo>,
    /// Random pairs.
    uv: Rc<[(f64, f64)]>,
    /// Grid parameters (`regular_sample_*` spacing) and the side.
    us: Rc<[f64]>,
    vs: Rc<[f64]>,
    g: usize,
}

/// The grid side for this run.
#[must_use]
pub fn grid_side(cfg: &Config) -> usize {
    if cfg.quick {
        QUICK_GRID
    } else {
        FULL_GRID
    }
}

/// The surface cases for this run.
///
/// # Errors
/// [`BenchError::Disagree`] when armature and curvo give different points,
/// partials or normals on the benchmark inputs.
pub fn cases(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    let data = SurfaceData::bicubic12();
    let (du, dv) = data.domain();
    let n = cfg.n();
    let uv: Rc<[(f64, f64)]> =
        random_params(n, du, SEED_U).into_iter().zip(random_params(n, dv, SEED_V)).collect();
    let g = grid_side(cfg);
    let inputs = Inputs {
        ours: Rc::new(data.armature()),
        peer: Rc::new(data.curvo()),
        uv,
        us: regular_params(du, g - 1).into(),
        vs: regular_params(dv, g - 1).into(),
        g,
    };
    Ok(vec![
        point(&inputs)?,
        points_into(&inputs)?,
        partials(&inputs)?,
        normal(&inputs)?,
        grid(&inputs, GridPeer::PointsOnly)?,
        grid(&inputs, GridPeer::NormalAt)?,
        grid(&inputs, GridPeer::SampleNormals)?,
        par_grid(&inputs)?,
    ])
}

fn a3(v: DVec3) -> [f64; 3] {
    v.to_array()
}

fn p3(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn us_of(uv: &[(f64, f64)]) -> Vec<f64> {
    uv.iter().map(|&(u, _)| u).collect()
}

/// curvo's points at the random pairs, through one `SurfaceEvaluator`.
fn curvo_point_values(inp: &Inputs) -> Vec<[f64; 3]> {
    let mut ev = inp.peer.evaluator();
    inp.uv.iter().map(|&(u, v)| p3(&ev.point_at(u, v))).collect()
}

/// The timed curvo side of the point cases: `SurfaceEvaluator::point_at`
/// per random pair, the evaluator made once per batch.
fn curvo_point_loop(inp: &Inputs) -> Batch {
    let (c, uv) = (inp.peer.clone(), inp.uv.clone());
    let mut out = vec![Point3::origin(); uv.len()];
    Box::new(move || {
        let mut ev = black_box(&*c).evaluator();
        for (o, &(u, v)) in out.iter_mut().zip(black_box(&*uv)) {
            *o = ev.point_at(u, v);
        }
        black_box(&mut out);
    })
}

/// `S(u, v)`: `NurbsSurface::point` against curvo `SurfaceEvaluator::point_at`.
fn point(inp: &Inputs) -> Result<Case, BenchError> {
    let name = "surface/point random-uv".to_owned();
    let ours_pts: Vec<[f64; 3]> = inp.uv.iter().map(|&(u, v)| a3(inp.ours.point(u, v))).collect();
    check_agree(&name, "points", &us_of(&inp.uv), &ours_pts, &curvo_point_values(inp))?;

    let n = inp.uv.len();
    let (s, uv) = (inp.ours.clone(), inp.uv.clone());
    let mut out = vec![DVec3::ZERO; n];
    let ours = Box::new(move || {
        let s = black_box(&*s);
        for (o, &(u, v)) in out.iter_mut().zip(black_box(&*uv)) {
            *o = s.point(u, v);
        }
        black_box(&mut out);
    });
    let peer = curvo_point_loop(inp);
    Ok(Case {
        name,
        note: "NurbsSurface::point(u, v) vs curvo SurfaceEvaluator::point_at(u, v)".into(),
        evals: n,
        ours,
        peer: Some(Peer { name: CURVO, batch: peer }),
        flops: Some(FLOPS_POINT),
        measured: None,
    })
}

/// A batch of `S(u, v)`: `NurbsSurface::points_into` (Bézier patches)
/// against the same curvo `SurfaceEvaluator::point_at` loop as [`point`].
fn points_into(inp: &Inputs) -> Result<Case, BenchError> {
    let name = "surface/points_into random-uv".to_owned();
    let uv2: Rc<[DVec2]> = inp.uv.iter().map(|&(u, v)| DVec2::new(u, v)).collect();
    let mut ours_pts = vec![DVec3::ZERO; uv2.len()];
    inp.ours.points_into(&uv2, &mut ours_pts);
    let ours_pts: Vec<[f64; 3]> = ours_pts.into_iter().map(a3).collect();
    check_agree(&name, "points", &us_of(&inp.uv), &ours_pts, &curvo_point_values(inp))?;

    let n = uv2.len();
    let s = inp.ours.clone();
    let mut out = vec![DVec3::ZERO; n];
    let ours = Box::new(move || {
        black_box(&*s).points_into(black_box(&uv2), &mut out);
        black_box(&mut out);
    });
    let peer = curvo_point_loop(inp);
    Ok(Case {
        name,
        note: "NurbsSurface::points_into(uv, out) (its Bézier patches built inside the timing) \
               vs curvo SurfaceEvaluator::point_at(u, v) per pair"
            .into(),
        evals: n,
        ours,
        peer: Some(Peer { name: CURVO, batch: peer }),
        flops: Some(FLOPS_POINTS_INTO),
        measured: None,
    })
}

/// `(S, S_u, S_v)`: `NurbsSurface::partials` against curvo
/// `SurfaceEvaluator::rational_derivatives(u, v, 1)`.
fn partials(inp: &Inputs) -> Result<Case, BenchError> {
    let name = "surface/point+partials random-uv".to_owned();
    let (mut o, mut p) = ([vec![], vec![], vec![]], [vec![], vec![], vec![]]);
    let mut ev = inp.peer.evaluator();
    for &(u, v) in inp.uv.iter() {
        let d = inp.ours.partials(u, v);
        o[0].push(a3(d.point));
        o[1].push(a3(d.du));
        o[2].push(a3(d.dv));
        let r = ev.rational_derivatives(u, v, 1);
        p[0].push(v3(&r[0][0]));
        p[1].push(v3(&r[1][0]));
        p[2].push(v3(&r[0][1]));
    }
    let us = us_of(&inp.uv);
    check_agree(&name, "points", &us, &o[0], &p[0])?;
    check_agree(&name, "u partials", &us, &o[1], &p[1])?;
    check_agree(&name, "v partials", &us, &o[2], &p[2])?;

    let n = inp.uv.len();
    let (s, uv) = (inp.ours.clone(), inp.uv.clone());
    let mut out = vec![Partials::default(); n];
    let ours = Box::new(move || {
        let s = black_box(&*s);
        for (o, &(u, v)) in out.iter_mut().zip(black_box(&*uv)) {
            *o = s.partials(u, v);
        }
        black_box(&mut out);
    });
    let (c, uv) = (inp.peer.clone(), inp.uv.clone());
    let mut out = vec![[Vector3::zeros(); 3]; n];
    let peer = Box::new(move || {
        let mut ev = black_box(&*c).evaluator();
        for (o, &(u, v)) in out.iter_mut().zip(black_box(&*uv)) {
            let r = ev.rational_derivatives(u, v, 1);
            *o = [r[0][0], r[1][0], r[0][1]];
        }
        black_box(&mut out);
    });
    Ok(Case {
        name,
        note: "NurbsSurface::partials(u, v) vs curvo \
               SurfaceEvaluator::rational_derivatives(u, v, 1)"
            .into(),
        evals: n,
        ours,
        peer: Some(Peer { name: CURVO, batch: peer }),
        flops: Some(FLOPS_PARTIALS),
        measured: None,
    })
}

/// The unit normal: `Surface::normal` against curvo
/// `SurfaceEvaluator::normal_at(u, v)` (`S_u × S_v`) normalised.
fn normal(inp: &Inputs) -> Result<Case, BenchError> {
    let name = "surface/normal random-uv".to_owned();
    let ours_n: Vec<[f64; 3]> = inp.uv.iter().map(|&(u, v)| a3(inp.ours.normal(u, v))).collect();
    let mut ev = inp.peer.evaluator();
    let peer_n: Vec<[f64; 3]> =
        inp.uv.iter().map(|&(u, v)| v3(&ev.normal_at(u, v).normalize())).collect();
    check_agree(&name, "normals", &us_of(&inp.uv), &ours_n, &peer_n)?;

    let n = inp.uv.len();
    let (s, uv) = (inp.ours.clone(), inp.uv.clone());
    let mut out = vec![DVec3::ZERO; n];
    let ours = Box::new(move || {
        let s = black_box(&*s);
        for (o, &(u, v)) in out.iter_mut().zip(black_box(&*uv)) {
            *o = s.normal(u, v);
        }
        black_box(&mut out);
    });
    let (c, uv) = (inp.peer.clone(), inp.uv.clone());
    let mut out = vec![Vector3::zeros(); n];
    let peer = Box::new(move || {
        let mut ev = black_box(&*c).evaluator();
        for (o, &(u, v)) in out.iter_mut().zip(black_box(&*uv)) {
            *o = ev.normal_at(u, v).normalize();
        }
        black_box(&mut out);
    });
    Ok(Case {
        name,
        note: "Surface::normal(u, v) (unit) vs curvo SurfaceEvaluator::normal_at(u, v).normalize()"
            .into(),
        evals: n,
        ours,
        peer: Some(Peer { name: CURVO, batch: peer }),
        flops: Some(FLOPS_NORMAL),
        measured: None,
    })
}

/// How curvo's side of a grid case gets its results.
#[derive(Clone, Copy, PartialEq)]
enum GridPeer {
    /// Points only: `regular_sample_points`.
    PointsOnly,
    /// `regular_sample_points`, then `SurfaceEvaluator::normal_at` per
    /// sample, normalised.
    NormalAt,
    /// `regular_sample_points` and `regular_sample_normals`.
    SampleNormals,
}

/// The `u` of every grid sample, row-major (for the agreement report).
fn grid_us(inp: &Inputs) -> Vec<f64> {
    inp.us.iter().flat_map(|&u| std::iter::repeat_n(u, inp.vs.len())).collect()
}

/// curvo's grid points, row-major.
fn curvo_points(c: &Curvo, g: usize) -> Vec<[f64; 3]> {
    c.regular_sample_points(g - 1, g - 1).iter().flatten().map(p3).collect()
}

/// curvo's unit normals the per-sample way, row-major, into `out`.
fn curvo_normals_at(c: &Curvo, us: &[f64], vs: &[f64], out: &mut [Vector3<f64>]) {
    let mut ev = c.evaluator();
    for (row, &u) in out.chunks_exact_mut(vs.len()).zip(us) {
        for (o, &v) in row.iter_mut().zip(vs) {
            *o = ev.normal_at(u, v).normalize();
        }
    }
}

/// A `g × g` grid: `NurbsSurface::sample_points_grid` / `sample_grid` against curvo's regular sampling.
fn grid(inp: &Inputs, how: GridPeer) -> Result<Case, BenchError> {
    let g = inp.g;
    let with_normals = how != GridPeer::PointsOnly;
    let name = match how {
        GridPeer::PointsOnly => format!("surface/grid {g}x{g} points"),
        GridPeer::NormalAt => format!("surface/grid {g}x{g} points+normals"),
        GridPeer::SampleNormals => format!("surface/grid {g}x{g} points+normals (sample_normals)"),
    };
    let (mut pts, mut nrm) = (Vec::new(), Vec::new());
    if with_normals {
        inp.ours.sample_grid(&inp.us, &inp.vs, &mut pts, &mut nrm);
    } else {
        inp.ours.sample_points_grid(&inp.us, &inp.vs, &mut pts);
    }
    let at = grid_us(inp);
    let ours_pts: Vec<[f64; 3]> = pts.into_iter().map(a3).collect();
    check_agree(&name, "points", &at, &ours_pts, &curvo_points(&inp.peer, g))?;
    if with_normals {
        let ours_n: Vec<[f64; 3]> = nrm.into_iter().map(a3).collect();
        let peer_n: Vec<[f64; 3]> = if how == GridPeer::NormalAt {
            let mut n = vec![Vector3::zeros(); g * g];
            curvo_normals_at(&inp.peer, &inp.us, &inp.vs, &mut n);
            n.iter().map(v3).collect()
        } else {
            inp.peer.regular_sample_normals(g - 1, g - 1).iter().flatten().map(v3).collect()
        };
        check_agree(&name, "normals", &at, &ours_n, &peer_n)?;
    }

    let (s, us, vs) = (inp.ours.clone(), inp.us.clone(), inp.vs.clone());
    let (mut pts, mut nrm) = (Vec::new(), Vec::new());
    let ours = Box::new(move || {
        let s = black_box(&*s);
        if with_normals {
            s.sample_grid(black_box(&us), black_box(&vs), &mut pts, &mut nrm);
        } else {
            s.sample_points_grid(black_box(&us), black_box(&vs), &mut pts);
        }
        black_box((&mut pts, &mut nrm));
    });
    let (c, us, vs) = (inp.peer.clone(), inp.us.clone(), inp.vs.clone());
    let mut nrm = vec![Vector3::zeros(); if how == GridPeer::NormalAt { g * g } else { 0 }];
    let peer = Box::new(move || {
        let c = black_box(&*c);
        let pts = c.regular_sample_points(g - 1, g - 1);
        match how {
            GridPeer::PointsOnly => {
                black_box(pts);
            }
            GridPeer::NormalAt => {
                curvo_normals_at(c, black_box(&us), black_box(&vs), &mut nrm);
                black_box((pts, &mut nrm));
            }
            GridPeer::SampleNormals => {
                black_box((pts, c.regular_sample_normals(g - 1, g - 1)));
            }
        }
    });
    let (note, flops) = match how {
        GridPeer::PointsOnly => (
            "NurbsSurface::sample_points_grid(us, vs, pts) vs curvo regular_sample_points; \
             ns per grid point",
            FLOPS_GRID_POINT,
        ),
        GridPeer::NormalAt => (
            "sample_grid(us, vs, pts, normals), one thread, vs curvo regular_sample_points \
             + SurfaceEvaluator::normal_at(u, v).normalize() per sample; ns per grid point",
            FLOPS_GRID_NORMAL,
        ),
        GridPeer::SampleNormals => (
            "sample_grid(us, vs, pts, normals), one thread, vs curvo regular_sample_points \
             + regular_sample_normals; ns per grid point",
            FLOPS_GRID_NORMAL,
        ),
    };
    Ok(Case {
        name,
        note: note.into(),
        evals: g * g,
        ours,
        peer: Some(Peer { name: CURVO, batch: peer }),
        flops: Some(flops),
        measured: None,
    })
}

/// The `g × g` grid with normals on all cores: `NurbsSurface::par_sample_grid`.
/// No peer (curvo samples on one thread); compare with the single-threaded
/// `grid ... points+normals` row.
fn par_grid(inp: &Inputs) -> Result<Case, BenchError> {
    let g = inp.g;
    let name = format!("surface/par_grid {g}x{g} points+normals");
    let (mut p0, mut n0, mut p1, mut n1) = (vec![], vec![], vec![], vec![]);
    inp.ours.sample_grid(&inp.us, &inp.vs, &mut p0, &mut n0);
    inp.ours.par_sample_grid(&inp.us, &inp.vs, &mut p1, &mut n1);
    if (&p0, &n0) != (&p1, &n1) {
        return Err(BenchError::Setup(format!("{name}: par_sample_grid differs from sample_grid")));
    }
    let (s, us, vs) = (inp.ours.clone(), inp.us.clone(), inp.vs.clone());
    let ours = Box::new(move || {
        black_box(&*s).par_sample_grid(black_box(&us), black_box(&vs), &mut p1, &mut n1);
        black_box((&mut p1, &mut n1));
    });
    let threads = std::thread::available_parallelism().map_or(1, usize::from);
    Ok(Case {
        name,
        note: format!(
            "NurbsSurface::par_sample_grid(us, vs, pts, normals) on rayon's pool \
             ({threads} threads here; bit-identical to sample_grid); ns per grid point"
        ),
        evals: g * g,
        ours,
        peer: None,
        flops: None,
        measured: None,
    })
}
