//! The uniform grid in one pass: evaluation, checks, deviation and mesh
//! arrays block by block.
//!
//! A uniform tessellation whose vertices are its grid nodes (no seam to
//! weld; see [`applies`]) never holds the `f64` grid: blocks of
//! [`band_rows`] node rows are sampled through [`Surface::sample_grid`] into
//! a buffer that stays in cache, and while it is there the same block is
//! checked (finite, within `f32`), measured (the deviation bands of
//! [`measure`](super::measure), with the same bands and so the same
//! samples), converted into the mesh's `f32` positions, normals and texture
//! coordinates, and indexed. Each row is converted straight into the
//! mesh's arrays; a reused mesh that already has the grid's array lengths
//! (a surface re-tessellated on the same grid, frame after frame) is
//! overwritten in place, with neither a zero fill nor a copy ([`sized`]).
//! The mesh equals that of the general path bit for bit: a grid sample
//! depends on its `(u, v)` only, not on the rows sampled with it. On an
//! error [`tessellate`](super::tessellate) empties the mesh.
//!
//! A block whose last cell row is measured samples one node row more than
//! it owns (the first row of the next block), so that the row can be
//! measured without waiting for the next block: `1/32` more grid
//! evaluations on long rows when every cell is measured, none when the
//! deviation is skipped, counted in
//! [`Tessellation::evaluations`](super::Tessellation::evaluations).

use super::{band, band_rows, tex, BandBuffers, MeasureLines, BAND_SAMPLES, MEASURE_BAND};
use crate::error::MeshError;
use crate::mesh::Mesh;
use crate::simd::{dispatch_at, Kernel, Madd, SimdLevel};
use crate::surface::{Closure, Surface};
use glam::{DVec3, Vec2, Vec3};

/// Whether the fused pass applies: every grid node is its own vertex
/// unless a row or column collapses to a point, which the pass detects
/// ([`Scan::collapsed`]). Seams of closed directions are welded only by
/// the general path.
pub(super) fn applies(weld: bool, closure: Closure) -> bool {
    !(weld && (closure.u || closure.v))
}

/// What the fused pass found over the whole grid.
pub(super) struct Scan {
    /// The largest deviation of the measured cells (0 when none was).
    pub(super) deviation: f64,
    /// Grid samples (with the block overlaps) and deviation samples.
    pub(super) evaluations: u64,
    /// Welding may merge vertices: a row or column may collapse to a point
    /// within the tolerance of [`build_mesh`](super::build_mesh) (see
    /// [`finish`]). The mesh written is then not necessarily the welded one.
    pub(super) collapsed: bool,
}

/// One block: node rows `row0 .. row0 + rows` and the cells below them,
/// and where its part of the mesh goes.
struct Block<'m> {
    row0: usize,
    rows: usize,
    out: Out<'m>,
}

/// Where a block's vertices and triangles go.
enum Out<'m> {
    /// Its share of arrays already sized for the whole grid: blocks
    /// written in parallel, or a reused mesh of the grid's size overwritten
    /// in place (no zero fill, no copy); `indices` empty unless the
    /// topology is a triangle list.
    Slices {
        positions: &'m mut [Vec3],
        normals: &'m mut [Vec3],
        uvs: &'m mut [Vec2],
        indices: &'m mut [u32],
    },
    /// Appended to the mesh (blocks written in order): no zero fill of the
    /// whole grid to write first and then overwrite.
    Append { mesh: &'m mut Mesh, list: bool },
}

impl Out<'_> {
    /// The block's next row (in order): `points` and `normals` converted to
    /// `f32` straight into the mesh ([`convert_row`] at `level`), at
    /// texture `u` coordinate `tu`; what [`convert_row`] found. A row that
    /// fails its checks is written all the same (the mesh is emptied on the
    /// error).
    fn row(
        &mut self,
        level: SimdLevel,
        (points, normals): (&[DVec3], &[DVec3]),
        tu: f32,
        tex_v: &[f32],
    ) -> (bool, f64) {
        let uv = |&tv: &f32| Vec2::new(tu, tv);
        let n = points.len();
        let convert = |p32: &mut [Vec3], n32: &mut [Vec3]| {
            let kernel = ConvertRow {
                points: bytemuck::cast_slice(points),
                normals: bytemuck::cast_slice(normals),
                points32: bytemuck::cast_slice_mut(p32),
                normals32: bytemuck::cast_slice_mut(n32),
            };
            dispatch_at(level, kernel)
        };
        match self {
            Out::Slices { positions, normals: no, uvs, .. } => {
                // Write the first row of each slice, and keep the rest.
                let (po, pr) = std::mem::take(positions).split_at_mut(n);
                let (nn, nr) = std::mem::take(no).split_at_mut(n);
                let (to, tr) = std::mem::take(uvs).split_at_mut(n);
                (*positions, *no, *uvs) = (pr, nr, tr);
                to.iter_mut().zip(tex_v).for_each(|(o, tv)| *o = uv(tv));
                convert(po, nn)
            }
            Out::Append { mesh, .. } => {
                let at = mesh.positions.len();
                mesh.positions.resize(at + n, Vec3::ZERO);
                mesh.normals.resize(at + n, Vec3::ZERO);
                mesh.uvs.extend(tex_v.iter().map(uv));
                convert(&mut mesh.positions[at..], &mut mesh.normals[at..])
            }
        }
    }

    /// The two triangles of each cell of cell row `a` (of `row0 + a`), in
    /// `build_mesh`'s order: `template` (cell row 0's) offset by the row.
    fn cells(&mut self, a: usize, row0: usize, nv: usize, template: &[u32]) {
        #[expect(
            clippy::cast_possible_truncation,
            reason = "node indices are below nu · nv ≤ u32::MAX (see `grid`)"
        )]
        let offset = ((row0 + a) * nv) as u32;
        match self {
            Out::Slices { indices, .. } if !indices.is_empty() => {
                let out = &mut indices[a * template.len()..(a + 1) * template.len()];
                out.iter_mut().zip(template).for_each(|(o, &i)| *o = i + offset);
            }
            Out::Append { mesh, list: true } => {
                mesh.indices.extend(template.iter().map(|&i| i + offset));
            }
            _ => {}
        }
    }
}

/// What one block found.
struct BlockScan {
    magnitude: f64,
    deviation: f64,
    evaluations: u64,
    /// The first node of its rows that is not finite (or not as `f32`).
    error: Option<MeshError>,
    /// The smallest [`probe_extent`] of its rows (weld only).
    row_extent: f64,
    /// The points of the [`probes`] among its rows (weld only).
    probes: Vec<Vec<DVec3>>,
}

/// The points of a line of `n` (`n ≥ 1`) grid nodes by which [`finish`]
/// bounds the line: the first, the middle and the last.
fn probes(n: usize) -> [usize; 3] {
    [0, (n - 1) / 2, n - 1]
}

/// Scratch of one block.
#[derive(Default)]
pub(super) struct Buffers {
    points: Vec<DVec3>,
    normals: Vec<DVec3>,
    band: BandBuffers,
}

/// What every block shares.
struct Grid<'a> {
    us: &'a [f64],
    vs: &'a [f64],
    stride: usize,
    weld: bool,
    /// The SIMD level read once on the calling thread (blocks may run on others).
    level: SimdLevel,
    tex_u: Vec<f32>,
    tex_v: Vec<f32>,
    /// The indices of cell row 0, which every cell row `a` offsets by `a · nv`.
    cells: Vec<u32>,
}

/// Whether `mesh` already holds the arrays of an `nu × nv` grid (a
/// re-tessellation of the same grid, the mesh reused): they are then
/// overwritten in place.
fn sized(nu: usize, nv: usize, list: bool, mesh: &Mesh) -> bool {
    let n = nu * nv;
    mesh.positions.len() == n
        && mesh.normals.len() == n
        && mesh.uvs.len() == n
        && (!list || mesh.indices.len() == (nu - 1) * (nv - 1) * 6)
}

/// Size `mesh` for the grid (a [`sized`] mesh keeps its vertex arrays, to
/// be overwritten, with no zero fill) and split its arrays into blocks of
/// `rows` node rows.
fn blocks(nu: usize, nv: usize, rows: usize, list: bool, mesh: &mut Mesh) -> Vec<Block<'_>> {
    if sized(nu, nv, list, mesh) {
        // Everything else as `Mesh::clear` leaves it (one definition of an
        // empty mesh); a triangle list's indices are overwritten too.
        use std::mem::take;
        let kept = (take(&mut mesh.positions), take(&mut mesh.normals), take(&mut mesh.uvs));
        let indices = list.then(|| take(&mut mesh.indices));
        mesh.clear();
        (mesh.positions, mesh.normals, mesh.uvs) = kept;
        if let Some(indices) = indices {
            mesh.indices = indices;
        }
    } else {
        mesh.clear();
        mesh.positions.resize(nu * nv, Vec3::ZERO);
        mesh.normals.resize(nu * nv, Vec3::ZERO);
        mesh.uvs.resize(nu * nv, Vec2::ZERO);
        if list {
            mesh.indices.resize((nu - 1) * (nv - 1) * 6, 0);
        }
    }
    let mut out = Vec::with_capacity(nu.div_ceil(rows));
    let (mut p, mut n, mut t) = (&mut mesh.positions[..], &mut mesh.normals[..], &mut mesh.uvs[..]);
    let mut ix = &mut mesh.indices[..];
    let mut row0 = 0;
    while row0 < nu {
        let own = rows.min(nu - row0);
        let cells = if list { own.min(nu - 1 - row0) * (nv - 1) * 6 } else { 0 };
        let (pb, pr) = std::mem::take(&mut p).split_at_mut(own * nv);
        let (nb, nr) = std::mem::take(&mut n).split_at_mut(own * nv);
        let (tb, tr) = std::mem::take(&mut t).split_at_mut(own * nv);
        let (ib, ir) = std::mem::take(&mut ix).split_at_mut(cells);
        (p, n, t, ix) = (pr, nr, tr, ir);
        let out_ = Out::Slices { positions: pb, normals: nb, uvs: tb, indices: ib };
        out.push(Block { row0, rows: own, out: out_ });
        row0 += own;
    }
    out
}

/// Lanes of [`convert_row`]: two four-wide `f64` vectors, one eight-wide
/// `f32` vector.
const LANES: usize = 8;

/// A row of points and normals as flat `f64` coordinates converted into
/// `f32` (`points32`, `normals32`, of the same lengths), with whether every
/// converted point coordinate is finite — the point is then finite and
/// within `f32` — and every normal coordinate finite (the checks of
/// `check_points` on the general path), and the points' largest coordinate
/// magnitude (only meaningful when they are finite).
#[expect(clippy::eq_op, reason = "`x - x` is the finiteness test")]
#[expect(clippy::cast_possible_truncation, reason = "the conversion to f32")]
#[inline(always)]
fn convert_row(
    points: &[f64],
    normals: &[f64],
    points32: &mut [f32],
    normals32: &mut [f32],
) -> (bool, f64) {
    // `x - x` is 0 for a finite `x` and NaN otherwise; a NaN survives the
    // sums. An `f64` beyond `f32` converts to an infinity, so the test on
    // a converted point is the test of both. The maximum is taken by a
    // compare, which ignores NaNs; they fail the test.
    let mut fin = [0.0_f32; LANES];
    let mut nfin = [0.0_f64; LANES];
    let mut mag = [0.0_f64; LANES];
    let whole = points.len() / LANES * LANES;
    let (pw, pr) = points.split_at(whole);
    let (nw, nr) = normals.split_at(whole);
    let (p32w, p32r) = points32.split_at_mut(whole);
    let (n32w, n32r) = normals32.split_at_mut(whole);
    let ins = pw.chunks_exact(LANES).zip(nw.chunks_exact(LANES));
    let outs = p32w.chunks_exact_mut(LANES).zip(n32w.chunks_exact_mut(LANES));
    for ((p, n), (p32, n32)) in ins.zip(outs) {
        let (mut a, mut b) = ([0.0_f32; LANES], [0.0_f32; LANES]);
        for i in 0..LANES {
            (a[i], b[i]) = (p[i] as f32, n[i] as f32);
            fin[i] += a[i] - a[i];
            nfin[i] += n[i] - n[i];
            let m = p[i].abs();
            mag[i] = if m > mag[i] { m } else { mag[i] };
        }
        p32.copy_from_slice(&a);
        n32.copy_from_slice(&b);
    }
    for (i, ((&p, &n), (p32, n32))) in pr.iter().zip(nr).zip(p32r.iter_mut().zip(n32r)).enumerate()
    {
        (*p32, *n32) = (p as f32, n as f32);
        fin[i] += *p32 - *p32;
        nfin[i] += n - n;
        mag[i] = if p.abs() > mag[i] { p.abs() } else { mag[i] };
    }
    let finite = fin.iter().all(|&x| x == 0.0) && nfin.iter().all(|&x| x == 0.0);
    (finite, mag.iter().fold(0.0, |m, &x| f64::max(m, x)))
}

/// The largest coordinate difference between the points `probes(n)` of a
/// line of `n` points (`at(k)` the `k`-th), a lower bound of the extent of
/// the line's box.
fn probe_extent(n: usize, at: impl Fn(usize) -> DVec3) -> f64 {
    let [a, b, c] = probes(n).map(at);
    (a.max(b).max(c) - a.min(b).min(c)).max_element()
}

/// [`convert_row`] as a [`Kernel`]: four-wide conversions and compares on
/// the AVX2 path (it multiplies nothing, so both paths give the same bits).
struct ConvertRow<'a> {
    points: &'a [f64],
    normals: &'a [f64],
    points32: &'a mut [f32],
    normals32: &'a mut [f32],
}

impl Kernel for ConvertRow<'_> {
    type Output = (bool, f64);

    #[inline(always)]
    fn run<M: Madd>(self) -> Self::Output {
        convert_row(self.points, self.normals, self.points32, self.normals32)
    }
}

/// Sample, check, measure, convert and index one block.
fn run<S: Surface + ?Sized>(s: &S, g: &Grid<'_>, mut b: Block<'_>, buf: &mut Buffers) -> BlockScan {
    let (nu, nv) = (g.us.len(), g.vs.len());
    let cells = b.rows.min(nu - 1 - b.row0);
    // The next block's first row too, when the last cell row is measured.
    let measured = |r: usize| g.stride > 0 && (b.row0 + r).is_multiple_of(g.stride);
    let next = usize::from(cells == b.rows && measured(cells - 1));
    let sampled = &g.us[b.row0..b.row0 + b.rows + next];
    s.sample_grid(sampled, g.vs, &mut buf.points, &mut buf.normals);
    let mut out = BlockScan {
        magnitude: 1e-300,
        deviation: 0.0,
        evaluations: buf.points.len() as u64,
        error: None,
        row_extent: f64::INFINITY,
        probes: Vec::new(),
    };
    let own = b.rows * nv;
    for (r, row) in buf.points[..own].chunks_exact(nv).enumerate() {
        let nrow = &buf.normals[r * nv..(r + 1) * nv];
        let (finite, mag) = b.out.row(g.level, (row, nrow), g.tex_u[b.row0 + r], &g.tex_v);
        if !finite {
            let bad = |(p, n): (&DVec3, &DVec3)| {
                !(p.is_finite() && n.is_finite() && p.as_vec3().is_finite())
            };
            let c = row.iter().zip(nrow).position(bad).unwrap_or(0);
            let (u, v, p, n) = (g.us[b.row0 + r], g.vs[c], row[c], nrow[c]);
            out.error = Some(if p.is_finite() && n.is_finite() {
                MeshError::OutsideF32 { u, v, point: p.to_array() }
            } else {
                MeshError::SurfaceNotFinite { u, v }
            });
            return out;
        }
        out.magnitude = out.magnitude.max(mag);
        if r < cells {
            b.out.cells(r, b.row0, nv, &g.cells);
        }
        if g.weld {
            out.row_extent = out.row_extent.min(probe_extent(nv, |k| row[k]));
            if probes(nu).contains(&(b.row0 + r)) {
                out.probes.push(row.to_vec());
            }
        }
    }
    if cells > 0 && g.stride > 0 {
        let lines = MeasureLines::new(sampled, g.vs);
        let bands: Vec<(usize, usize)> = if g.stride == 1 {
            vec![(0, cells)]
        } else {
            (0..cells).filter(|&r| measured(r)).map(|r| (r, r + 1)).collect()
        };
        for rows in bands {
            let (w, e) = band(s, sampled, g.vs, &buf.points, &lines, rows, &mut buf.band, None);
            out.deviation = f64::max(out.deviation, w);
            out.evaluations += e;
        }
    }
    out
}

/// The blocks' findings as one [`Scan`], or the first error in grid order.
///
/// `build_mesh` welds a row (column) whose points are all within
/// `eps = 10⁻¹² · max(magnitude, 1)` of its first. Such a line's box has
/// an extent (largest coordinate difference) of at most `2·eps`; a line
/// whose extent is above `4·eps` has a point more than `2·eps` from the
/// first, which no rounding of the distance brings within `eps`. So only
/// lines of extent up to `4·eps` may weld, and those send the tessellation
/// to the general path, which decides exactly. A line is bounded by its
/// three [`probes`] only, whose extent is at most the line's: every line
/// that may weld is caught, and one whose probes alone lie within `4·eps`
/// goes to the general path too (which then merely samples the grid again).
/// So the check costs three points a line, not a pass over the grid.
fn finish(scans: Vec<BlockScan>, weld: bool) -> Result<Scan, MeshError> {
    let mut scan = Scan { deviation: 0.0, evaluations: 0, collapsed: false };
    let (mut magnitude, mut row_extent) = (1e-300_f64, f64::INFINITY);
    let (mut col_lo, mut col_hi): (Vec<DVec3>, Vec<DVec3>) = (Vec::new(), Vec::new());
    for b in scans {
        if let Some(e) = b.error {
            return Err(e);
        }
        scan.deviation = f64::max(scan.deviation, b.deviation);
        scan.evaluations += b.evaluations;
        magnitude = magnitude.max(b.magnitude);
        row_extent = row_extent.min(b.row_extent);
        for row in b.probes {
            if col_lo.is_empty() {
                (col_lo, col_hi) = (row.clone(), row);
            } else {
                col_lo.iter_mut().zip(&row).for_each(|(m, &x)| *m = m.min(x));
                col_hi.iter_mut().zip(&row).for_each(|(m, &x)| *m = m.max(x));
            }
        }
    }
    if weld {
        let eps = 1e-12 * magnitude.max(1.0);
        let col_extent = col_lo.iter().zip(&col_hi).map(|(&l, &h)| (h - l).max_element());
        scan.collapsed =
            row_extent <= 4.0 * eps || col_extent.fold(f64::INFINITY, f64::min) <= 4.0 * eps;
    }
    Ok(scan)
}

/// The shared inputs of the blocks. The node count is at most `u32::MAX`
/// (`Budget::admit` refuses larger grids before they are sampled), so node
/// indices fit `u32`.
fn grid<'a, S: Surface + ?Sized>(
    s: &S,
    us: &'a [f64],
    vs: &'a [f64],
    stride: usize,
    weld: bool,
) -> Grid<'a> {
    let dom = s.domain();
    let (du, dv) = (dom.u.1 - dom.u.0, dom.v.1 - dom.v.0);
    Grid {
        us,
        vs,
        stride,
        weld,
        level: crate::simd::level(),
        tex_u: us.iter().map(|&u| tex((u - dom.u.0) / du)).collect(),
        tex_v: vs.iter().map(|&v| tex((v - dom.v.0) / dv)).collect(),
        cells: (0..vs.len() - 1)
            .flat_map(|c| {
                #[expect(clippy::cast_possible_truncation, reason = "c + 1 < nv ≤ u32::MAX")]
                let (r0, r1, c) = (0, vs.len() as u32, c as u32);
                [r0 + c, r1 + c, r0 + c + 1, r0 + c + 1, r1 + c, r1 + c + 1]
            })
            .collect(),
    }
}

/// Node rows of a block of the serial pass: [`band_rows`], whose bands the
/// deviation measurement shares, or without a deviation four times as many:
/// each block's grid call computes the v basis functions anew, and on long
/// rows the buffers are in the last-level cache either way (2-3 % on a
/// 1000 × 1000 grid; bands of 16 rows, within the second-level cache, were
/// slower). The buffers hold at most four bands' samples, or one row.
fn block_rows(nv: usize, stride: usize) -> usize {
    if stride == 0 {
        (4 * BAND_SAMPLES / nv.max(1)).clamp(1, 4 * MEASURE_BAND)
    } else {
        band_rows(nv)
    }
}

/// The fused pass on this thread: the deviation on every `stride`-th cell
/// row (none for 0), the mesh written as a triangle list when `list`
/// (otherwise its vertex arrays only).
pub(super) fn uniform<S: Surface + ?Sized>(
    s: &S,
    (us, vs): (&[f64], &[f64]),
    stride: usize,
    weld: bool,
    list: bool,
    mesh: &mut Mesh,
) -> Result<Scan, MeshError> {
    let g = grid(s, us, vs, stride, weld);
    let mut buf = Buffers::default();
    let mut scans = Vec::new();
    let (nu, nv) = (us.len(), vs.len());
    let rows = block_rows(nv, stride);
    let mut run_until_error = |b: Block<'_>| {
        let scan = run(s, &g, b, &mut buf);
        let failed = scan.error.is_some();
        scans.push(scan);
        !failed
    };
    if sized(nu, nv, list, mesh) {
        // A reused mesh of this grid: overwritten in place.
        let _ = blocks(nu, nv, rows, list, mesh).into_iter().all(&mut run_until_error);
    } else {
        mesh.clear();
        mesh.positions.reserve(nu * nv);
        mesh.normals.reserve(nu * nv);
        mesh.uvs.reserve(nu * nv);
        if list {
            mesh.indices.reserve((nu - 1) * (nv - 1) * 6);
        }
        let mut row0 = 0;
        while row0 < nu {
            let own = rows.min(nu - row0);
            let b = Block { row0, rows: own, out: Out::Append { mesh: &mut *mesh, list } };
            if !run_until_error(b) {
                break;
            }
            row0 += own;
        }
    }
    finish(scans, weld)
}

/// [`uniform`] with the blocks shared out across rayon's pool: the same
/// mesh and findings.
#[cfg(feature = "rayon")]
pub(super) fn par_uniform<S: Surface + Sync + ?Sized>(
    s: &S,
    (us, vs): (&[f64], &[f64]),
    stride: usize,
    weld: bool,
    list: bool,
    mesh: &mut Mesh,
) -> Result<Scan, MeshError> {
    use rayon::prelude::*;
    let g = grid(s, us, vs, stride, weld);
    let (nu, nv) = (us.len(), vs.len());
    let scans: Vec<BlockScan> = blocks(nu, nv, band_rows(nv), list, mesh)
        .into_par_iter()
        .map_init(Buffers::default, |buf, b| run(s, &g, b, buf))
        .collect();
    finish(scans, weld)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A finite `f64` of at least this magnitude rounds to an infinite
    /// `f32`: `f32::MAX` plus half its unit in the last place (to nearest,
    /// ties to even, and `f32::MAX`'s significand is odd).
    const F32_OVERFLOW: f64 = f32::MAX as f64 + (1u128 << 103) as f64;

    #[test]
    fn f32_overflow_is_where_f32_rounds_to_infinity() {
        #[expect(clippy::cast_possible_truncation, reason = "the rounding under test")]
        let to32 = |x: f64| x as f32;
        assert!(to32(F32_OVERFLOW).is_infinite());
        let below = f64::from_bits(F32_OVERFLOW.to_bits() - 1);
        assert_eq!(to32(below), f32::MAX);
        assert!(to32(-below).is_finite() && to32(-F32_OVERFLOW).is_infinite());
    }

    #[test]
    fn convert_row_converts_and_finds_the_magnitude_and_what_is_not_finite() {
        let below = f64::from_bits(F32_OVERFLOW.to_bits() - 1);
        let convert = |p: &[f64], n: &[f64]| {
            let (mut p32, mut n32) = (vec![0.0; p.len()], vec![0.0; n.len()]);
            let r = convert_row(p, n, &mut p32, &mut n32);
            (r, p32, n32)
        };
        for n in [1, 4, 5, 9] {
            let mut pts: Vec<f64> = (0..3 * n).map(|i| (i as f64 * 0.7).sin() * 3.0).collect();
            // The largest magnitude that still converts to a finite f32.
            pts[3 * n - 2] = -below;
            let nrm: Vec<f64> = (0..3 * n).map(|i| (i as f64 * 0.3).cos()).collect();
            let ((finite, mag), p32, n32) = convert(&pts, &nrm);
            assert!(finite);
            assert_eq!(mag, below);
            for (k, (&a, &b)) in pts.iter().zip(&nrm).enumerate() {
                #[expect(clippy::cast_possible_truncation, reason = "the conversion under test")]
                let (a32, b32) = (a as f32, b as f32);
                assert_eq!((p32[k], n32[k]), (a32, b32));
            }
            for k in 0..3 * n {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, F32_OVERFLOW, -F32_OVERFLOW]
                {
                    let mut p = pts.clone();
                    p[k] = bad;
                    assert!(!convert(&p, &nrm).0 .0, "point coordinate {k} = {bad}");
                    let mut m = nrm.clone();
                    m[k] = bad;
                    // A finite normal passes, as on the general path (which
                    // checks normals for finiteness only).
                    let finite_normal = bad.is_finite();
                    assert_eq!(
                        convert(&pts, &m).0 .0,
                        finite_normal,
                        "normal coordinate {k} = {bad}"
                    );
                }
            }
        }
    }
}
