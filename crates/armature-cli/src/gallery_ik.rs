//! The gallery's inverse kinematics: Chapter 21's Figures 21.10–21.12
//! redrawn from our two-bone solver (the direct solution, a wasteful route,
//! the motion path), `IKapproach` converging on a long 2-D chain, and the
//! humanoid reaching for a cup as an animated `.glb` with a film strip —
//! what `armature ik reach.json -o ik-reach.glb --png ik-reach.png` writes.

use crate::error::CliError;
use crate::export::GALLERY_FORMAT;
use crate::ik_cmd;
use std::path::Path;

/// The reach's stem.
pub(crate) const REACH: &str = "ik-reach";
/// The two-bone figure's stem.
pub(crate) const TWO_BONE: &str = "ik-two-bone";
/// The approach figure's stem.
pub(crate) const APPROACH: &str = "ik-approach";

/// The reaching scene (the example file's text).
const REACH_FILE: &str = include_str!("../../../examples/ik/reach.json");

/// Every file the section writes.
pub(crate) fn output_names() -> Vec<String> {
    vec![
        format!("{REACH}.json"),
        format!("{REACH}.{GALLERY_FORMAT}"),
        format!("{REACH}.png"),
        format!("{TWO_BONE}.svg"),
        format!("{APPROACH}.svg"),
    ]
}

fn gallery_error(name: &str, message: String) -> CliError {
    CliError::Gallery { name: name.to_owned(), message }
}

/// Build and write the section into `out`; returns its index HTML.
///
/// # Errors
/// [`CliError::Write`] when a file cannot be written, [`CliError::Gallery`]
/// when a piece does not build.
pub(crate) fn write(out: &Path) -> Result<String, CliError> {
    use std::fmt::Write as _;
    let werr = |path: &Path, source| CliError::Write { what: path.display().to_string(), source };
    let mut s = String::from(
        "<h1 id=\"ik\">Inverse kinematics</h1>\n<p class=\"lead\">Chapter 21's question, \
         \"which bones should I move to pick up a cup?\", answered three ways: the cosine rule for \
         two bones with the least motion, a motion path, and iterative solvers for long chains \
         and trees with joint limits.</p>\n<main>\n",
    );
    // Figures 21.10–21.12.
    let (svg, caption) = two_bone_figure()?;
    let path = out.join(format!("{TWO_BONE}.svg"));
    crate::export::write_file(&path, svg.as_bytes())?;
    println!("{}", path.display());
    let _ = write!(
        s,
        r#"<figure id="{TWO_BONE}">
<a href="{TWO_BONE}.svg"><img src="{TWO_BONE}.svg" alt="two bones: direct solution, wasteful route, motion path"></a>
<figcaption><h2>Two bones: the direct solution, a wasteful route, the motion path</h2>{caption} Files: <a href="{TWO_BONE}.svg"><code>{TWO_BONE}.svg</code></a></figcaption>
</figure>
"#
    );
    // IKapproach on a long chain.
    let (svg, caption) = approach_figure()?;
    let path = out.join(format!("{APPROACH}.svg"));
    crate::export::write_file(&path, svg.as_bytes())?;
    println!("{}", path.display());
    let _ = write!(
        s,
        r#"<figure id="{APPROACH}">
<a href="{APPROACH}.svg"><img src="{APPROACH}.svg" alt="IKapproach converging on a 12-bone chain"></a>
<figcaption><h2>IKapproach on a long chain (Exercise 21.2)</h2>{caption} Files: <a href="{APPROACH}.svg"><code>{APPROACH}.svg</code></a></figcaption>
</figure>
"#
    );
    // The reach.
    let json_path = out.join(format!("{REACH}.json"));
    crate::export::write_file(&json_path, REACH_FILE.as_bytes())?;
    let (scene, _, _) = ik_cmd::load(Some(&json_path))?;
    let reach = scene.solve().map_err(|e| gallery_error(REACH, e.to_string()))?;
    if !reach.report.reached {
        return Err(gallery_error(
            REACH,
            format!("the cup is not reached: {:.3e} m off", reach.report.position_error),
        ));
    }
    let c = ik_cmd::character(&scene, &reach, REACH, &json_path)?;
    let cups = ik_cmd::cups(&scene, &json_path)?;
    let glb = out.join(format!("{REACH}.{GALLERY_FORMAT}"));
    crate::export::save_scene(&glb, &ik_cmd::gltf_scene(&c, &cups, &json_path)?, true)?;
    let png = out.join(format!("{REACH}.png"));
    ik_cmd::film_strip(&c, &cups, 5, &json_path)?.save_png(&png).map_err(|e| werr(&png, e))?;
    for p in [&json_path, &glb, &png] {
        println!("{}", p.display());
    }
    let r = &reach.report;
    let _ = write!(
        s,
        r#"<figure id="{REACH}">
<a href="{REACH}.png"><img src="{REACH}.png" alt="the humanoid reaching for a cup" width="1200" height="500"></a>
<figcaption><h2>Reaching for a cup</h2>The built-in humanoid's right hand reaches a cup in {f} frames: the hand's target moves along the straight line from where the hand hangs to the cup (a motion path), each frame solved by damped least squares from the frame before over the whole skeleton, within the joint limits of the shoulder's swing cone, the elbow's hinge and the spine. The last frame is {e:.1e} m from the cup after {i} iterations in all. Files: <a href="{REACH}.json"><code>{REACH}.json</code></a>, <a href="{REACH}.{GALLERY_FORMAT}"><code>{REACH}.{GALLERY_FORMAT}</code></a>, <a href="{REACH}.png"><code>{REACH}.png</code></a></figcaption>
</figure>
"#,
        f = reach.poses.len(),
        e = r.position_error,
        i = r.iterations,
    );
    s.push_str("</main>\n");
    Ok(s)
}

/// A chain's joints as plot points, shifted by `dx`.
fn chain_points(points: &[glam::DVec2], dx: f64) -> Vec<[f64; 2]> {
    points.iter().map(|p| [p.x + dx, p.y]).collect()
}

/// Chapter 21's Figures 21.10–21.12 from the two-bone solver: bones of
/// 1.0 and 0.8 from the origin, elbow bent up, tip reaching for a point
/// across; the direct solution (both branches, the nearer one chosen), the
/// wasteful route (the joint angles interpolated to the far branch) and
/// the motion path (the tip along the straight line, each step solved from
/// the one before). Returns the SVG and a caption with the measured costs.
pub(crate) fn two_bone_figure() -> Result<(String, String), CliError> {
    use crate::plot::{Figure, LegendKey, Marker, Plot, Shape, Stroke, TextStyle, GREY, SERIES};
    use armature::anim::ik::{
        joint_space_route_2d, straight_path_2d, wasted_motion, Angles2, Limits2, PathOptions,
        TwoBoneChain,
    };
    use glam::DVec2;
    let err = |e: armature::RigError| gallery_error(TWO_BONE, e.to_string());
    let chain = TwoBoneChain::new(1.0, 0.8).map_err(err)?;
    let root = DVec2::ZERO;
    let start = Angles2::new(-20f64.to_radians(), 110f64.to_radians());
    let target = DVec2::new(1.05, -0.95);
    let (e0, t0) = start.positions(&chain, root);
    let direct = chain.solve_2d(root, start, target, None, 0.0).map_err(err)?;
    let route = joint_space_route_2d(&chain, root, start, target, 24).map_err(err)?;
    let path = straight_path_2d(
        &chain,
        root,
        start,
        target,
        &Limits2::default(),
        &PathOptions { step: 0.05, max_steps: 1000 },
    )
    .map_err(err)?;
    if !path.report.completed {
        return Err(gallery_error(TWO_BONE, "the motion path did not complete".into()));
    }
    let waste = wasted_motion(&route);
    let mut start_step = route[0];
    start_step.parameter = 0.0;
    let mut along = vec![start_step];
    along.extend(path.steps.iter().copied());
    let good = wasted_motion(&along);
    let direct_travel =
        (direct.angles.shoulder - start.shoulder).abs() + (direct.angles.elbow - start.elbow).abs();
    let other = direct.solutions[1 - direct.chosen];
    let other_travel = (other.shoulder - start.shoulder).abs() + (other.elbow - start.elbow).abs();

    let mut plot = Plot::new("").equal_aspect(true).axes(false);
    let (blue, red, green) = (SERIES[1], SERIES[0], SERIES[2]);
    let bone = |c: &str| Stroke::solid(c, 3.0);
    let faint = |c: &str| Stroke::solid(c, 1.2).with_opacity(0.35);
    let joint = Marker::new(Shape::Circle, 3.5, crate::plot::INK);
    let goal = Marker::hollow(Shape::Diamond, 7.0, crate::plot::INK);
    let start_pts = [root, e0, t0];
    for (k, (title, dx)) in [
        ("21.10 the direct solution", 0.0),
        ("21.11 a wasteful route", 2.6),
        ("21.12 the motion path", 5.2),
    ]
    .into_iter()
    .enumerate()
    {
        plot.label([dx - 0.6, 1.45], title, TextStyle::new(crate::plot::INK, 13.0));
        plot.polyline(&chain_points(&start_pts, dx), Stroke::dashed(GREY, 2.0, "4 3"));
        plot.points(&chain_points(&[target], dx), goal.clone());
        match k {
            0 => {
                let (eo, to) = other.positions(&chain, root);
                plot.polyline(&chain_points(&[root, eo, to], dx), Stroke::dashed(red, 2.0, "6 4"));
                plot.polyline(&chain_points(&[root, direct.elbow, direct.tip], dx), bone(blue));
                plot.points(&chain_points(&[root, direct.elbow, direct.tip], dx), joint.clone());
            }
            1 => {
                for s in route.iter().step_by(3) {
                    plot.polyline(&chain_points(&[root, s.elbow, s.tip], dx), faint(red));
                }
                let tips: Vec<DVec2> = route.iter().map(|s| s.tip).collect();
                plot.polyline(&chain_points(&tips, dx), Stroke::solid(red, 2.0));
                let last = route[route.len() - 1];
                plot.polyline(&chain_points(&[root, last.elbow, last.tip], dx), bone(red));
            }
            _ => {
                for s in path.steps.iter().step_by(4) {
                    plot.polyline(&chain_points(&[root, s.elbow, s.tip], dx), faint(green));
                }
                let tips: Vec<DVec2> =
                    std::iter::once(t0).chain(path.steps.iter().map(|s| s.tip)).collect();
                plot.polyline(&chain_points(&tips, dx), Stroke::solid(green, 2.0));
                let last = path.steps[path.steps.len() - 1];
                plot.polyline(&chain_points(&[root, last.elbow, last.tip], dx), bone(green));
            }
        }
    }
    plot.legend("start pose", LegendKey::Line(Stroke::dashed(GREY, 2.0, "4 3")));
    plot.legend("minimal motion", LegendKey::Line(bone(blue)));
    plot.legend("far branch, joint route", LegendKey::Line(bone(red)));
    plot.legend("motion path", LegendKey::Line(bone(green)));
    plot.legend("target", LegendKey::Marker(goal));
    let mut figure = Figure::new(f64::from(crate::gallery_surfaces::PICTURE.0))
        .title("Two bones: Chapter 21, Figures 21.10–21.12, from the solver");
    figure.panel(plot, 420.0);
    let caption = format!(
        "Bones of 1.0 and 0.8, the tip reaching from ({:.2}, {:.2}) to ({:.2}, {:.2}). The cosine \
         rule gives two elbows; the one nearer the current pose turns the joints {:.0}° in all, \
         the other {:.0}°. Interpolating the joint angles to the far branch swings the elbow \
         across: {:.0}° of joint travel and a tip path {:.2}× the straight line. The motion path \
         moves the tip along the line in 5 cm steps, each solved from the last, so it never \
         changes branch: {:.0}° of joint travel, a tip path {:.3}× the line.",
        t0.x,
        t0.y,
        target.x,
        target.y,
        direct_travel.to_degrees(),
        other_travel.to_degrees(),
        waste.joint_travel.to_degrees(),
        waste.ratio(),
        good.joint_travel.to_degrees(),
        good.ratio(),
    );
    Ok((figure.to_svg(), caption))
}

/// `IKapproach` converging on a 12-bone planar chain: the chain after
/// successive calls (fading in), and the distance to the target against
/// the call, on a log scale.
pub(crate) fn approach_figure() -> Result<(String, String), CliError> {
    use crate::plot::{Figure, LegendKey, Marker, Plot, Shape, Stroke, SERIES};
    use armature::anim::ik::{ik_approach, ApproachOptions, LinkagePose, PlanarChain};
    use glam::DVec2;
    let err = |e: armature::RigError| gallery_error(APPROACH, e.to_string());
    let lengths: Vec<f64> = (0..12).map(|k| 0.3 - 0.012 * f64::from(k)).collect();
    let chain =
        PlanarChain::new(&lengths, -100f64.to_radians(), 100f64.to_radians()).map_err(err)?;
    let target = DVec2::new(-0.9, 1.6);
    let effector = chain.effector(target);
    let mut pose = LinkagePose::zero(chain.linkage().len());
    let mut shots = vec![chain.points(&pose).map_err(err)?];
    let options = ApproachOptions { rate: 0.35, max_turn: 0.25 };
    let mut distances = Vec::new();
    for call in 1..=400usize {
        let step = ik_approach(chain.linkage(), &effector, &mut pose, &options).map_err(err)?;
        if distances.is_empty() {
            distances.push(step.before);
        }
        distances.push(step.after);
        if call <= 12 || call % 8 == 0 {
            shots.push(chain.points(&pose).map_err(err)?);
        }
        if !step.moved || step.after < 1e-9 {
            break;
        }
    }
    let reached_at = distances.iter().position(|&d| d < 1e-6);
    let mut pic = Plot::new("the chain after each call").equal_aspect(true).axes(false);
    let n = shots.len();
    for (k, pts) in shots.iter().enumerate() {
        let o = 0.15 + 0.85 * k as f64 / (n - 1).max(1) as f64;
        let stroke = Stroke::solid(SERIES[1], if k + 1 == n { 3.0 } else { 1.4 }).with_opacity(o);
        pic.polyline(&chain_points(pts, 0.0), stroke);
    }
    pic.points(&chain_points(&[target], 0.0), Marker::hollow(Shape::Diamond, 7.0, SERIES[0]));
    pic.legend("target", LegendKey::Marker(Marker::hollow(Shape::Diamond, 7.0, SERIES[0])));
    let log: Vec<[f64; 2]> = distances
        .iter()
        .enumerate()
        .filter(|(_, d)| **d > 0.0)
        .map(|(k, d)| [k as f64, d.log10()])
        .collect();
    let mut conv = Plot::new("distance to the target against the call")
        .x_label("calls of ik_approach")
        .y_label("log10 distance (m)");
    conv.polyline(&log, Stroke::solid(SERIES[1], 2.0));
    conv.points(&log, Marker::new(Shape::Circle, 2.5, SERIES[1]));
    let mut figure = Figure::new(f64::from(crate::gallery_surfaces::PICTURE.0))
        .title("IKapproach (Exercise 21.2) on a 12-bone chain");
    figure.panel(pic, 420.0);
    figure.panel(conv, 300.0);
    let strictly = distances.windows(2).all(|w| w[1] < w[0] || w[0] < 1e-9);
    let caption = format!(
        "Twelve hinged bones ({:.2} m long in all, each joint within ±100°) start straight along \
         x; each call of <code>ik_approach</code> turns every joint a little toward the target \
         (rate 0.35, at most 0.25 rad per joint per call). The distance {} on every call and \
         falls below 1e-6 m after {} calls.",
        chain.reach(),
        if strictly { "falls" } else { "does not always fall" },
        reached_at.map_or_else(|| "more than 400".to_owned(), |k| k.to_string()),
    );
    Ok((figure.to_svg(), caption))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_two_bone_figure_shows_the_waste_and_its_absence() {
        let (svg, caption) = two_bone_figure().unwrap();
        assert!(svg.starts_with("<svg") && !svg.contains("NaN"), "{svg}");
        // The caption quotes the measured ratios: the joint-space route
        // wastes, the motion path hugs the line.
        let ratios: Vec<f64> = caption
            .split("a tip path ")
            .skip(1)
            .map(|t| t.split('×').next().unwrap().trim().parse().unwrap())
            .collect();
        assert_eq!(ratios.len(), 2, "{caption}");
        assert!(ratios[0] > 1.2, "{caption}");
        assert!(ratios[1] < 1.01, "{caption}");
    }

    #[test]
    fn the_approach_figure_converges_monotonically() {
        let (svg, caption) = approach_figure().unwrap();
        assert!(svg.starts_with("<svg") && !svg.contains("NaN"));
        assert!(caption.contains("distance falls on every call"), "{caption}");
        assert!(!caption.contains("more than 400"), "{caption}");
    }
}
