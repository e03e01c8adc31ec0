//! The gallery's water: the example scenes of `examples/water/` (a pond
//! with pebbles, a storm building on the open sea, a Gerstner swell, a
//! wave breaking on a beach), each baked by [`crate::sim_water::bake`]
//! exactly as `armature sim NAME.json -o NAME.glb --seconds S --fps 30`
//! bakes it, written as its description, an animated `.glb` and a PNG of
//! the last frame; and two plots: the pond's ring radius against time with
//! the line `r = r₀ + c·t`, and the flume's wave profile at several times
//! as the wave climbs the slope and steepens.

use crate::error::CliError;
use crate::export::GALLERY_FORMAT;
use crate::gallery::BakedEntry;
use crate::plot::{Figure, LegendKey, Marker, Plot, Shape, Stroke, GREY, INK, SERIES};
use crate::sim_water::{self, WaterBaked};
use armature::desc::water::{WaterDescription, WaterModelDescription};
use armature::sim::water::{Boundary, WaveGrid, WaveGridOptions};
use armature::surface::Surface;
use std::path::Path;

/// Frames per second.
pub(crate) const FPS: f64 = 30.0;

/// The pieces, in gallery order.
pub(crate) const ENTRIES: [BakedEntry; 4] = [
    BakedEntry {
        name: "water-pond",
        title: "A pond with pebbles",
        caption: "Chapter 21's coupled oscillators: a 128 × 128 height-field wave equation \
                  (c = 1 m/s) with an absorbing sponge at the banks; four pebbles dropped at \
                  0, 0.7, 1.5 and 2.2 s make rings that cross and pass through each other.",
        file: include_str!("../../../examples/water/pond.json"),
        seconds: 3.0,
    },
    BakedEntry {
        name: "water-storm",
        title: "A storm building on the open sea",
        caption: "The Tessendorf FFT ocean on a 128² periodic patch, 40 m across: a Phillips \
                  spectrum whose wind grows from 3 to 11 m/s between 0.5 and 3 s over the same \
                  random sea (the highest crest from 0.19 m to about 1.6 m), with choppy \
                  horizontal displacement.",
        file: include_str!("../../../examples/water/storm.json"),
        seconds: 4.0,
    },
    BakedEntry {
        name: "water-swell",
        title: "Gerstner swell",
        caption: "Four trochoidal waves (steepness Σ Qᵢ·kᵢ·Aᵢ below 1, so no loops): the \
                  horizontal displacement sharpens the crests and flattens the troughs that \
                  sums of sines cannot.",
        file: include_str!("../../../examples/water/swell.json"),
        seconds: 4.0,
    },
    BakedEntry {
        name: "water-beach",
        title: "A wave breaking on a beach",
        caption: "Shallow-water equations on 160 × 40 cells of 10 cm over a beach rising at \
                  8 % from 60 cm of water: a paddle at the deep end makes 2 s waves that slow as \
                  the water shoals, steepen, and run up and down the dry sand (wet and dry \
                  cells).",
        file: include_str!("../../../examples/water/beach.json"),
        seconds: 6.0,
    },
];

/// The flume of the profile plot.
const FLUME: &str = include_str!("../../../examples/water/flume.json");

/// Every file the water section writes, relative to the gallery folder.
pub(crate) fn output_names() -> Vec<String> {
    let mut names = Vec::new();
    for e in &ENTRIES {
        let n = e.name;
        names.extend([format!("{n}.json"), format!("{n}.{GALLERY_FORMAT}"), format!("{n}.png")]);
    }
    names.extend(["water-rings.svg".to_owned(), "water-flume.svg".to_owned()]);
    names
}

fn gallery_error(name: &str, message: String) -> CliError {
    CliError::Gallery { name: name.to_owned(), message }
}

/// Bake one piece.
///
/// # Errors
/// [`CliError::Gallery`] when its description does not build (a bug).
pub(crate) fn bake(e: &BakedEntry) -> Result<WaterBaked, CliError> {
    let d: WaterDescription =
        serde_json::from_str(e.file).map_err(|err| gallery_error(e.name, err.to_string()))?;
    let scene = d.build().map_err(|err| gallery_error(e.name, err.to_string()))?;
    let frames = crate::sim_cmd::frames(e.seconds, FPS)?;
    sim_water::bake(Path::new(e.name), e.name, scene, frames, FPS, &mut || {})
}

/// The ring of one pebble: front radius against time, and the speed
/// fitted by least squares.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Rings {
    /// `(t, r)` per frame.
    pub samples: Vec<[f64; 2]>,
    /// The wave speed of the grid (m/s).
    pub speed: f64,
    /// The fitted slope dr/dt (m/s).
    pub fitted: f64,
    /// The fitted intercept (m).
    pub intercept: f64,
}

/// One pebble in a still pond: the radius of the front (the farthest point
/// along the axes whose |height| is above 2 % of the largest), frame by
/// frame, until just before it reaches the banks.
///
/// # Errors
/// [`CliError::Gallery`] if the grid does not build or step (a bug).
pub(crate) fn rings() -> Result<Rings, CliError> {
    let err = |e: armature::SimError| gallery_error("water-rings", e.to_string());
    let n = 241;
    let h = 0.025_f32;
    let half = h * (n - 1) as f32 / 2.0;
    let speed = 1.0_f32;
    let options = WaveGridOptions {
        cells: [n, n],
        spacing: h,
        origin: [-half, -half],
        speed,
        damping: 0.0,
        boundary: Boundary::Reflecting,
    };
    let mut grid = WaveGrid::new(&options).map_err(err)?;
    grid.disturb(0.0, 0.0, 0.1, -1.0).map_err(err)?;
    let dt = (1.0 / FPS) as f32;
    let mut samples = Vec::new();
    let centre = n / 2;
    for k in 1..=((0.8 * f64::from(half) / f64::from(speed) * FPS) as usize) {
        grid.step(dt).map_err(err)?;
        let u = grid.heights();
        let peak = u.iter().fold(0.0_f32, |m, v| m.max(v.abs()));
        let threshold = 0.02 * peak;
        let mut sum = 0.0;
        for (di, dj) in [(1_isize, 0_isize), (-1, 0), (0, 1), (0, -1)] {
            let mut far = 0;
            for s in 0..=centre {
                let i = (centre as isize + di * s as isize) as usize;
                let j = (centre as isize + dj * s as isize) as usize;
                if u[j * n + i].abs() > threshold {
                    far = s;
                }
            }
            sum += far as f64 * f64::from(h);
        }
        samples.push([k as f64 / FPS, sum / 4.0]);
    }
    let m = samples.len() as f64;
    let (sx, sy) = samples.iter().fold((0.0, 0.0), |(a, b), p| (a + p[0], b + p[1]));
    let (mx, my) = (sx / m, sy / m);
    let (sxy, sxx) = samples
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + (p[0] - mx) * (p[1] - my), b + (p[0] - mx).powi(2)));
    let fitted = sxy / sxx;
    Ok(Rings { samples, speed: f64::from(speed), fitted, intercept: my - fitted * mx })
}

/// The ring plot.
#[must_use]
pub(crate) fn rings_plot(r: &Rings) -> String {
    let mut p = Plot::new(&format!(
        "ring radius of one pebble: fitted speed {:.3} m/s against c = {} m/s",
        r.fitted, r.speed
    ))
    .x_label("time (s)")
    .y_label("front radius (m)");
    let marker = Marker::new(Shape::Circle, 4.0, SERIES[1]);
    p.points(&r.samples, marker.clone());
    let (t0, t1) = (0.0, r.samples.last().map_or(1.0, |s| s[0]));
    let line = Stroke::dashed(INK, 1.4, "6 4");
    p.polyline(&[[t0, r.intercept], [t1, r.intercept + r.speed * t1]], line.clone());
    p.legend("measured front (2 % of the peak height)", LegendKey::Marker(marker));
    p.legend("r = r₀ + c·t", LegendKey::Line(line));
    let mut figure = Figure::new(crate::gallery_surfaces::PICTURE.0 as f64)
        .title("Coupled oscillators: rings spread at the wave speed");
    figure.panel(p, 360.0);
    figure.to_svg()
}

/// The flume's free surface `η(x)` at several times, and its bed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Profiles {
    /// `(time, [(x, η)])`.
    pub curves: Vec<(f64, Vec<[f64; 2]>)>,
    /// `[(x, bed)]`.
    pub bed: Vec<[f64; 2]>,
}

/// Step the flume and sample its surface along x at 0, 1, …, 4 s.
///
/// # Errors
/// [`CliError::Gallery`] if the flume does not build or step (a bug).
pub(crate) fn profiles() -> Result<Profiles, CliError> {
    let err = |e: String| gallery_error("water-flume", e);
    let d: WaterDescription = serde_json::from_str(FLUME).map_err(|e| err(e.to_string()))?;
    let WaterModelDescription::Shallow { bed, .. } = &d.model else {
        return Err(err("the flume is not shallow water".into()));
    };
    let bed = *bed;
    let mut scene = d.build().map_err(|e| err(e.to_string()))?;
    let samples = 400;
    let dt = (1.0 / FPS) as f32;
    let mut curves = Vec::new();
    let mut bed_line = Vec::new();
    for second in 0..=4 {
        while scene.time() + 1e-9 < f64::from(second) {
            scene.step(dt).map_err(|e| err(e.to_string()))?;
        }
        let s = scene.surface();
        let mut curve = Vec::with_capacity(samples);
        for i in 0..samples {
            let v = i as f64 / (samples - 1) as f64;
            let p = s.point(0.5, v);
            curve.push([p.x, p.y]);
            if second == 0 {
                bed_line.push([p.x, bed.height(p.x)]);
            }
        }
        curves.push((scene.time(), curve));
    }
    Ok(Profiles { curves, bed: bed_line })
}

/// The flume plot.
#[must_use]
pub(crate) fn profiles_plot(p: &Profiles) -> String {
    let mut plot =
        Plot::new("a solitary hump running up a 5 % slope: it slows and its front steepens")
            .x_label("x (m)")
            .y_label("height (m)");
    let bed = Stroke::solid(GREY, 2.0);
    plot.polyline(&p.bed, bed.clone());
    plot.legend("bed", LegendKey::Line(bed));
    for (k, (t, curve)) in p.curves.iter().enumerate() {
        let stroke = Stroke::solid(crate::plot::palette(k), 1.6);
        plot.polyline(curve, stroke.clone());
        plot.legend(&format!("t = {t:.0} s"), LegendKey::Line(stroke));
    }
    let mut figure = Figure::new(crate::gallery_surfaces::PICTURE.0 as f64)
        .title("Shallow water: a wave entering shallow water slows and steepens");
    figure.panel(plot, 360.0);
    figure.to_svg()
}

/// Bake and write every piece into `out`; returns the index section.
///
/// # Errors
/// [`CliError::Write`] when a file cannot be written, [`CliError::Gallery`]
/// when a piece does not bake.
pub(crate) fn write(out: &Path) -> Result<String, CliError> {
    use std::fmt::Write as _;
    let esc = crate::plot::escape;
    let bar = crate::progress::bar(ENTRIES.len() as u64 + 2, "water");
    let werr = |path: &Path, source| CliError::Write { what: path.display().to_string(), source };
    let mut s = String::from(
        "<h1 id=\"water\">Water</h1>\n<p class=\"lead\">Chapter 21's levels of water and the \
         three past it, each exactly what <code>armature sim NAME.json -o NAME.glb</code> \
         writes (morph-target animations); the pictures show the last frame.</p>\n<main>\n",
    );
    for e in &ENTRIES {
        bar.set_message(e.name);
        let baked = bake(e)?;
        let json_path = out.join(format!("{}.json", e.name));
        crate::export::write_file(&json_path, e.file.as_bytes())?;
        println!("{}", json_path.display());
        let glb = out.join(format!("{}.{GALLERY_FORMAT}", e.name));
        crate::export::save_scene(&glb, &sim_water::scene(e.name, &baked, true), true)?;
        println!("{}", glb.display());
        let png = out.join(format!("{}.png", e.name));
        sim_water::picture(&baked).save_png(&png).map_err(|err| werr(&png, err))?;
        println!("{}", png.display());
        let _ = write!(
            s,
            r#"<figure id="{name}">
<a href="{name}.png"><img src="{name}.png" alt="{title}" width="{w}" height="{h}"></a>
<figcaption><h2>{title}</h2>{caption}<div class="files">{model}, {c} cells, {f} frames at {fps} fps, {v} vertices. Files: <a href="{name}.json"><code>{name}.json</code></a>, <a href="{name}.{GALLERY_FORMAT}"><code>{name}.{GALLERY_FORMAT}</code></a>, <a href="{name}.png"><code>{name}.png</code></a></div></figcaption>
</figure>
"#,
            name = esc(e.name),
            title = esc(e.title),
            caption = esc(e.caption),
            w = crate::gallery_surfaces::PICTURE.0,
            h = crate::gallery_surfaces::PICTURE.1,
            model = baked.report.model,
            c = baked.report.cells,
            f = baked.report.time.len(),
            fps = FPS,
            v = baked.last.vertex_count(),
        );
        bar.inc(1);
    }
    let r = rings()?;
    let svg = out.join("water-rings.svg");
    crate::export::write_file(&svg, rings_plot(&r).as_bytes())?;
    println!("{}", svg.display());
    bar.inc(1);
    let p = profiles()?;
    let svg = out.join("water-flume.svg");
    crate::export::write_file(&svg, profiles_plot(&p).as_bytes())?;
    println!("{}", svg.display());
    bar.inc(1);
    let _ = write!(
        s,
        r#"<figure id="water-rings"><a href="water-rings.svg"><img src="water-rings.svg" alt="ring radius against time"></a><figcaption><h2>Rings spread at c</h2>One pebble in a still 6 m pond (241², c = 1 m/s): the front's radius frame by frame, fitted at {fit:.3} m/s.</figcaption></figure>
<figure id="water-flume"><a href="water-flume.svg"><img src="water-flume.svg" alt="flume profiles"></a><figcaption><h2>A wave shoaling in a flume</h2>The 1-D shallow-water flume of <code>examples/water/flume.json</code>: a 12 cm hump on 50 cm of water climbs a 5 % slope; the profiles at whole seconds show it slow down and its front steepen before it runs up the beach.</figcaption></figure>
"#,
        fit = r.fitted
    );
    bar.finish_and_clear();
    s.push_str("</main>\n");
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_piece_parses_and_builds() {
        for e in &ENTRIES {
            let d: WaterDescription = serde_json::from_str(e.file).unwrap();
            let scene = d.build().unwrap_or_else(|err| panic!("{}: {err}", e.name));
            assert!(scene.cells() > 0, "{}", e.name);
        }
    }

    #[test]
    fn the_rings_spread_at_the_wave_speed() {
        let r = rings().unwrap();
        eprintln!("fitted ring speed {} m/s (c = {})", r.fitted, r.speed);
        assert!((r.fitted / r.speed - 1.0).abs() < 0.03, "{}", r.fitted);
        let svg = rings_plot(&r);
        assert!(svg.starts_with("<svg") && !svg.contains("NaN"));
    }

    #[test]
    fn the_flume_plot_draws_the_bed_and_five_profiles() {
        let p = profiles().unwrap();
        assert_eq!(p.curves.len(), 5);
        let svg = profiles_plot(&p);
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        assert_eq!(svg.matches("<path").count(), 6, "{svg}");
    }
}
