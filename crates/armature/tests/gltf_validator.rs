//! Every kind of glTF file `armature::io` writes passes the Khronos glTF
//! validator (npm `gltf-validator`, run by `tests/gltf/validate.mjs`) with no
//! errors and no warnings, morph-target animations and skins with
//! skeletal clips (`STEP`, `LINEAR`, `CUBICSPLINE`) included. Never
//! skipped: without Node.js or the package it fails with the install command.

#![cfg(feature = "io")]

mod morph_grid;

use armature::anim::{Clip, Interpolation, Joint, JointTracks, Skeleton, SkinWeights, Track};
use armature::io::{self, Material, Node, Scene, SkinBinding};
use armature::mesh::{tessellate, Mesh, StripForm, TessellationOptions, Topology};
use glam::{DVec3, Mat4, Quat, Vec3};
use std::path::{Path, PathBuf};
use std::process::Command;

const INSTALL_HINT: &str = "npm ci --prefix tests/gltf";

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn mesh_of(surface: &dyn armature::surface::Surface, options: TessellationOptions) -> Mesh {
    let mut m = Mesh::new();
    tessellate(surface, &options, &mut m).unwrap();
    m
}

fn open_sphere_for_skins() -> Mesh {
    let sphere = armature::surface::sphere(DVec3::ZERO, DVec3::Z, 1.0).unwrap();
    mesh_of(&sphere, TessellationOptions::uniform(8, 4))
}

fn scenes() -> Vec<(&'static str, Scene)> {
    let sphere = armature::surface::sphere(DVec3::ZERO, DVec3::Z, 1.0).unwrap();
    let torus = armature::surface::torus(DVec3::ZERO, DVec3::Z, 2.0, 0.6).unwrap();
    let sphere_mesh = mesh_of(&sphere, TessellationOptions::adaptive(1e-3));
    let open_sphere = mesh_of(&sphere, TessellationOptions::uniform(24, 12).with_weld(false));
    let torus_mesh = mesh_of(&torus, TessellationOptions::uniform(48, 24));
    let torus_strips = mesh_of(
        &torus,
        TessellationOptions::uniform(32, 16)
            .with_topology(Topology::TriangleStrip(StripForm::Restart)),
    );
    // More than 65 535 vertices: u32 indices.
    let big = mesh_of(&torus, TessellationOptions::uniform(400, 200));
    assert!(big.positions.len() > 0xFFFF);
    let multi = Scene::single("sphere", sphere_mesh.clone())
        .with_node(
            Node::new("torus", torus_strips)
                .with_transform(Mat4::from_scale_rotation_translation(
                    Vec3::new(1.0, 2.0, 0.5),
                    Quat::from_rotation_y(1.0),
                    Vec3::new(4.0, 0.0, 0.0),
                ))
                .with_material(Material {
                    name: "gold".into(),
                    base_color: [1.0, 0.77, 0.34, 1.0],
                    metallic: 1.0,
                    roughness: 0.2,
                    double_sided: false,
                }),
        )
        .with_node(
            Node::new("unwelded sphere", open_sphere)
                .with_transform(Mat4::from_translation(Vec3::new(-4.0, 0.0, 0.0))),
        )
        .with_node(Node::new("fans", sphere_mesh.to_triangle_fans()))
        .with_node(
            Node::new("mirrored", sphere_mesh.clone())
                .with_transform(Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0))),
        );
    // Morph animations: 30 frames with normals; without normals on a
    // transformed node; two nodes in one clip (one starting later, one a
    // fan mesh); a one-frame animation (the still mesh).
    let (ripple, ripple_anim) = morph_grid::animated("ripple", 30, 0.0, true);
    let (bare, bare_anim) = morph_grid::animated("bare", 12, 0.0, false);
    let (late, late_anim) = morph_grid::animated("ripple", 7, 0.25, true);
    let (still, still_anim) = morph_grid::animated("still", 1, 0.0, true);
    let animated = Scene::new()
        .with_node(Node::new("cloth", ripple.clone()).with_morph_animation(ripple_anim.clone()));
    let shared = Scene::new()
        .with_node(
            Node::new("bare", bare)
                .with_transform(Mat4::from_scale_rotation_translation(
                    Vec3::splat(2.0),
                    Quat::from_rotation_x(-1.2),
                    Vec3::new(0.0, 3.0, 0.0),
                ))
                .with_morph_animation(bare_anim),
        )
        .with_node(Node::new("fans", ripple.to_triangle_fans()).with_morph_animation(ripple_anim))
        .with_node(Node::new("late", late).with_morph_animation(late_anim))
        .with_node(Node::new("still", still).with_morph_animation(still_anim));
    vec![
        ("sphere", Scene::single("sphere", sphere_mesh)),
        ("torus", Scene::single("torus", torus_mesh)),
        ("big torus", Scene::single("big torus", big)),
        ("multi", multi),
        ("morph ripple", animated),
        ("morph shared", shared),
        ("water", water_scene()),
        ("skinned", Scene::new().with_node(skinned("arm", 6))),
        (
            "skinned many",
            Scene::new()
                .with_node(skinned("tail", 300))
                .with_node(skinned("arm", 5))
                .with_node(Node::new("still", open_sphere_for_skins())),
        ),
    ]
}

/// Animated water as `armature sim` bakes it: a Gerstner swell and a
/// pond of coupled oscillators with a pebble, each a [`WaterMesh`] grid
/// recorded frame by frame into a morph-target animation.
fn water_scene() -> Scene {
    use armature::sim::water::{
        Extent, Gerstner, GerstnerWave, Steepness, WaterField, WaterMesh, WaveGrid, WaveGridOptions,
    };
    let extent = Extent::centered(5.0).unwrap();
    let wave = GerstnerWave {
        direction: [1.0, 0.3],
        wavelength: 4.0,
        amplitude: 0.3,
        steepness: 0.8,
        speed: None,
        phase: 0.0,
    };
    let swell = Gerstner::new(extent, &[wave], Steepness::Refuse).unwrap();
    let mut mesh = WaterMesh::new(33, 33).unwrap();
    let mut swell_anim = io::MorphAnimation::new("swell");
    for k in 0..20 {
        let t = k as f32 / 10.0;
        mesh.update(&swell.at(t));
        swell_anim.push_frame(t, mesh.mesh());
    }
    mesh.update(&swell.at(0.0));
    let swell_mesh = mesh.mesh().clone();
    let options = WaveGridOptions {
        cells: [40, 40],
        spacing: 0.1,
        origin: [-2.0, -2.0],
        ..WaveGridOptions::DEFAULT
    };
    let mut pond = WaveGrid::new(&options).unwrap();
    pond.disturb(0.0, 0.0, 0.3, -1.0).unwrap();
    let mut grid = WaterMesh::new(40, 40).unwrap();
    grid.update(&pond);
    let pond_mesh = grid.mesh().clone();
    let mut pond_anim = io::MorphAnimation::new("pond");
    pond_anim.push_frame(0.0, &pond_mesh);
    for k in 1..15 {
        pond.step(1.0 / 15.0).unwrap();
        grid.update(&pond);
        pond_anim.push_frame(k as f32 / 15.0, grid.mesh());
    }
    Scene::new()
        .with_node(Node::new("swell", swell_mesh).with_morph_animation(swell_anim))
        .with_node(
            Node::new("pond", pond_mesh)
                .with_transform(Mat4::from_translation(Vec3::new(8.0, 0.0, 0.0)))
                .with_morph_animation(pond_anim),
        )
}

/// A skinned strip on a bent chain of `joints` joints (`UNSIGNED_SHORT`
/// joint indices from 256), up to five influences per vertex (written as
/// the top four), and a clip with a track of each interpolation.
fn skinned(name: &str, joints: usize) -> Node {
    let chain: Vec<Joint> = (0..joints)
        .map(|k| {
            Joint::new(format!("bone {k}"), k.checked_sub(1), Vec3::new(0.0, 0.3, 0.02))
                .with_rotation(Quat::from_rotation_z(0.1 + 0.01 * k as f32))
        })
        .collect();
    let skeleton = Skeleton::new(chain).unwrap();
    let rest = skeleton.rest_matrices();
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    let rows = 12u32;
    for i in 0..rows {
        let c = rest[(i as usize * joints) / rows as usize].w_axis.truncate();
        positions.extend([c - Vec3::X * 0.2, c + Vec3::X * 0.2]);
        if i + 1 < rows {
            let a = 2 * i;
            indices.extend([a, a + 1, a + 2, a + 1, a + 3, a + 2]);
        }
    }
    let lists: Vec<Vec<(u32, f32)>> = positions
        .iter()
        .enumerate()
        .map(|(v, p)| {
            let mut w: Vec<(u32, f32)> = rest
                .iter()
                .enumerate()
                .map(|(j, m)| (j as u32, 1.0 / (0.01 + m.w_axis.truncate().distance_squared(*p))))
                .collect();
            w.sort_by(|a, b| b.1.total_cmp(&a.1));
            w.truncate(1 + v % 5);
            w
        })
        .collect();
    let weights = SkinWeights::new(&lists, joints).unwrap();
    let mesh = Mesh { positions, indices, ..Mesh::default() };
    let mut root = JointTracks::new(0);
    root.translation = Some(
        Track::new(
            "root",
            vec![0.0, 0.5, 1.0],
            vec![Vec3::ZERO, Vec3::new(0.1, 0.2, 0.0), Vec3::ZERO],
            Interpolation::Linear,
        )
        .unwrap(),
    );
    let mut second = JointTracks::new(1);
    let t = Quat::from_xyzw(0.0, 0.0, 0.2, 0.1);
    second.rotation = Some(
        Track::new(
            "second",
            vec![0.0, 0.4, 1.0],
            vec![
                t,
                Quat::from_rotation_z(0.11),
                t,
                -t,
                Quat::from_rotation_z(0.8),
                t,
                t,
                Quat::from_rotation_x(-0.5),
                -t,
            ],
            Interpolation::CubicSpline,
        )
        .unwrap(),
    );
    second.scale = Some(
        Track::new(
            "second scale",
            vec![0.2, 0.7],
            vec![Vec3::ONE, Vec3::new(1.2, 0.8, 1.0)],
            Interpolation::Step,
        )
        .unwrap(),
    );
    let clip = Clip::new(format!("{name} bend"), &skeleton, vec![root, second]).unwrap();
    let skin = SkinBinding::new(skeleton, weights).unwrap().with_clip(clip).unwrap();
    Node::new(name, mesh).with_skin(skin)
}

#[test]
fn written_gltf_passes_the_khronos_validator() {
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for (name, scene) in scenes() {
        let stem = name.replace(' ', "_");
        let glb = dir.path().join(format!("{stem}.glb"));
        io::save(&glb, &scene).unwrap();
        let gltf = dir.path().join(format!("{name}.gltf")); // a space: URI-encoded .bin
        io::save(&gltf, &scene).unwrap();
        let embedded = dir.path().join(format!("{stem}-embedded.gltf"));
        let mut bytes = Vec::new();
        io::write_gltf_embedded(&scene, &mut bytes).unwrap();
        std::fs::write(&embedded, bytes).unwrap();
        files.extend([glb, gltf, embedded]);
    }
    let root = repo_root();
    let script = root.join("tests/gltf/validate.mjs");
    assert!(
        root.join("tests/gltf/node_modules/gltf-validator").is_dir(),
        "the npm package gltf-validator is not installed; run `{INSTALL_HINT}` in the repository root \
         (scripts/test-deps.sh does it)"
    );
    let out = Command::new("node").arg(&script).args(&files).output().unwrap_or_else(|e| {
        panic!("cannot run `node` ({e}): install Node.js, then `{INSTALL_HINT}`")
    });
    let report =
        format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    println!("{report}");
    assert!(out.status.success(), "the glTF validator reported errors or warnings:\n{report}");
    assert_eq!(report.matches("0 errors, 0 warnings").count(), files.len(), "{report}");
}

#[test]
fn validator_script_fails_on_a_broken_file() {
    // The check above can fail: a file with a wrong accessor bound is refused.
    let dir = tempfile::tempdir().unwrap();
    let sphere = armature::surface::sphere(DVec3::ZERO, DVec3::Z, 1.0).unwrap();
    let path = dir.path().join("bad.gltf");
    io::save(&path, &Scene::single("s", mesh_of(&sphere, TessellationOptions::uniform(8, 4))))
        .unwrap();
    let mut json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    json["accessors"][0]["max"] = serde_json::json!([0.5, 0.5, 0.5]);
    std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
    let out = Command::new("node")
        .arg(repo_root().join("tests/gltf/validate.mjs"))
        .arg(&path)
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run `node` ({e}): install Node.js, then `{INSTALL_HINT}`")
        });
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(
        text.contains("ACCESSOR_MAX_MISMATCH")
            || text.contains("ACCESSOR_ELEMENT_OUT_OF_MAX_BOUND"),
        "{text}"
    );
}
