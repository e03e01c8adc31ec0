//! The FFT ocean (Tessendorf 2001): [`Ocean::set_time`] and the
//! [`WaterMesh`] update from it, ours only (no peer crate has the model).
//!
//! * `water-ocean/frame 256`: one frame of a 256 × 256 patch (64 × 64 in a
//!   quick run), single-threaded: the spectrum `h̃(k, t)` (one phase per
//!   bin), then heights, both slopes, the choppy displacement and the three
//!   displacement derivatives (eight real fields) as four complex 2-D
//!   inverse FFTs, two real fields packed per transform, and the Jacobian.
//!   The hand count is the FFTs' alone, `4 × 5 N² log₂(N²)` flops (the
//!   usual `5 M log₂ M` of a radix-2 complex FFT of `M = N²` points):
//!   2.10 × 10⁷ at N = 256. The spectrum fill (≈ 40 flops per bin) and the
//!   unpacking are left out of the bound, so the distance to it is an upper
//!   estimate of the FFT's own.
//! * `water-ocean/mesh 256`: [`WaterMesh::update`] of a 256 × 256 mesh
//!   from the patch (bilinear on the periodic grid, normals from the
//!   interpolated partials).
//!
//! Setup checks the frame: the height transform is real to 1e-6 of the
//! significant wave height, and the Jacobian averages to 1.

use crate::harness::{BenchError, Case, Config};
use armature::sim::water::{Ocean, OceanOptions, WaterMesh};
use std::cell::RefCell;
use std::hint::black_box;
use std::rc::Rc;

/// Frames per timed batch.
const FRAMES: usize = 8;

/// `4 × 5 N² log₂(N²)`: the four packed complex 2-D FFTs of one frame.
fn fft_flops(n: usize) -> f64 {
    let m = (n * n) as f64;
    4.0 * 5.0 * m * m.log2()
}

/// The cases of the area; see the [module docs](self).
///
/// # Errors
/// [`BenchError::Setup`] when the ocean cannot be built or its frame fails
/// its checks.
pub fn cases(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    let n = if cfg.quick { 64 } else { 256 };
    let options = OceanOptions { size: n, length: 200.0, ..OceanOptions::DEFAULT };
    let mut ocean = Ocean::new(&options).map_err(|e| BenchError::Setup(format!("ocean: {e}")))?;
    ocean.set_time(10.0);
    let (im, hs) = (ocean.max_imaginary(), ocean.height_scale());
    let j = ocean.jacobian();
    let mean_j = j.iter().map(|&x| f64::from(x)).sum::<f64>() / j.len() as f64;
    let min_j = j.iter().fold(f32::INFINITY, |m, &x| m.min(x));
    if !(hs > 0.0 && im <= 1e-6 * hs && (mean_j - 1.0).abs() < 1e-4) {
        return Err(BenchError::Setup(format!(
            "water-ocean: max |Im h| {im} vs Hs {hs}, mean J {mean_j}"
        )));
    }
    let measured = format!(
        "{n}×{n} over 200 m, 12 m/s: Hs {hs:.3} m, max |Im h| {im:.1e} m, mean J − 1 {:.1e}, \
         min J {min_j:.3}",
        mean_j - 1.0
    );
    println!("water-ocean: {measured}");

    let ocean = Rc::new(RefCell::new(ocean));
    let frame = Case {
        name: format!("water-ocean/frame {}", if cfg.quick { 64 } else { 256 }),
        note: format!(
            "{n}×{n} Ocean::set_time, single-threaded: h̃(k,t), 8 real fields by 4 packed complex \
             2-D inverse FFTs, Jacobian; bound = 4·5·N²·log₂N² FFT flops only"
        ),
        evals: FRAMES,
        ours: {
            let o = Rc::clone(&ocean);
            let mut t = 10.0f32;
            Box::new(move || {
                let mut o = o.borrow_mut();
                for _ in 0..FRAMES {
                    t += 1.0 / 60.0;
                    o.set_time(t);
                }
                black_box(o.heights()[n * n - 1]);
            })
        },
        peer: None,
        flops: Some(fft_flops(n)),
        measured: Some(measured.clone()),
    };
    let mut mesh =
        WaterMesh::new(n, n).map_err(|e| BenchError::Setup(format!("water mesh: {e}")))?;
    let update = Case {
        name: format!("water-ocean/mesh {}", if cfg.quick { 64 } else { 256 }),
        note: format!("WaterMesh::update of a {n}×{n} mesh from the ocean patch"),
        evals: 1,
        ours: {
            let o = Rc::clone(&ocean);
            Box::new(move || {
                let o = o.borrow();
                mesh.update(&*o);
                black_box(mesh.mesh().positions[n * n - 1]);
            })
        },
        peer: None,
        flops: None,
        measured: Some(measured),
    };
    Ok(vec![frame, update])
}
