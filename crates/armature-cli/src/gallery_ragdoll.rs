//! The gallery's ragdolls: Chapter 21's two pinned rods drawn as a
//! sequence with and without the position projection, the drift plot
//! (the chapter's velocity solve against RATTLE against reduced
//! coordinates), a chaotic double pendulum, and the humanoid going limp —
//! falling over on flat ground and tumbling down a flight of steps — as
//! animated `.glb` files with a PNG of the last frame, each exactly what
//! `armature sim NAME.json -o NAME.glb --seconds S --fps 30` writes.

use crate::error::CliError;
use crate::export::GALLERY_FORMAT;
use crate::gallery::BakedEntry;
use crate::plot::{Figure, LegendKey, Marker, Plot, Shape, Stroke, GREY, INK, SERIES};
use crate::sim_ragdoll::{self, RagdollBaked};
use armature::desc::ragdoll::{RagdollDescription, RagdollModelDescription, RagdollScene};
use std::path::Path;

/// Frames per second.
pub(crate) const FPS: f64 = 30.0;

/// The baked pieces, in gallery order.
pub(crate) const ENTRIES: [BakedEntry; 3] = [
    BakedEntry {
        name: "ragdoll-stairs",
        title: "A skinned character falling down steps",
        caption: "The built-in humanoid goes limp in mid-stride (its walk at 0.4 s, with the \
                  walk's own joint velocities, pushed forward at 1 m/s) at the top of five \
                  18 cm steps: one rigid body per bone sized from its skin, reduced \
                  coordinates, its hinge and swing–twist limits enforced as unilateral \
                  constraints, capsules against the steps with friction.",
        file: include_str!("../../../examples/ragdoll/stairs.json"),
        seconds: 3.0,
    },
    BakedEntry {
        name: "ragdoll-fall",
        title: "Falling over",
        caption: "The humanoid's fall-over clip handed to the ragdoll 0.3 s in: the body keeps \
                  the clip's velocities (no pop at the switch) and crumples onto the floor \
                  within its joint limits.",
        file: include_str!("../../../examples/ragdoll/fall.json"),
        seconds: 3.0,
    },
    BakedEntry {
        name: "ragdoll-pendulum",
        title: "A double pendulum",
        caption: "Two 1 m, 1 kg rods on hinges, released from 2 rad and 0.5 rad: chaotic, and \
                  in reduced coordinates stepped by the articulated-body algorithm with the \
                  midpoint integrator at 1 ms.",
        file: include_str!("../../../examples/ragdoll/pendulum.json"),
        seconds: 10.0,
    },
];

/// Chapter 21's two rods and one pin, with RATTLE.
const RODS: &str = include_str!("../../../examples/ragdoll/chapter21.json");
/// The sequence figure's stem.
pub(crate) const SEQUENCE: &str = "ragdoll-rods";
/// The drift plot's stem.
pub(crate) const DRIFT: &str = "ragdoll-drift";
/// The pendulum trace's stem.
pub(crate) const TRACE: &str = "ragdoll-pendulum-trace";

/// Every file the section writes.
pub(crate) fn output_names() -> Vec<String> {
    let mut names = Vec::new();
    for e in &ENTRIES {
        let n = e.name;
        names.extend([format!("{n}.json"), format!("{n}.{GALLERY_FORMAT}"), format!("{n}.png")]);
    }
    names.extend([format!("{SEQUENCE}.svg"), format!("{DRIFT}.svg"), format!("{TRACE}.svg")]);
    names
}

fn gallery_error(name: &str, message: String) -> CliError {
    CliError::Gallery { name: name.to_owned(), message }
}

/// Bake one entry as `armature sim` does.
///
/// # Errors
/// [`CliError::Gallery`] when the description does not build; as
/// [`sim_ragdoll::bake`].
pub(crate) fn bake(e: &BakedEntry) -> Result<RagdollBaked, CliError> {
    let scene = build(e.name, e.file)?;
    let frames = crate::sim_cmd::frames(e.seconds, FPS)?;
    sim_ragdoll::bake(Path::new(e.name), e.name, scene, frames, FPS, &mut || {})
}

fn build(name: &str, text: &str) -> Result<RagdollScene, CliError> {
    let d: RagdollDescription =
        serde_json::from_str(text).map_err(|err| gallery_error(name, err.to_string()))?;
    d.build().map_err(|err| gallery_error(name, err.to_string()))
}

/// The chapter's rods with the projection `"none"` or `"rattle"`, or the
/// same two rods as a free chain in reduced coordinates (`"reduced"`).
fn rods_scene(variant: &str) -> Result<RagdollScene, CliError> {
    let mut d: RagdollDescription =
        serde_json::from_str(RODS).map_err(|err| gallery_error(DRIFT, err.to_string()))?;
    match variant {
        "none" => {
            if let RagdollModelDescription::PinnedRods { projection, .. } = &mut d.model {
                *projection = armature::desc::ragdoll::ProjectionDescription::None;
            }
        }
        "reduced" => {
            d.model = RagdollModelDescription::Chain {
                lengths: vec![1.0, 0.8],
                masses: vec![1.0, 0.6],
                angles: vec![std::f64::consts::FRAC_PI_2, 0.0],
                rates: vec![2.0, -5.0],
                pivot: None,
                top: [-1.0, 1.5, 0.0],
                radius: None,
            };
        }
        _ => {}
    }
    d.build().map_err(|err| gallery_error(DRIFT, err.to_string()))
}

/// Each formulation's name and its `(time, gap)` samples.
pub(crate) type DriftSeries = Vec<(&'static str, Vec<[f64; 2]>)>;

/// The drift of each formulation over `seconds` at the gallery's frame
/// rate: `(time, pin separation)` per frame.
pub(crate) fn drift(seconds: f64) -> Result<DriftSeries, CliError> {
    let mut out = Vec::new();
    for variant in ["none", "rattle", "reduced"] {
        let mut scene = rods_scene(variant)?;
        let mut series = vec![[0.0, scene.last().drift]];
        let frames = (seconds * FPS).round() as usize;
        for _ in 0..frames {
            let f = scene.step(1.0 / FPS).map_err(|e| gallery_error(DRIFT, e.to_string()))?;
            series.push([f.time, f.drift]);
        }
        out.push((variant, series));
    }
    Ok(out)
}

/// log₁₀ of a separation, with exact zeros drawn at 10⁻¹⁶.
fn log_gap(d: f64) -> f64 {
    d.max(1e-16).log10()
}

/// The drift plot.
#[must_use]
pub(crate) fn drift_plot(series: &[(&'static str, Vec<[f64; 2]>)]) -> String {
    let mut p =
        Plot::new("largest gap at a pin, two rods spinning apart with gravity off (dt = 1/30 s)")
            .x_label("time (s)")
            .y_label("log₁₀ gap (m); 0 drawn at −16");
    for (k, (variant, s)) in series.iter().enumerate() {
        let pts: Vec<[f64; 2]> = s.iter().map(|q| [q[0], log_gap(q[1])]).collect();
        let stroke = Stroke::solid(SERIES[k % SERIES.len()], 1.8);
        p.polyline(&pts, stroke.clone());
        let last = s.last().map_or(0.0, |q| q[1]);
        let label = match *variant {
            "none" => format!("Chapter 21's velocity solve only: {last:.1e} m at the end"),
            "rattle" => format!("with the RATTLE projection: {last:.1e} m"),
            _ => format!("reduced coordinates: {last:.1e} m (no pin to open)"),
        };
        p.legend(&label, LegendKey::Line(stroke));
    }
    let mut figure = Figure::new(crate::gallery_surfaces::PICTURE.0 as f64)
        .title("The drift Chapter 21 warns of, and two ways to remove it");
    figure.panel(p, 360.0);
    figure.to_svg()
}

/// The sequence figure: the two rods every half second, with and without
/// the projection.
///
/// # Errors
/// [`CliError::Gallery`] when a step fails.
pub(crate) fn sequence_figure(seconds: f64) -> Result<String, CliError> {
    let mut figure = Figure::new(crate::gallery_surfaces::PICTURE.0 as f64)
        .title("Chapter 21's two rods joined by a pin (Figure 21.9), every 0.5 s");
    for variant in ["none", "rattle"] {
        let mut scene = rods_scene(variant)?;
        let title = if variant == "none" {
            "velocity solve only: the pin opens"
        } else {
            "with RATTLE: the pin holds"
        };
        let mut p = Plot::new(title).equal_aspect(true).x_label("x (m)").y_label("y (m)");
        let frames = (seconds * FPS).round() as usize;
        let every = (0.5 * FPS).round() as usize;
        let mut drawn = 0;
        for k in 0..=frames {
            if k > 0 {
                scene.step(1.0 / FPS).map_err(|e| gallery_error(SEQUENCE, e.to_string()))?;
            }
            if k % every != 0 {
                continue;
            }
            let m = scene.skeleton().model_matrices(scene.pose());
            let fade = 0.25 + 0.75 * k as f64 / frames.max(1) as f64;
            for rod in 0..2 {
                let a = m[2 * rod].w_axis;
                let b = m[2 * rod + 1].w_axis;
                let stroke = Stroke::solid(SERIES[rod % SERIES.len()], 2.2).with_opacity(fade);
                p.polyline(
                    &[[f64::from(a.x), f64::from(a.y)], [f64::from(b.x), f64::from(b.y)]],
                    stroke,
                );
            }
            // The pin's two ends.
            let end0 = m[1].w_axis;
            let start1 = m[2].w_axis;
            p.points(
                &[[f64::from(end0.x), f64::from(end0.y)]],
                Marker::new(Shape::Circle, 3.5, INK),
            );
            p.points(
                &[[f64::from(start1.x), f64::from(start1.y)]],
                Marker::hollow(Shape::Circle, 6.0, GREY),
            );
            drawn += 1;
        }
        if drawn > 0 {
            p.legend("rod 0", LegendKey::Line(Stroke::solid(SERIES[0], 2.2)));
            p.legend("rod 1", LegendKey::Line(Stroke::solid(SERIES[1], 2.2)));
        }
        figure.panel(p, 360.0);
    }
    Ok(figure.to_svg())
}

/// The double pendulum's tip path and its energy error.
///
/// # Errors
/// [`CliError::Gallery`] when a step fails.
pub(crate) fn trace() -> Result<(String, f64), CliError> {
    let e = &ENTRIES[2];
    let mut scene = build(e.name, e.file)?;
    let e0 = scene.last().kinetic + scene.last().potential;
    let mut tip = Vec::new();
    let mut worst: f64 = 0.0;
    let frames = (e.seconds * FPS).round() as usize;
    for _ in 0..frames {
        let f = scene.step(1.0 / FPS).map_err(|err| gallery_error(TRACE, err.to_string()))?;
        worst = worst.max((f.kinetic + f.potential - e0).abs());
        let m = scene.skeleton().model_matrices(scene.pose());
        let p = m[m.len() - 1].w_axis;
        tip.push([f64::from(p.x), f64::from(p.y)]);
    }
    let mut p = Plot::new(&format!(
        "the tip over {:.0} s: largest energy error {worst:.1e} J of {:.1} J",
        e.seconds,
        e0.abs()
    ))
    .equal_aspect(true)
    .x_label("x (m)")
    .y_label("y (m)");
    p.polyline(&tip, Stroke::solid(SERIES[0], 1.0));
    let mut figure = Figure::new(crate::gallery_surfaces::PICTURE.0 as f64)
        .title("A chaotic double pendulum in reduced coordinates");
    figure.panel(p, 420.0);
    Ok((figure.to_svg(), worst))
}

/// Build and write the section into `out`; returns its index HTML.
///
/// # Errors
/// [`CliError::Write`] when a file cannot be written, [`CliError::Gallery`]
/// when a piece does not build.
pub(crate) fn write(out: &Path) -> Result<String, CliError> {
    use std::fmt::Write as _;
    let esc = crate::plot::escape;
    let bar = crate::progress::bar(ENTRIES.len() as u64 + 3, "ragdolls");
    let werr = |path: &Path, source| CliError::Write { what: path.display().to_string(), source };
    let mut s = String::from(
        "<h1 id=\"ragdoll\">Ragdolls</h1>\n<p class=\"lead\">Chapter 21's body of rods under \
         gravity with no muscles: its pinned rods in maximal coordinates, the drift it warns \
         of and the projection that removes it, and the formulation it names and leaves \
         unexplored — a root with every other bone slaved to it by its joint angles — taken \
         to 3-D with joint limits and contacts.</p>\n<main>\n",
    );
    let svg = sequence_figure(6.0)?;
    let path = out.join(format!("{SEQUENCE}.svg"));
    crate::export::write_file(&path, svg.as_bytes())?;
    println!("{}", path.display());
    bar.inc(1);
    let series = drift(20.0)?;
    let path = out.join(format!("{DRIFT}.svg"));
    crate::export::write_file(&path, drift_plot(&series).as_bytes())?;
    println!("{}", path.display());
    bar.inc(1);
    let end = |v: &str| {
        series.iter().find(|(n, _)| *n == v).and_then(|(_, s)| s.last()).map_or(0.0, |q| q[1])
    };
    let _ = write!(
        s,
        r#"<figure id="{SEQUENCE}"><a href="{SEQUENCE}.svg"><img src="{SEQUENCE}.svg" alt="two pinned rods, with and without projection"></a><figcaption><h2>Two rods and a pin (Figure 21.9)</h2>Two rods spinning and drifting with gravity off, <code>examples/ragdoll/chapter21.json</code>: the chapter's solve makes the pin's two velocities equal while keeping linear and angular momentum, but positions integrated from those velocities leave the pin (black dot: rod 0's end; grey ring: rod 1's start). RATTLE projects the positions back each step.</figcaption></figure>
<figure id="{DRIFT}"><a href="{DRIFT}.svg"><img src="{DRIFT}.svg" alt="pin gap against time"></a><figcaption><h2>Drift: naive, projected, reduced</h2>After 20 s at 30 steps per second the velocity solve alone has opened the pin by {none:.1e} m; with RATTLE the gap is {rattle:.1e} m; in reduced coordinates (the same rods as a free chain) it is {reduced:.1e} m, since the pin is not a variable.</figcaption></figure>
"#,
        none = end("none"),
        rattle = end("rattle"),
        reduced = end("reduced"),
    );
    let (svg, worst) = trace()?;
    let path = out.join(format!("{TRACE}.svg"));
    crate::export::write_file(&path, svg.as_bytes())?;
    println!("{}", path.display());
    bar.inc(1);
    let _ = writeln!(
        s,
        r#"<figure id="{TRACE}"><a href="{TRACE}.svg"><img src="{TRACE}.svg" alt="double pendulum tip path"></a><figcaption><h2>A chaotic double pendulum</h2>The tip of <code>examples/ragdoll/pendulum.json</code> over 10 s; the energy stays within {worst:.1e} J of its start.</figcaption></figure>"#
    );
    for e in &ENTRIES {
        bar.set_message(e.name);
        let baked = bake(e)?;
        let json_path = out.join(format!("{}.json", e.name));
        crate::export::write_file(&json_path, e.file.as_bytes())?;
        println!("{}", json_path.display());
        let glb = out.join(format!("{}.{GALLERY_FORMAT}", e.name));
        let scene = sim_ragdoll::scene(Path::new(e.name), e.name, &baked, true)?;
        crate::export::save_scene(&glb, &scene, true)?;
        println!("{}", glb.display());
        let png = out.join(format!("{}.png", e.name));
        sim_ragdoll::picture(&baked).save_png(&png).map_err(|err| werr(&png, err))?;
        println!("{}", png.display());
        let last = baked.scene.last();
        let _ = write!(
            s,
            r#"<figure id="{name}">
<a href="{name}.png"><img src="{name}.png" alt="{title}" width="{w}" height="{h}"></a>
<figcaption><h2>{title}</h2>{caption}<div class="files">{model}, {b} bodies, {f} frames at {fps} fps; joint drift {drift:.1e} m, largest excess over a limit {lim:.1e} rad. Files: <a href="{name}.json"><code>{name}.json</code></a>, <a href="{name}.{GALLERY_FORMAT}"><code>{name}.{GALLERY_FORMAT}</code></a>, <a href="{name}.png"><code>{name}.png</code></a></div></figcaption>
</figure>
"#,
            name = esc(e.name),
            title = esc(e.title),
            caption = esc(e.caption),
            w = crate::gallery_surfaces::PICTURE.0,
            h = crate::gallery_surfaces::PICTURE.1,
            model = baked.report.model,
            b = baked.report.bodies,
            f = baked.report.frames.len(),
            fps = FPS,
            drift = last.drift,
            lim = last.limit_violation,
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

    /// Every piece builds, and the drift plot shows what its caption says:
    /// the naive gap grows past 1e-4 m while RATTLE and reduced coordinates
    /// stay below 1e-9 m.
    #[test]
    fn pieces_build_and_the_drift_is_as_drawn() {
        for e in &ENTRIES {
            build(e.name, e.file).unwrap_or_else(|err| panic!("{}: {err}", e.name));
        }
        let series = drift(10.0).unwrap();
        let end = |v: &str| series.iter().find(|(n, _)| *n == v).unwrap().1.last().unwrap()[1];
        assert!(end("none") > 1e-4, "naive gap {}", end("none"));
        assert!(end("rattle") < 1e-9, "RATTLE gap {}", end("rattle"));
        assert!(end("reduced") < 1e-9, "reduced gap {}", end("reduced"));
        let svg = drift_plot(&series);
        assert!(svg.starts_with("<svg") && svg.contains("RATTLE"));
    }
}
