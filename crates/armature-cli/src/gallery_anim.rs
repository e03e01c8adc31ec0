//! The gallery's characters: the built-in humanoid walking and running
//! (each written as its description, a skinned `.glb` with the clip — what
//! `armature anim NAME.json -o NAME.glb --png NAME.png` writes — and a film
//! strip), and the candy-wrapper figure: a forearm of lathes twisted at the
//! wrist by 90° and 180°, skinned by linear blending (it collapses) and by
//! dual quaternions (it keeps its volume), with an SVG plot of the radius
//! at the joint against the twist.

use crate::anim_cmd::{self, AnimArgs, Skinning};
use crate::error::CliError;
use crate::export::GALLERY_FORMAT;
use crate::plot::{Figure, LegendKey, Plot, Stroke, SERIES};
use crate::render::{self, Part, RenderOptions};
use armature::anim::{
    auto_weights, skin_dqs, skin_lbs, skinning_palette, AutoWeightOptions, Joint, Pose, Skeleton,
};
use armature::mesh::{Mesh, TessellationOptions};
use armature::surface::lathe::{Lathe, LatheOptions, Profile};
use glam::{DVec2, DVec3, Quat, Vec3};
use std::path::Path;

/// One character of the gallery.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AnimEntry {
    /// File stem.
    pub name: &'static str,
    /// Heading.
    pub title: &'static str,
    /// What to look at.
    pub caption: &'static str,
    /// The character description (the example file's text).
    pub file: &'static str,
}

/// The characters, in gallery order.
pub(crate) const ENTRIES: [AnimEntry; 2] = [
    AnimEntry {
        name: "anim-walk",
        title: "A walking character",
        caption: "The built-in humanoid (26 joints; a body of 21 lathes bound to them) walking at \
                  1.4 m/s: a procedural cycle of 1.05 s, the root travelling 1.47 m per cycle (root \
                  motion kept in the clip), cubic-spline keys. The strip shows six poses over one \
                  cycle, skinned with dual quaternions.",
        file: include_str!("../../../examples/anim/walk.json"),
    },
    AnimEntry {
        name: "anim-run",
        title: "A running character",
        caption: "The same character running at 3.6 m/s (a 0.72 s cycle): larger hip and knee \
                  swing, elbows bent, a forward lean and a flight phase.",
        file: include_str!("../../../examples/anim/run.json"),
    },
];

/// The candy-wrapper figure's stem.
pub(crate) const TWIST: &str = "anim-twist";

/// Every file the characters write.
pub(crate) fn output_names() -> Vec<String> {
    let mut names: Vec<String> = ENTRIES
        .iter()
        .flat_map(|e| {
            [
                format!("{}.json", e.name),
                format!("{}.{GALLERY_FORMAT}", e.name),
                format!("{}.png", e.name),
            ]
        })
        .collect();
    names.extend([format!("{TWIST}.png"), format!("{TWIST}.svg")]);
    names
}

fn gallery_error(name: &str, message: String) -> CliError {
    CliError::Gallery { name: name.to_owned(), message }
}

/// A forearm: a tapered lathe from the elbow (origin) to the wrist at
/// x = 0.26 and on to the hand at x = 0.36, and its three-joint skeleton
/// with weights from the bone segments.
fn forearm() -> Result<(Mesh, Skeleton, armature::anim::SkinWeights), String> {
    let skeleton = Skeleton::new(vec![
        Joint::new("elbow", None, Vec3::ZERO),
        Joint::new("wrist", Some(0), Vec3::new(0.26, 0.0, 0.0)),
        Joint::new("hand", Some(1), Vec3::new(0.10, 0.0, 0.0)),
    ])
    .map_err(|e| e.to_string())?;
    let pts: Vec<DVec2> = (0..=12)
        .map(|i| {
            let x = 0.36 * f64::from(i) / 12.0;
            DVec2::new(x, 0.045 - 0.012 * x / 0.36)
        })
        .collect();
    let lathe =
        Lathe::new(Profile::polyline(pts), LatheOptions::DEFAULT.with_axis(DVec3::ZERO, DVec3::X))
            .map_err(|e| e.to_string())?;
    let mut mesh = Mesh::new();
    lathe
        .tessellate(&TessellationOptions::uniform(48, 36), &mut mesh)
        .map_err(|e| e.to_string())?;
    let mesh = mesh.to_triangle_list();
    let weights =
        auto_weights(&mesh, &skeleton, &AutoWeightOptions::DEFAULT).map_err(|e| e.to_string())?;
    Ok((mesh, skeleton, weights))
}

/// The forearm twisted at the wrist by `angle` about its axis, skinned.
fn twisted(
    arm: &(Mesh, Skeleton, armature::anim::SkinWeights),
    angle: f32,
    method: Skinning,
) -> Result<Mesh, String> {
    let (mesh, skeleton, weights) = arm;
    let mut pose = Pose::rest(skeleton);
    pose.rotations[1] = Quat::from_rotation_x(angle);
    let mut palette = Vec::new();
    skinning_palette(skeleton, &pose, &skeleton.inverse_bind_matrices(), &mut palette)
        .map_err(|e| e.to_string())?;
    let mut out = Mesh::new();
    match method {
        Skinning::Lbs => skin_lbs(mesh, weights, &palette, &mut out),
        Skinning::Dqs => skin_dqs(mesh, weights, &palette, &mut out),
    }
    .map_err(|e| e.to_string())?;
    Ok(out)
}

/// The smallest distance to the axis of the vertices that sit, at rest,
/// on the tessellation ring nearest the wrist, over the rest radius there.
fn wrist_radius(rest: &Mesh, skinned: &Mesh) -> f32 {
    let wrist = 0.26f32;
    let ring = rest.positions.iter().map(|p| (p.x - wrist).abs()).fold(f32::INFINITY, f32::min);
    let mut ratio = f32::INFINITY;
    for (p, q) in rest.positions.iter().zip(&skinned.positions) {
        let r0 = p.y.hypot(p.z);
        if (p.x - wrist).abs() <= ring + 1e-6 && r0 > 1e-6 {
            ratio = ratio.min(q.y.hypot(q.z) / r0);
        }
    }
    ratio
}

/// The candy-wrapper figure: the picture (LBS above, DQS below; 90° left,
/// 180° right) and the plot of the wrist radius against the twist.
/// Returns the PNG, the SVG and the four measured ratios
/// `[lbs90, lbs180, dqs90, dqs180]`.
pub(crate) fn twist_figure() -> Result<(render::Image, String, [f32; 4]), CliError> {
    let err = |m: String| gallery_error(TWIST, m);
    let arm = forearm().map_err(err)?;
    let mut meshes = Vec::new();
    let mut ratios = [0.0; 4];
    for (row, method) in [Skinning::Lbs, Skinning::Dqs].into_iter().enumerate() {
        for (col, deg) in [90.0f32, 180.0].into_iter().enumerate() {
            let mut m = twisted(&arm, deg.to_radians(), method).map_err(err)?;
            ratios[2 * row + col] = wrist_radius(&arm.0, &m);
            let shift = Vec3::new(0.48 * col as f32, 0.0, 0.16 * row as f32);
            for p in &mut m.positions {
                *p += shift;
            }
            meshes.push(m);
        }
    }
    let colors = [[0.82, 0.29, 0.36], [0.18, 0.53, 0.67]];
    let parts: Vec<Part<'_>> =
        meshes.iter().enumerate().map(|(k, m)| Part { mesh: m, color: colors[k / 2] }).collect();
    let picture = render::render(
        &parts,
        &RenderOptions { width: 1000, height: 560, ..RenderOptions::default() },
    );
    // The plot: 0° to 180° in 5° steps.
    let mut lbs = Vec::new();
    let mut dqs = Vec::new();
    let mut closed = Vec::new();
    for k in 0..=36 {
        let deg = 5.0 * k as f32;
        let a = deg.to_radians();
        lbs.push([
            f64::from(deg),
            f64::from(wrist_radius(&arm.0, &twisted(&arm, a, Skinning::Lbs).map_err(err)?)),
        ]);
        dqs.push([
            f64::from(deg),
            f64::from(wrist_radius(&arm.0, &twisted(&arm, a, Skinning::Dqs).map_err(err)?)),
        ]);
        closed.push([f64::from(deg), f64::from((0.5 * a).cos())]);
    }
    let mut plot = Plot::new("radius at the wrist / rest radius, against the twist")
        .x_label("twist at the wrist (degrees)")
        .y_label("radius ratio")
        .y_range(0.0, 1.1);
    let (a, b, c) = (
        Stroke::solid(SERIES[0], 2.0),
        Stroke::solid(SERIES[1], 2.0),
        Stroke::dashed(crate::plot::GREY, 1.2, "5 4"),
    );
    plot.polyline(&lbs, a.clone());
    plot.polyline(&dqs, b.clone());
    plot.polyline(&closed, c.clone());
    plot.legend("linear blend skinning", LegendKey::Line(a));
    plot.legend("dual-quaternion skinning", LegendKey::Line(b));
    plot.legend("cos(θ/2): two equal weights, blended matrices", LegendKey::Line(c));
    let mut figure = Figure::new(f64::from(crate::gallery_surfaces::PICTURE.0))
        .title("The candy-wrapper collapse: a forearm twisted at the wrist");
    figure.panel(plot, 340.0);
    Ok((picture, figure.to_svg(), ratios))
}

/// Build and write every character and the twist figure into `out`;
/// returns the index section.
///
/// # Errors
/// [`CliError::Write`] when a file cannot be written, [`CliError::Gallery`]
/// when a piece does not build.
pub(crate) fn write(out: &Path) -> Result<String, CliError> {
    use std::fmt::Write as _;
    let esc = crate::plot::escape;
    let werr = |path: &Path, source| CliError::Write { what: path.display().to_string(), source };
    let mut s = String::from(
        "<h1 id=\"characters\">Characters</h1>\n<p class=\"lead\">Skeletons, clips and skinning: \
         each character is exactly what <code>armature anim NAME.json -o NAME.glb --png NAME.png</code> \
         writes, a skinned glTF with its joints, inverse bind matrices and clip (three.js and \
         Blender play it).</p>\n<main>\n",
    );
    for e in &ENTRIES {
        let json_path = out.join(format!("{}.json", e.name));
        crate::export::write_file(&json_path, e.file.as_bytes())?;
        let args = AnimArgs {
            character: Some(json_path.clone()),
            out: out.join(format!("{}.{GALLERY_FORMAT}", e.name)),
            bvh: None,
            png: None,
            clip: None,
            poses: 6,
            skinning: Skinning::Dqs,
            bvh_out: None,
            force: true,
        };
        let c = anim_cmd::character(&args)?;
        let clip = c.clips.first().ok_or_else(|| gallery_error(e.name, "no clip".into()))?;
        crate::export::save_scene(&args.out, &anim_cmd::scene(&c, &json_path)?, true)?;
        let png = out.join(format!("{}.png", e.name));
        anim_cmd::film_strip(&c, clip, 6, Skinning::Dqs, &json_path)?
            .save_png(&png)
            .map_err(|err| werr(&png, err))?;
        for p in [&json_path, &args.out, &png] {
            println!("{}", p.display());
        }
        let _ = write!(
            s,
            r#"<figure id="{n}">
<a href="{n}.png"><img src="{n}.png" alt="{title}" width="1200" height="500"></a>
<figcaption><h2>{title}</h2>{caption}<div class="files">{j} joints, {v} vertices, clip {clip:?} of {d:.2} s. Files: <a href="{n}.json"><code>{n}.json</code></a>, <a href="{n}.{GALLERY_FORMAT}"><code>{n}.{GALLERY_FORMAT}</code></a>, <a href="{n}.png"><code>{n}.png</code></a></div></figcaption>
</figure>
"#,
            n = esc(e.name),
            title = esc(e.title),
            caption = esc(e.caption),
            j = c.skeleton.len(),
            v = c.mesh.vertex_count(),
            clip = clip.name,
            d = clip.duration(),
        );
    }
    let (picture, svg, r) = twist_figure()?;
    let png = out.join(format!("{TWIST}.png"));
    picture.save_png(&png).map_err(|err| werr(&png, err))?;
    let svg_path = out.join(format!("{TWIST}.svg"));
    crate::export::write_file(&svg_path, svg.as_bytes())?;
    println!("{}\n{}", png.display(), svg_path.display());
    let _ = write!(
        s,
        r#"<figure id="{TWIST}">
<a href="{TWIST}.png"><img src="{TWIST}.png" alt="forearm twisted 90° and 180°, LBS and DQS" width="1000" height="560"></a>
<a href="{TWIST}.svg"><img src="{TWIST}.svg" alt="radius at the wrist against the twist"></a>
<figcaption><h2>Linear blend against dual-quaternion skinning</h2>A forearm (a lathe, weights from its bone segments) twisted at the wrist about its own axis by 90° (left) and 180° (right). Linear blend skinning (red, back) averages the two bones' matrices and the wrist shrinks to {l90:.2} and {l180:.2} of its radius — the candy-wrapper collapse; dual-quaternion skinning (Kavan et al. 2008; blue, front) blends rigid motions and keeps {d90:.2} and {d180:.2}. The twist bones of the humanoid spread the forearm's twist over two bones for the same reason. Files: <a href="{TWIST}.png"><code>{TWIST}.png</code></a>, <a href="{TWIST}.svg"><code>{TWIST}.svg</code></a></figcaption>
</figure>
"#,
        l90 = r[0],
        l180 = r[1],
        d90 = r[2],
        d180 = r[3],
    );
    s.push_str("</main>\n");
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use armature::desc::CharacterDescription;

    #[test]
    fn every_character_parses_and_builds() {
        for e in &ENTRIES {
            let d: CharacterDescription = serde_json::from_str(e.file).unwrap();
            let rig = d.build().unwrap_or_else(|err| panic!("{}: {err}", e.name));
            assert_eq!(rig.clips.len(), 1, "{}", e.name);
        }
    }

    #[test]
    fn the_twist_figure_shows_the_collapse_and_its_absence() {
        let (_, svg, [l90, l180, d90, d180]) = twist_figure().unwrap();
        assert!(svg.starts_with("<svg") && !svg.contains("NaN"));
        // Two equal weights at the wrist: LBS shrinks to cos(θ/2).
        assert!((l90 - std::f32::consts::FRAC_1_SQRT_2).abs() < 0.08, "{l90}");
        assert!(l180 < 0.2, "{l180}");
        assert!(d90 > 0.9 && d180 > 0.9, "{d90} {d180}");
    }
}
