//! `armature gallery`: one SVG plot and JSON description per curve technique,
//! the surfaces of [`crate::gallery_surfaces`] (mesh, PNG, scene file), the
//! simulations of [`crate::gallery_sim`] (animated mesh, PNG, description),
//! and an `index.html` showing them all.
//!
//! Every figure is built from its [`CurveDescription`], the same data that is
//! written next to it, so each JSON file is exactly what `armature eval`
//! accepts as its `curve` field. The panels come from [`armature_plot::curve`]
//! (shared with the studio's SVG export); basis functions are computed with
//! [`basis_recursive`] (the readable Cox–de Boor reference), not the fast
//! triangular scheme the curves evaluate with, so the two plots cross-check
//! each other.

use crate::error::CliError;
use crate::plot::{
    Anchor, Figure, LegendKey, Marker, Plot, Shape, Stroke, TextStyle, GREY, INK, LIGHT, SERIES,
};
use armature::curve::{
    basis_recursive, BezierCurve, CatmullRom, Ends, NurbsCurve, Parameterization,
};
use armature::desc::{
    ArcDescription, CircleDescription, Curve, CurveDescription, EllipseDescription,
    NurbsDescription,
};
use armature_plot::curve::{
    basis_curve, basis_frame, basis_panel, control_points, curve_panel, label, polygon_stroke,
    sample, xy2, BASIS_H, CURVE_H, WIDTH,
};
use glam::{DVec2, DVec3};
use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt::Write as _;
use std::path::Path;

/// One gallery entry: a picture, its caption and the descriptions behind it.
#[derive(Debug)]
pub(crate) struct Entry {
    /// File stem (`circle` → `circle.svg`, `circle.json`).
    pub name: &'static str,
    /// Heading in the index.
    pub title: &'static str,
    /// What to look at (plain text).
    pub caption: String,
    /// The SVG document.
    pub svg: String,
    /// `(file stem, description)` of every curve shown.
    pub descriptions: Vec<(String, CurveDescription)>,
}

/// `armature gallery -o DIR`.
pub(crate) fn run(out: &Path) -> Result<(), CliError> {
    let entries = entries()?;
    let surfaces = crate::gallery_surfaces::entries()?;
    std::fs::create_dir_all(out)
        .map_err(|source| CliError::Write { what: out.display().to_string(), source })?;
    refuse_links(out, &output_names(&entries, &surfaces))?;
    let write = |name: &str, text: &str| -> Result<(), CliError> {
        let path = out.join(name);
        crate::export::write_file(&path, text.as_bytes())?;
        println!("{}", path.display());
        Ok(())
    };
    for e in &entries {
        write(&format!("{}.svg", e.name), &e.svg)?;
        for (stem, desc) in &e.descriptions {
            let json = serde_json::to_string(desc).map_err(|err| CliError::Write {
                what: format!("{stem}.json"),
                source: err.into(),
            })?;
            write(&format!("{stem}.json"), &one_field_per_line(&json))?;
        }
    }
    crate::gallery_surfaces::write(out, &surfaces)?;
    let simulations = crate::gallery_sim::write(out)?;
    let water = crate::gallery_water::write(out)?;
    let characters = crate::gallery_anim::write(out)?;
    let ik = crate::gallery_ik::write(out)?;
    let ragdolls = crate::gallery_ragdoll::write(out)?;
    crate::models::write_models(out)?;
    let sections = crate::gallery_surfaces::index_section(&surfaces)
        + &simulations
        + &water
        + &characters
        + &ik
        + &ragdolls;
    write("index.html", &index_html(&entries, &sections))
}

/// One baked piece of a gallery section (water, ragdolls): an example
/// description baked for `seconds` as `armature sim` bakes it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BakedEntry {
    /// File stem.
    pub name: &'static str,
    /// Heading in the index.
    pub title: &'static str,
    /// What to look at.
    pub caption: &'static str,
    /// The description (the example file's text).
    pub file: &'static str,
    /// Seconds baked.
    pub seconds: f64,
}

/// Every file the gallery writes, relative to its folder.
fn output_names(
    entries: &[Entry],
    surfaces: &[crate::gallery_surfaces::SurfaceEntry],
) -> Vec<String> {
    let mut names = vec!["index.html".to_owned(), "models".to_owned()];
    for e in entries {
        names.push(format!("{}.svg", e.name));
        names.extend(e.descriptions.iter().map(|(stem, _)| format!("{stem}.json")));
    }
    for e in surfaces {
        let n = e.name;
        names.extend([
            format!("{n}.json"),
            format!("{n}.{}", crate::export::GALLERY_FORMAT),
            format!("{n}.png"),
        ]);
    }
    names.extend(crate::gallery_sim::output_names());
    names.extend(crate::gallery_water::output_names());
    names.extend(crate::gallery_anim::output_names());
    names.extend(crate::gallery_ik::output_names());
    names.extend(crate::gallery_ragdoll::output_names());
    names.extend(crate::models::FILES.iter().map(|f| format!("models/{f}")));
    names
}

/// Refuse to run when one of the names the gallery writes in `out` is a
/// symbolic link: some of its files are written in place, and a planted
/// link would make the gallery overwrite the link's target.
fn refuse_links(out: &Path, names: &[String]) -> Result<(), CliError> {
    for name in names {
        let path = out.join(name);
        let is_link = std::fs::symlink_metadata(&path).is_ok_and(|m| m.file_type().is_symlink());
        if is_link {
            return Err(CliError::Write {
                what: path.display().to_string(),
                source: std::io::Error::other(
                    "it is a symbolic link; the gallery writes its own files and does not \
                     write through links (remove the link or choose another folder)",
                ),
            });
        }
    }
    Ok(())
}

/// Every figure, in gallery order.
pub(crate) fn entries() -> Result<Vec<Entry>, CliError> {
    Ok(vec![
        nurbs_book_example()?,
        seed_example()?,
        double_knot()?,
        weights()?,
        conic(
            "circle",
            "Exact circle",
            "The full circle as four rational quadratic arcs: 9 control points on a square, \
             corner weights √2/2, double knots at the quarter points. The rational basis \
             R_{i,2} (dashed) differs from the polynomial N_{i,2} (solid) only where a corner \
             weight pulls.",
            CurveDescription::Circle(CircleDescription {
                center: vec![0.0, 0.0],
                radius: 1.0,
                x_axis: None,
                y_axis: None,
            }),
        )?,
        conic(
            "arc-270",
            "270° arc",
            "A 270° circular arc: three 90° rational quadratic segments joined at double knots \
             (u = 1/3, 2/3), each middle weight cos 45°.",
            CurveDescription::Arc(ArcDescription {
                center: vec![0.0, 0.0],
                radius: 1.0,
                start_angle_radians: 0.0,
                end_angle_radians: 3.0 * FRAC_PI_2,
                x_axis: None,
                y_axis: None,
            }),
        )?,
        conic(
            "ellipse",
            "Ellipse",
            "An ellipse with semi-axes 2 and 1, turned by 30°: the affine image of the exact \
             circle, so the same knots and weights make it exact too.",
            CurveDescription::Ellipse(EllipseDescription {
                center: vec![0.0, 0.0],
                radii: [2.0, 1.0],
                x_axis: Some(vec![(PI / 6.0).cos(), (PI / 6.0).sin()]),
                y_axis: Some(vec![-(PI / 6.0).sin(), (PI / 6.0).cos()]),
                start_angle_radians: None,
                end_angle_radians: None,
            }),
        )?,
        helix()?,
        bezier()?,
        catmull_rom()?,
    ])
}

// ---------------------------------------------------------------------------
// The figures.

fn nurbs_book_example() -> Result<Entry, CliError> {
    let desc = nurbs(
        2,
        &[0., 0., 0., 1., 2., 3., 4., 4., 5., 5., 5.],
        &[
            [0.0, 0.0],
            [1.0, 2.0],
            [2.5, 2.6],
            [3.5, 0.6],
            [5.0, 0.2],
            [6.0, 2.2],
            [7.5, 2.4],
            [8.0, 0.5],
        ],
    );
    let curve = nurbs2("nurbs-book-ex2.3", &desc)?;
    let kv = curve.knot_vector();
    let u = 2.5;
    let n: Vec<f64> = (2..=4).map(|i| basis_recursive(i, 2, u, kv)).collect();
    let mut fig = Figure::new(WIDTH).title("The NURBS Book, Example 2.3");
    let mut top = curve_panel("Quadratic B-spline on U = {0,0,0,1,2,3,4,4,5,5,5}", &curve, xy2);
    let c = curve.point(u);
    let m = Marker::new(Shape::Circle, 5.5, INK);
    top.points(&[[c.x, c.y]], m.clone());
    top.legend("C(2.5) =", LegendKey::Marker(m));
    top.legend("   ⅛P_{2} + ¾P_{3} + ⅛P_{4}", LegendKey::Text);
    fig.panel(top, CURVE_H);
    let mut bottom = basis_panel("Basis functions N_{i,2}(u)", kv, None, "u");
    bottom.vline(u, Stroke::dashed(INK, 1.0, "2 3"));
    bottom.label([u, 1.0], "u = 2.5", label(INK).offset(4.0, -2.0));
    fig.panel(bottom, BASIS_H);
    Ok(Entry {
        name: "nurbs-book-ex2.3",
        title: "The NURBS Book, Example 2.3",
        caption: format!(
            "Degree 2 on U = {{0,0,0,1,2,3,4,4,5,5,5}}, 8 control points. The double knot at \
             u = 4 leaves the curve only C⁰ there: it passes through P₅ and may turn a corner. \
             At u = 2.5 the \
             non-zero basis functions are N_{{2,2}} = {}, N_{{3,2}} = {}, N_{{4,2}} = {}, so \
             C(2.5) = ⅛P₂ + ¾P₃ + ⅛P₄.",
            n[0], n[1], n[2]
        ),
        svg: fig.to_svg(),
        descriptions: vec![("nurbs-book-ex2.3".to_owned(), desc)],
    })
}

fn seed_example() -> Result<Entry, CliError> {
    let desc = nurbs(
        2,
        &[0., 0., 0., 0.2, 0.5, 0.8, 1., 1., 1.],
        &[[0.0, 0.0], [0.6, 1.6], [1.8, 2.0], [2.6, 0.4], [3.8, 0.2], [4.4, 1.7]],
    );
    let curve = nurbs2("clamped-quadratic", &desc)?;
    let mut fig = Figure::new(WIDTH).title("Clamped quadratic B-spline");
    fig.panel(curve_panel("Clamped quadratic B-spline", &curve, xy2), CURVE_H);
    fig.panel(basis_panel("Basis functions N_{i,2}(u)", curve.knot_vector(), None, "u"), BASIS_H);
    Ok(Entry {
        name: "clamped-quadratic",
        title: "Clamped quadratic B-spline",
        caption: "Knots 0, 0.2, 0.5, 0.8, 1 clamped (end knots tripled), degree 2, 6 control \
                  points. The curve starts and ends at its end control points and is tangent to \
                  the control polygon there; each knot span is influenced by 3 control points."
            .to_owned(),
        svg: fig.to_svg(),
        descriptions: vec![("clamped-quadratic".to_owned(), desc)],
    })
}

fn double_knot() -> Result<Entry, CliError> {
    let desc = nurbs(
        3,
        &[0., 0., 0., 0., 1., 2., 2., 3., 4., 4., 4., 4.],
        &[
            [0.0, 0.0],
            [0.8, 1.8],
            [2.2, 2.2],
            [3.2, 0.6],
            [4.2, 0.6],
            [5.2, 2.2],
            [6.6, 1.8],
            [7.4, 0.0],
        ],
    );
    let curve = nurbs2("cubic-double-knot", &desc)?;
    let mut fig = Figure::new(WIDTH).title("Cubic B-spline with a double knot");
    let mut top = curve_panel("Cubic B-spline, double knot at u = 2", &curve, xy2);
    let c = curve.point(2.0);
    top.label(
        [c.x, c.y],
        "u = 2 (×2): C¹ only",
        label(INK).offset(0.0, 22.0).anchor(Anchor::Middle),
    );
    fig.panel(top, CURVE_H);
    fig.panel(basis_panel("Basis functions N_{i,3}(u)", curve.knot_vector(), None, "u"), BASIS_H);
    Ok(Entry {
        name: "cubic-double-knot",
        title: "Cubic B-spline with a double interior knot",
        caption: "Degree 3 on U = {0,0,0,0,1,2,2,3,4,4,4,4}. A knot of multiplicity 2 in a cubic \
                  leaves continuity C^{3−2} = C¹ at u = 2: the tangent is still continuous but the \
                  curvature jumps, and only 2 basis functions are non-zero there."
            .replace("C^{3−2}", "C³⁻²"),
        svg: fig.to_svg(),
        descriptions: vec![("cubic-double-knot".to_owned(), desc)],
    })
}

fn weights() -> Result<Entry, CliError> {
    const NAME: &str = "weights";
    let knots = [0., 0., 0., 0., 0.25, 0.5, 0.75, 1., 1., 1., 1.];
    let pts = [[0.0, 0.0], [0.5, 1.6], [1.8, 2.2], [3.0, 3.2], [4.2, 2.2], [5.5, 1.6], [6.0, 0.0]];
    let varied = 3;
    let family = [0.25, 1.0, 4.0];
    let mut curves = Vec::new();
    let mut descriptions = Vec::new();
    for w in family {
        let mut weights = vec![1.0; pts.len()];
        weights[varied] = w;
        let desc = CurveDescription::Nurbs(NurbsDescription {
            degree: 3,
            knots: knots.to_vec(),
            control_points: pts.iter().map(|p| p.to_vec()).collect(),
            weights: Some(weights),
        });
        curves.push(nurbs2(NAME, &desc)?);
        descriptions.push((format!("{NAME}-w{w}"), desc));
    }
    let mut fig = Figure::new(WIDTH).title("The effect of one weight");
    let mut top = Plot::new("Cubic NURBS, weight w_{3} of P_{3} = 0.25, 1, 4")
        .equal_aspect(true)
        .x_label("x")
        .y_label("y");
    let poly: Vec<[f64; 2]> = pts.to_vec();
    top.polyline(&poly, polygon_stroke());
    top.legend("control polygon", LegendKey::Line(polygon_stroke()));
    // The points C(u*) of the family lie on one line through P_3 (projective invariance).
    let u_star = 0.5;
    let on_line: Vec<[f64; 2]> = curves.iter().map(|c| xy2(c.point(u_star))).collect();
    let mut ray = on_line.clone();
    ray.push(pts[varied]);
    ray.sort_by(|a, b| a[1].total_cmp(&b[1]));
    top.polyline(&ray, Stroke::dashed(INK, 1.0, "2 3"));
    for (k, (c, w)) in curves.iter().zip(family).enumerate() {
        let color = SERIES[k % SERIES.len()];
        let s = Stroke::solid(color, 2.4);
        top.polyline(&sample(c).into_iter().map(xy2).collect::<Vec<_>>(), s.clone());
        top.legend(&format!("w_{{3}} = {w}"), LegendKey::Line(s));
        top.points(&[on_line[k]], Marker::new(Shape::Circle, 4.0, color));
    }
    top.legend("C(0.5) of each", LegendKey::Marker(Marker::new(Shape::Circle, 4.0, GREY)));
    control_points(&mut top, &pts.iter().map(|p| DVec2::from_array(*p)).collect::<Vec<_>>(), xy2);
    fig.panel(top, CURVE_H);
    let kv = curves[0].knot_vector();
    let mut bottom = basis_frame("Rational basis R_{3,3}(u) for each weight", kv, "u");
    for i in 0..kv.num_control_points() {
        let s = Stroke::solid(LIGHT, 1.4);
        bottom.polyline(&basis_curve(kv, i, None), s);
    }
    bottom.legend("N_{i,3}(u)", LegendKey::Line(Stroke::solid(LIGHT, 1.4)));
    for (k, (c, w)) in curves.iter().zip(family).enumerate() {
        let s = Stroke::solid(SERIES[k % SERIES.len()], 2.0);
        bottom.polyline(&basis_curve(kv, varied, Some(&c.to_weights())), s.clone());
        bottom.legend(&format!("R_{{3,3}}, w_{{3}} = {w}"), LegendKey::Line(s));
    }
    fig.panel(bottom, BASIS_H);
    Ok(Entry {
        name: NAME,
        title: "The effect of one weight",
        caption: "The same cubic with the weight of P₃ set to 0.25, 1 and 4. A larger weight \
                  pulls the curve towards its control point, a smaller one pushes it away; only \
                  the 4 spans where N_{3,3} is non-zero change. The points C(0.5) of the family \
                  lie on one straight line through P₃. Below: R_{3,3} grows with w₃ while the \
                  polynomial basis (grey) stays the same. w = 1 is the plain B-spline."
            .replace("N_{3,3}", "N₃,₃")
            .replace("R_{3,3}", "R₃,₃"),
        svg: fig.to_svg(),
        descriptions,
    })
}

fn conic(
    name: &'static str,
    title: &'static str,
    caption: &str,
    desc: CurveDescription,
) -> Result<Entry, CliError> {
    let curve = nurbs2(name, &desc)?;
    let mut fig = Figure::new(WIDTH).title(title);
    fig.panel(curve_panel(title, &curve, xy2), CURVE_H);
    fig.panel(
        basis_panel(
            "Basis functions N_{i,2}(u), solid, and rational basis R_{i,2}(u), dashed",
            curve.knot_vector(),
            Some(&curve.to_weights()),
            "u",
        ),
        BASIS_H,
    );
    Ok(Entry {
        name,
        title,
        caption: caption.replace("R_{i,2}", "Rᵢ,₂").replace("N_{i,2}", "Nᵢ,₂"),
        svg: fig.to_svg(),
        descriptions: vec![(name.to_owned(), desc)],
    })
}

fn helix() -> Result<Entry, CliError> {
    const NAME: &str = "helix";
    // Two turns around the z axis, control points every 45° on a helix of
    // radius r rising h per turn.
    let (r, h) = (2.0, 1.6);
    let steps = 16;
    let pts: Vec<[f64; 3]> = (0..=steps)
        .map(|i| {
            let a = i as f64 * PI / 4.0;
            [r * a.cos(), r * a.sin(), h * a / (2.0 * PI)]
        })
        .collect();
    let desc = CurveDescription::Nurbs(NurbsDescription {
        degree: 3,
        knots: clamped_uniform_knots(3, pts.len()),
        control_points: pts.iter().map(|p| p.to_vec()).collect(),
        weights: None,
    });
    let curve = match desc.to_curve() {
        Ok(Curve::Dim3(c)) => c,
        Ok(Curve::Dim2(_)) => return Err(gallery_error(NAME, "expected 3-D points")),
        Err(e) => return Err(gallery_error(NAME, e)),
    };
    let mut fig = Figure::new(WIDTH).title("Helix-like cubic B-spline in 3-D");
    let mut top = curve_panel("3-D cubic B-spline, cabinet oblique projection", &curve, oblique)
        .axes(false)
        .x_label("")
        .y_label("");
    // Shadow on the floor z = -1.5 and an axis triad, for depth.
    let floor = -0.6 * h;
    let shadow: Vec<[f64; 2]> =
        sample(&curve).into_iter().map(|p| oblique(DVec3::new(p.x, p.y, floor))).collect();
    top.polyline(&shadow, Stroke::solid(LIGHT, 2.0));
    top.legend(&format!("shadow on z = {floor}"), LegendKey::Line(Stroke::solid(LIGHT, 2.0)));
    let o = DVec3::new(-1.35 * r, -r, floor);
    for (axis, name) in [(DVec3::X, "x"), (DVec3::Y, "y"), (DVec3::Z, "z")] {
        let tip = o + axis * 0.8;
        top.polyline(&[oblique(o), oblique(tip)], Stroke::solid(GREY, 1.4));
        top.label(oblique(tip), name, label(GREY).offset(3.0, 4.0));
    }
    fig.panel(top, CURVE_H);
    fig.panel(basis_panel("Basis functions N_{i,3}(u)", curve.knot_vector(), None, "u"), BASIS_H);
    Ok(Entry {
        name: NAME,
        title: "Helix-like cubic B-spline in 3-D",
        caption: "A clamped uniform cubic whose 17 control points sit every 45° on two turns of \
                  a helix around the z axis. Drawn in cabinet oblique projection (x right, z up, \
                  y receding at 45° with half length); the grey shadow is the curve dropped onto \
                  the floor z = −0.96. The curve stays inside the helix of its control points, as \
                  the convex-hull property demands."
            .to_owned(),
        svg: fig.to_svg(),
        descriptions: vec![(NAME.to_owned(), desc)],
    })
}

fn bezier() -> Result<Entry, CliError> {
    const NAME: &str = "bezier-de-casteljau";
    let pts = vec![
        DVec2::new(0.0, 0.0),
        DVec2::new(0.6, 2.4),
        DVec2::new(2.6, 3.0),
        DVec2::new(4.2, 0.4),
        DVec2::new(5.4, 1.8),
    ];
    let bez = BezierCurve::new(pts).map_err(|e| gallery_error(NAME, e))?;
    let desc = CurveDescription::from(&bez);
    let curve = nurbs2(NAME, &desc)?;
    let t = 0.4;
    let mut fig = Figure::new(WIDTH).title("Bezier curve and de Casteljau's construction");
    let mut top =
        curve_panel(&format!("Quartic Bezier curve, de Casteljau at t = {t}"), &curve, xy2);
    let levels = bez.de_casteljau(t);
    let depth = levels.len().saturating_sub(1).max(1);
    for (k, level) in levels.iter().enumerate().skip(1) {
        let color = SERIES[(k - 1) % SERIES.len()];
        let pl: Vec<[f64; 2]> = level.iter().map(|p| xy2(*p)).collect();
        if level.len() > 1 {
            top.polyline(&pl, Stroke::solid(color, 1.3).with_opacity(0.9));
        }
        let size = if k == depth { 5.5 } else { 3.5 };
        top.points(&pl, Marker::new(Shape::Square, size, color));
        let text = if k == depth {
            format!("C({t}) = b_{{0}}^{{{k}}}")
        } else {
            format!("level {k}: b_{{i}}^{{{k}}}")
        };
        top.legend(
            &text,
            LegendKey::LineMarker(
                Stroke::solid(color, 1.3),
                Marker::new(Shape::Square, 3.5, color),
            ),
        );
    }
    fig.panel(top, CURVE_H);
    fig.panel(
        basis_panel(
            "Bernstein polynomials B_{i,4}(t) = N_{i,4}(t) on {0,0,0,0,0,1,1,1,1,1}",
            curve.knot_vector(),
            None,
            "t",
        ),
        BASIS_H,
    );
    Ok(Entry {
        name: NAME,
        title: "Bezier curve and de Casteljau's construction",
        caption: format!(
            "A quartic Bezier curve (5 control points). De Casteljau's algorithm finds C({t}) by \
             repeated linear interpolation at ratio {t}: each level of the construction has one \
             point fewer, the last is the curve point. The two sides of the triangle are the \
             control polygons of the halves [0, {t}] and [{t}, 1]. As a B-spline the curve has \
             knots 0 and 1 of multiplicity 5 and its basis is the Bernstein basis."
        ),
        svg: fig.to_svg(),
        descriptions: vec![(NAME.to_owned(), desc)],
    })
}

fn catmull_rom() -> Result<Entry, CliError> {
    const NAME: &str = "catmull-rom";
    let pts = vec![
        DVec2::new(1.0, 2.8),
        DVec2::new(2.9, 0.5),
        DVec2::new(0.3, 0.3),
        DVec2::new(4.9, 0.6),
        DVec2::new(4.9, 1.8),
    ];
    let kinds = [
        (Parameterization::Uniform, "uniform (α = 0)"),
        (Parameterization::Centripetal, "centripetal (α = ½)"),
        (Parameterization::Chordal, "chordal (α = 1)"),
    ];
    let mut fig = Figure::new(WIDTH).title("Catmull-Rom parameterisations");
    let mut top = Plot::new(&format!("Catmull-Rom splines through the same {} points", pts.len()))
        .equal_aspect(true)
        .x_label("x")
        .y_label("y");
    let mut descriptions = Vec::new();
    let mut bases = Vec::new();
    for (k, (param, label_text)) in kinds.iter().enumerate() {
        let cr =
            CatmullRom::new(pts.clone(), *param, Ends::Open).map_err(|e| gallery_error(NAME, e))?;
        let desc = CurveDescription::from(&cr);
        let curve = nurbs2(NAME, &desc)?;
        let color = SERIES[k % SERIES.len()];
        // The exact B-spline form's control polygon (the Bezier handles), faint.
        let cps: Vec<[f64; 2]> = curve.to_control_points().into_iter().map(xy2).collect();
        top.polyline(&cps, Stroke::dashed(color, 1.0, "3 3").with_opacity(0.35));
        top.points(&cps, Marker::new(Shape::Circle, 2.2, color));
        let s = Stroke::solid(color, 2.4);
        top.polyline(&sample(&curve).into_iter().map(xy2).collect::<Vec<_>>(), s.clone());
        top.legend(label_text, LegendKey::Line(s));
        let name = format!("{NAME}-{}", ["uniform", "centripetal", "chordal"][k]);
        descriptions.push((name, desc));
        bases.push((curve, *label_text, color));
    }
    top.legend(
        "B-spline control points",
        LegendKey::LineMarker(
            Stroke::dashed(GREY, 1.0, "3 3"),
            Marker::new(Shape::Circle, 2.2, GREY),
        ),
    );
    let interp: Vec<[f64; 2]> = pts.iter().map(|p| xy2(*p)).collect();
    top.points(&interp, Marker::new(Shape::Circle, 5.0, INK));
    for (i, p) in interp.iter().enumerate() {
        top.label(*p, &format!("P_{{{i}}}"), label(INK).offset(8.0, -7.0));
    }
    top.legend("points = knots C(t_{i})", LegendKey::Marker(Marker::new(Shape::Circle, 5.0, INK)));
    // Where each misbehaves (positions for these points).
    let note = |color: &str| TextStyle::new(color, 11.5).anchor(Anchor::Middle);
    top.label([5.5, 1.25], "overshoot", note(SERIES[0]));
    top.label([3.0, -0.3], "wide swing", note(SERIES[2]));
    fig.panel(top, CURVE_H);
    for (curve, text, _) in &bases {
        fig.panel(
            basis_panel(
                &format!("{text}: N_{{i,3}}(t) of the exact B-spline form"),
                curve.knot_vector(),
                None,
                "t",
            ),
            BASIS_H * 0.8,
        );
    }
    Ok(Entry {
        name: NAME,
        title: "Catmull-Rom: uniform, centripetal, chordal",
        caption: "Three Catmull-Rom splines through the same points, differing only in how the \
                  parameter advances between points: by 1 (uniform), by √distance (centripetal) \
                  or by distance (chordal). Uniform overshoots on the short segment P₃P₄ (and \
                  crosses itself just after P₃); chordal swings wide on the long segment P₂P₃ that follows a \
                  short one; centripetal stays close to the points, and is the only one of the \
                  family that never forms a cusp or self-intersection within a segment (Yuksel, \
                  Schaefer & Keyser 2011). Each is an exact cubic B-spline with double \
                  interior knots at the point parameters; the panels below show those bases."
            .to_owned(),
        svg: fig.to_svg(),
        descriptions,
    })
}

// ---------------------------------------------------------------------------
// Building blocks.

/// Cabinet oblique projection: x to the right, z up, y receding at 45° with half length.
fn oblique(p: DVec3) -> [f64; 2] {
    let k = 0.5 * std::f64::consts::FRAC_1_SQRT_2;
    [p.x + k * p.y, p.z + k * p.y]
}

fn nurbs(degree: usize, knots: &[f64], pts: &[[f64; 2]]) -> CurveDescription {
    CurveDescription::Nurbs(NurbsDescription {
        degree,
        knots: knots.to_vec(),
        control_points: pts.iter().map(|p| p.to_vec()).collect(),
        weights: None,
    })
}

fn clamped_uniform_knots(p: usize, n: usize) -> Vec<f64> {
    let spans = n - p;
    let mut k = vec![0.0; p + 1];
    k.extend((1..spans).map(|i| i as f64 / spans as f64));
    k.extend(vec![1.0; p + 1]);
    k
}

fn nurbs2(name: &str, desc: &CurveDescription) -> Result<NurbsCurve<DVec2>, CliError> {
    match desc.to_curve() {
        Ok(Curve::Dim2(c)) => Ok(c),
        Ok(Curve::Dim3(_)) => Err(gallery_error(name, "expected 2-D points")),
        Err(e) => Err(gallery_error(name, e)),
    }
}

fn gallery_error(name: &str, message: impl std::fmt::Display) -> CliError {
    CliError::Gallery { name: name.to_owned(), message: message.to_string() }
}

/// Compact JSON with one top-level field per line.
fn one_field_per_line(json: &str) -> String {
    let mut out = String::with_capacity(json.len() + 64);
    let mut depth = 0usize;
    let mut in_string = false;
    let mut escaped = false;
    for c in json.chars() {
        if in_string {
            out.push(c);
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_string = false;
            }
            continue;
        }
        match c {
            '"' => {
                in_string = true;
                out.push(c);
            }
            '{' | '[' => {
                depth += 1;
                out.push(c);
                if depth == 1 && c == '{' {
                    out.push_str("\n  ");
                }
            }
            '}' | ']' => {
                if depth == 1 && c == '}' {
                    out.push('\n');
                }
                depth = depth.saturating_sub(1);
                out.push(c);
            }
            ',' if depth == 1 => out.push_str(",\n  "),
            ':' if depth == 1 => out.push_str(": "),
            ',' => out.push_str(", "),
            c => out.push(c),
        }
    }
    out.push('\n');
    out
}

fn index_html(entries: &[Entry], surfaces: &str) -> String {
    let esc = crate::plot::escape;
    let mut s = String::from(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>armature — gallery</title>
<style>
  body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; color: #202124; margin: 2rem auto; max-width: 1640px; padding: 0 1rem; }
  h1 { font-size: 1.6rem; margin-bottom: 0.2rem; }
  p.lead { color: #5f6368; margin-top: 0; }
  main { display: grid; grid-template-columns: repeat(auto-fill, minmax(780px, 1fr)); gap: 2rem; }
  figure { margin: 0; border: 1px solid #e3e5e8; border-radius: 6px; padding: 0.8rem; background: #fff; }
  figure img { width: 100%; height: auto; display: block; }
  figcaption { margin-top: 0.6rem; line-height: 1.45; font-size: 0.95rem; }
  figcaption h2 { font-size: 1.05rem; margin: 0 0 0.3rem; }
  figcaption .files { color: #5f6368; font-size: 0.85rem; margin-top: 0.4rem; }
  code { font-size: 0.85rem; }
</style>
</head>
<body>
<h1>armature — gallery: curves</h1>
<p class="lead"><a href="index.html#surfaces">Surfaces</a>, <a href="index.html#simulations">simulations</a>, <a href="index.html#water">water</a>, <a href="index.html#characters">characters</a>, <a href="index.html#ik">inverse kinematics</a> and <a href="index.html#ragdoll">ragdolls</a> below.</p>
<p class="lead">Every curve technique of the library, drawn from the JSON description next to it
(each one is a valid <code>curve</code> for <code>armature eval</code>). Knots are marked on the
curves as hollow diamonds; the lower panels plot the basis functions over the domain, coloured
like their control points, computed with the Cox–de Boor recursion.</p>
<main>
"#,
    );
    for e in entries {
        let files = e
            .descriptions
            .iter()
            .map(|(stem, _)| format!(r#"<a href="{0}.json"><code>{0}.json</code></a>"#, esc(stem)))
            .collect::<Vec<_>>()
            .join(", ");
        let _ = write!(
            s,
            r#"<figure id="{name}">
<a href="{name}.svg"><img src="{name}.svg" alt="{title}"></a>
<figcaption><h2>{title}</h2>{caption}<div class="files">Description: {files}</div></figcaption>
</figure>
"#,
            name = esc(e.name),
            title = esc(e.title),
            caption = esc(&e.caption),
        );
    }
    s.push_str("</main>\n");
    s.push_str(surfaces);
    s.push_str("</body>\n</html>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_figure_builds_and_its_descriptions_load() {
        let entries = entries().unwrap();
        assert!(entries.len() >= 10);
        for e in &entries {
            assert!(e.svg.starts_with("<svg") && e.svg.contains("</svg>"), "{}", e.name);
            assert!(!e.svg.contains("NaN") && !e.svg.contains("inf"), "{}", e.name);
            for (stem, d) in &e.descriptions {
                let json = one_field_per_line(&serde_json::to_string(d).unwrap());
                let back: CurveDescription = serde_json::from_str(&json).unwrap();
                assert_eq!(&back, d, "{stem}");
                back.validate().unwrap();
            }
        }
    }

    #[test]
    fn json_layout_keeps_the_data() {
        let j = r#"{"kind":"nurbs","knots":[0.0,1.0],"s":"a,\"b"}"#;
        let out = one_field_per_line(j);
        assert_eq!(
            out,
            "{\n  \"kind\": \"nurbs\",\n  \"knots\": [0.0, 1.0],\n  \"s\": \"a,\\\"b\"\n}\n"
        );
    }
}
