//! The gallery's simulations: the example scenes of `examples/sim/` (a
//! cloth draped over a ball, a flag in gusting wind, a rope between two
//! pins, hair on a swaying head), each baked by [`crate::sim_cmd::bake`]
//! exactly as `armature sim FILE -o NAME.glb --seconds 3 --fps 30` bakes
//! it, written as its description, an animated `.glb` and a PNG of the last
//! frame, and for the drape an SVG plot of peak stretch and energy over
//! time.

use crate::error::CliError;
use crate::export::GALLERY_FORMAT;
use crate::plot::{Figure, LegendKey, Plot, Stroke, SERIES};
use crate::sim_cmd::{self, Baked, Report};
use armature::desc::SimDescription;
use std::path::Path;

/// Seconds simulated per piece.
pub(crate) const SECONDS: f64 = 3.0;
/// Frames per second.
pub(crate) const FPS: f64 = 30.0;

/// One simulation of the gallery.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SimEntry {
    /// File stem.
    pub name: &'static str,
    /// Heading in the index.
    pub title: &'static str,
    /// What to look at.
    pub caption: &'static str,
    /// The description (the example file's text).
    pub file: &'static str,
    /// Whether an SVG plot of stretch and energy goes with it.
    pub plot: bool,
}

/// The pieces, in gallery order.
pub(crate) const ENTRIES: [SimEntry; 4] = [
    SimEntry {
        name: "sim-drape",
        title: "Cloth draped over a ball",
        caption: "A 32 × 32 cotton cloth dropped onto a sphere collider with friction, a floor \
                  below: warp and weft nearly inextensible, the bias and bending soft, so it folds \
                  at the ball's rim. The plot shows the peak stretch of the threads and of the bias \
                  and the energy over the three seconds.",
        file: include_str!("../../../examples/sim/drape.json"),
        plot: true,
    },
    SimEntry {
        name: "sim-flag",
        title: "Flag in gusting wind",
        caption: "A flag pinned along its left edge, in a 7 m/s wind with seeded gusts of up to \
                  3 m/s per axis every 0.6 s: per-triangle drag and lift.",
        file: include_str!("../../../examples/sim/flag.json"),
        plot: false,
    },
    SimEntry {
        name: "sim-rope",
        title: "Rope between two pins",
        caption: "A rope sampled from a Bezier arc at equal arc length, pinned at both ends: it \
                  falls, swings, and at 1.5 s its middle is dragged aside by a capped spring (2 N) \
                  and let go at 2.2 s. Drawn as a six-sided tube.",
        file: include_str!("../../../examples/sim/rope.json"),
        plot: false,
    },
    SimEntry {
        name: "sim-hair",
        title: "Hair on a swaying head",
        caption: "64 strands grown along the normals of a sphere's upper half; the head sways \
                  sideways with a 1.5 s period, the roots follow it, and the strands (with a \
                  sphere collider moving with the head) trail behind.",
        file: include_str!("../../../examples/sim/hair.json"),
        plot: false,
    },
];

/// Every file the simulations write, relative to the gallery folder.
pub(crate) fn output_names() -> Vec<String> {
    let mut names = Vec::new();
    for e in &ENTRIES {
        let n = e.name;
        names.extend([format!("{n}.json"), format!("{n}.{GALLERY_FORMAT}"), format!("{n}.png")]);
        if e.plot {
            names.push(format!("{n}.svg"));
        }
    }
    names
}

fn gallery_error(name: &str, message: String) -> CliError {
    CliError::Gallery { name: name.to_owned(), message }
}

/// Bake one piece.
///
/// # Errors
/// [`CliError::Gallery`] when its description does not build (a bug).
pub(crate) fn bake(e: &SimEntry) -> Result<Baked, CliError> {
    let d: SimDescription =
        serde_json::from_str(e.file).map_err(|err| gallery_error(e.name, err.to_string()))?;
    let sim = d.build().map_err(|err| gallery_error(e.name, err.to_string()))?;
    let frames = sim_cmd::frames(SECONDS, FPS)?;
    sim_cmd::bake(Path::new(e.name), e.name, sim, frames, FPS, &mut || {})
}

/// The drape's plot: peak stretch (threads and bias) and energy against time.
#[must_use]
pub(crate) fn plot(title: &str, r: &Report) -> String {
    let series =
        |ys: &[f64]| -> Vec<[f64; 2]> { r.time.iter().zip(ys).map(|(&t, &y)| [t, y]).collect() };
    let percent = |v: &[f32]| -> Vec<f64> { v.iter().map(|&s| 100.0 * f64::from(s)).collect() };
    let bias: Vec<f32> = r.peak_bias_stretch.iter().map(|s| s.unwrap_or(0.0)).collect();
    let mut stretch = Plot::new(&format!("{title}: peak stretch (length / rest − 1)"))
        .x_label("time (s)")
        .y_label("stretch (%)");
    let warp = Stroke::solid(SERIES[0], 1.8);
    let shear = Stroke::solid(SERIES[1], 1.8);
    stretch.polyline(&series(&percent(&r.peak_stretch)), warp.clone());
    stretch.polyline(&series(&percent(&bias)), shear.clone());
    stretch.legend("warp and weft", LegendKey::Line(warp));
    stretch.legend("bias", LegendKey::Line(shear));
    let mut energy = Plot::new("energy: total (kinetic + gravitational + elastic) and mechanical")
        .x_label("time (s)")
        .y_label("energy (J)");
    let total = Stroke::solid(SERIES[2], 1.8);
    energy.polyline(&series(&r.total), total.clone());
    energy.legend("total", LegendKey::Line(total));
    let mechanical: Vec<f64> = r.kinetic.iter().zip(&r.potential).map(|(k, p)| k + p).collect();
    let mut parts = Plot::new("kinetic + gravitational (zero at the origin)")
        .x_label("time (s)")
        .y_label("energy (J)");
    let mech = Stroke::solid(SERIES[3], 1.8);
    parts.polyline(&series(&mechanical), mech.clone());
    parts.legend("kinetic + gravitational", LegendKey::Line(mech));
    let mut figure = Figure::new(crate::gallery_surfaces::PICTURE.0 as f64).title(title);
    figure.panel(stretch, 260.0).panel(energy, 220.0).panel(parts, 220.0);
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
    let bar = crate::progress::bar(ENTRIES.len() as u64, "simulations");
    let werr = |path: &Path, source| CliError::Write { what: path.display().to_string(), source };
    let mut s = String::from(
        "<h1 id=\"simulations\">Simulations</h1>\n<p class=\"lead\">Cloth, rope and hair stepped \
         by the XPBD solver and baked into morph-target animations, each exactly what \
         <code>armature sim NAME.json -o NAME.glb --seconds 3 --fps 30</code> writes; the \
         pictures show the last frame.</p>\n<main>\n",
    );
    for e in &ENTRIES {
        bar.set_message(e.name);
        let baked = bake(e)?;
        let json_path = out.join(format!("{}.json", e.name));
        crate::export::write_file(&json_path, e.file.as_bytes())?;
        println!("{}", json_path.display());
        let glb = out.join(format!("{}.{GALLERY_FORMAT}", e.name));
        crate::export::save_scene(&glb, &sim_cmd::scene(e.name, &baked, true), true)?;
        println!("{}", glb.display());
        let png = out.join(format!("{}.png", e.name));
        sim_cmd::picture(&baked).save_png(&png).map_err(|err| werr(&png, err))?;
        println!("{}", png.display());
        let mut files = format!(
            r#"<a href="{n}.json"><code>{n}.json</code></a>, <a href="{n}.{GALLERY_FORMAT}"><code>{n}.{GALLERY_FORMAT}</code></a>, <a href="{n}.png"><code>{n}.png</code></a>"#,
            n = esc(e.name)
        );
        let mut plot_html = String::new();
        if e.plot {
            let svg = out.join(format!("{}.svg", e.name));
            crate::export::write_file(&svg, plot(e.title, &baked.report).as_bytes())?;
            println!("{}", svg.display());
            let _ =
                write!(files, r#", <a href="{n}.svg"><code>{n}.svg</code></a>"#, n = esc(e.name));
            plot_html = format!(
                r#"<a href="{n}.svg"><img src="{n}.svg" alt="stretch and energy over time"></a>"#,
                n = esc(e.name)
            );
        }
        let r = &baked.report;
        let _ = write!(
            s,
            r#"<figure id="{name}">
<a href="{name}.png"><img src="{name}.png" alt="{title}" width="{w}" height="{h}"></a>
{plot_html}<figcaption><h2>{title}</h2>{caption}<div class="files">{p} particles, {f} frames at {fps} fps, {v} vertices. Files: {files}</div></figcaption>
</figure>
"#,
            name = esc(e.name),
            title = esc(e.title),
            caption = esc(e.caption),
            w = crate::gallery_surfaces::PICTURE.0,
            h = crate::gallery_surfaces::PICTURE.1,
            p = r.particles,
            f = r.time.len(),
            fps = FPS,
            v = baked.last.vertex_count(),
        );
        bar.inc(1);
    }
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
            let d: SimDescription = serde_json::from_str(e.file).unwrap();
            let sim = d.build().unwrap_or_else(|err| panic!("{}: {err}", e.name));
            assert!(sim.particle_count() > 0, "{}", e.name);
        }
    }

    #[test]
    fn the_plot_draws_every_series() {
        let r = Report {
            time: vec![0.0, 0.5, 1.0],
            peak_stretch: vec![0.0, 0.02, 0.01],
            peak_bias_stretch: vec![Some(0.0), Some(0.05), None],
            kinetic: vec![0.0, 1.0, 0.5],
            potential: vec![2.0, 1.0, 1.2],
            elastic: vec![0.0, 0.1, 0.2],
            total: vec![2.0, 2.1, 1.9],
            ..Report::default()
        };
        let svg = plot("test", &r);
        assert!(svg.starts_with("<svg") && svg.contains("</svg>"));
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        assert_eq!(svg.matches("<path").count(), 4, "{svg}");
    }
}
