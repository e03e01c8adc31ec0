//! Tests of the BVH reader and writer.

use super::*;
use crate::error::RigError;
use crate::rng::SplitMix64;
use glam::{Quat, Vec3};
use proptest::prelude::*;

/// Three joints and an End Site, three frames: rest; the root moved to
/// (1, 2, 3) and turned 90° about Z with the spine 90° about X; the root
/// at the origin turned Z 90° then X 90° (R = Rz · Rx).
const SMALL: &str = "HIERARCHY
ROOT hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT spine
  {
    OFFSET 0 1 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT head
    {
      OFFSET 0 1 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
        OFFSET 0 0 1
      }
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.5
0 0 0 0 0 0 0 0 0 0 0 0
1 2 3 90 0 0 0 90 0 0 0 0
0 0 0 90 90 0 0 0 0 0 0 0
";

fn positions(b: &Bvh, t: f32) -> Vec<Vec3> {
    let pose = b.clip.sample(&b.skeleton, t, Wrap::Clamp);
    b.skeleton.model_matrices(&pose).iter().map(|m| m.w_axis.truncate()).collect()
}

#[test]
fn a_small_file_imports_to_the_hand_computed_positions() {
    let b = parse_bvh(SMALL).unwrap();
    assert_eq!(b.skeleton.names(), ["hips", "spine", "head", "head_end"]);
    assert_eq!(b.frames, 3);
    assert!((b.frame_time - 0.5).abs() < 1e-7);
    assert_eq!(b.channels[0].len(), 6);
    assert!(b.channels[3].is_empty());
    let v = Vec3::new;
    let expect = [
        // Rest: a column up +Y, the end site one forward along +Z.
        [v(0.0, 0.0, 0.0), v(0.0, 1.0, 0.0), v(0.0, 2.0, 0.0), v(0.0, 2.0, 1.0)],
        // Rz(90°) takes +Y to −X: the spine at (0, 2, 3). Rx(90°) at the
        // spine takes +Y to +Z: the head at (0, 2, 4); its end site +Z goes
        // to −Y under Rx, to +X under Rz: (1, 2, 4).
        [v(1.0, 2.0, 3.0), v(0.0, 2.0, 3.0), v(0.0, 2.0, 4.0), v(1.0, 2.0, 4.0)],
        // Rz · Rx at the root: +Y → +Z (Rx) → +Z (Rz); +Z → −Y → +X.
        [v(0.0, 0.0, 0.0), v(0.0, 0.0, 1.0), v(0.0, 0.0, 2.0), v(1.0, 0.0, 2.0)],
    ];
    for (k, e) in expect.iter().enumerate() {
        let p = positions(&b, 0.5 * k as f32);
        for j in 0..4 {
            assert!((p[j] - e[j]).length() < 1e-5, "frame {k} joint {j}: {} vs {}", p[j], e[j]);
        }
    }
}

#[test]
fn zxy_euler_angles_round_trip_away_from_gimbal_lock() {
    let mut rng = SplitMix64::new(3);
    for _ in 0..2000 {
        let z = rng.f64_in(-179.0, 179.0);
        let x = rng.f64_in(-85.0, 85.0);
        let y = rng.f64_in(-179.0, 179.0);
        let q = glam::DQuat::from_rotation_z(z.to_radians())
            * glam::DQuat::from_rotation_x(x.to_radians())
            * glam::DQuat::from_rotation_y(y.to_radians());
        let [ez, ex, ey] = euler_zxy_degrees(q.as_quat());
        for (got, want) in [(ez, z), (ex, x), (ey, y)] {
            assert!((got - want).abs() < 1e-4, "({z}, {x}, {y}) → ({ez}, {ex}, {ey})");
        }
    }
    // At gimbal lock the rotation still comes back.
    let q = Quat::from_rotation_z(0.3) * Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
    let [z, x, y] = euler_zxy_degrees(q);
    let back = Quat::from_rotation_z((z as f32).to_radians())
        * Quat::from_rotation_x((x as f32).to_radians())
        * Quat::from_rotation_y((y as f32).to_radians());
    assert!(back.dot(q).abs() > 1.0 - 1e-6);
}

#[test]
fn export_then_import_keeps_the_joint_positions() {
    let s = Skeleton::new(vec![
        Joint::new("pelvis", None, Vec3::new(0.0, 0.9, 0.0)),
        Joint::new("thigh", Some(0), Vec3::new(0.1, -0.05, 0.0)),
        Joint::new("spine", Some(0), Vec3::new(0.0, 0.2, 0.0)),
        Joint::new("shin", Some(1), Vec3::new(0.0, -0.45, 0.0)),
        Joint::new("neck", Some(2), Vec3::new(0.0, 0.4, 0.02)),
        Joint::new("shin_end", Some(3), Vec3::new(0.0, -0.4, 0.0)),
    ])
    .unwrap();
    let dt = 1.0 / 30.0;
    let frames = 12;
    let times: Vec<f32> = (0..frames).map(|k| k as f32 * dt).collect();
    let mut rng = SplitMix64::new(21);
    let mut tracks = Vec::new();
    for j in 0..5 {
        let mut t = JointTracks::new(j);
        let rotations = times
            .iter()
            .map(|_| {
                Quat::from_rotation_z(rng.f32_in(-2.0, 2.0))
                    * Quat::from_rotation_x(rng.f32_in(-1.2, 1.2))
                    * Quat::from_rotation_y(rng.f32_in(-2.0, 2.0))
            })
            .collect();
        t.rotation =
            Some(Track::new("r", times.clone(), rotations, Interpolation::Linear).unwrap());
        if j == 0 || j == 4 {
            let moves = times
                .iter()
                .map(|&x| s.rest()[j].translation + Vec3::new(x, 0.1 * x, -x))
                .collect();
            t.translation =
                Some(Track::new("t", times.clone(), moves, Interpolation::Linear).unwrap());
        }
        tracks.push(t);
    }
    let clip = Clip::new("walk", &s, tracks).unwrap();
    let text = write_bvh(&s, &clip, dt, frames).unwrap();
    let b = parse_bvh(&text).unwrap();
    assert_eq!(b.skeleton.len(), s.len());
    assert_eq!(b.frames, frames);
    // neck has a translation track: six channels.
    assert_eq!(b.channels[b.skeleton.find("neck").unwrap()].len(), 6);
    assert_eq!(b.channels[b.skeleton.find("shin").unwrap()].len(), 3);
    for k in 0..frames {
        let t = k as f32 * dt;
        let ours = s.model_matrices(&clip.sample(&s, t, Wrap::Clamp));
        let back = positions(&b, t);
        for j in 0..s.len() {
            let jb = b.skeleton.find(s.name(j)).unwrap();
            let e = (ours[j].w_axis.truncate() - back[jb]).length();
            assert!(e < 1e-4, "frame {k} joint {}: {e}", s.name(j));
        }
    }
    assert!(matches!(write_bvh(&s, &clip, 0.0, 3), Err(RigError::Parameter(_))));
    assert!(matches!(write_bvh(&s, &clip, dt, 0), Err(RigError::Parameter(_))));
}

fn parse_line(text: &str) -> usize {
    match parse_bvh(text) {
        Err(RigError::Parse { line, message }) => {
            println!("line {line}: {message}");
            line
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn malformed_files_name_the_line() {
    // Line 10 is the spine's CHANNELS, line 5 the root's.
    let few = SMALL.replacen(
        "CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT",
        "CHANNELS 3 Zrotation Xrotation\n    JOINT",
        1,
    );
    assert_eq!(parse_line(&few), 9);
    let many = SMALL.replacen("CHANNELS 6", "CHANNELS 5", 1);
    assert_eq!(parse_line(&many), 5);
    let seven = SMALL.replacen("CHANNELS 6", "CHANNELS 7", 1);
    assert_eq!(parse_line(&seven), 5);
    let unknown = SMALL.replacen(
        "Xrotation Yrotation\n    JOINT head",
        "Wrotation Yrotation\n    JOINT head",
        1,
    );
    assert_eq!(parse_line(&unknown), 9);
    // Truncated: two frame lines of three; the error is after the last.
    let cut: String = SMALL.lines().take(25).map(|l| format!("{l}\n")).collect();
    assert_eq!(parse_line(&cut), 26);
    // A frame line with a number missing.
    let short = SMALL.replacen("1 2 3 90 0 0 0 90 0 0 0 0", "1 2 3 90 0 0 0 90 0 0 0", 1);
    assert_eq!(parse_line(&short), 25);
    let text = SMALL.replacen("1 2 3 90", "1 2 x 90", 1);
    assert_eq!(parse_line(&text), 25);
    let nan = SMALL.replacen("1 2 3 90", "1 2 NaN 90", 1);
    assert_eq!(parse_line(&nan), 25);
    let inf = SMALL.replacen("OFFSET 0 1 0", "OFFSET 0 inf 0", 1);
    assert_eq!(parse_line(&inf), 8);
    // A missing "}": the hierarchy is still open at MOTION (line 21).
    let open: String = SMALL
        .lines()
        .enumerate()
        .filter(|(k, _)| *k != 19)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    assert_eq!(parse_line(&open), 20);
    // A stray "}".
    let stray = SMALL.replacen("}\nMOTION", "}\n}\nMOTION", 1);
    assert_eq!(parse_line(&stray), 21);
    assert_eq!(parse_line("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n}\n"), 6);
    assert_eq!(parse_line(""), 1);
    let bad_time = SMALL.replacen("Frame Time: 0.5", "Frame Time: -1", 1);
    assert_eq!(parse_line(&bad_time), 23);
    let extra = format!("{SMALL}0 0 0 0 0 0 0 0 0 0 0 0\n");
    assert_eq!(parse_line(&extra), 27);
}

#[test]
fn the_limits_bound_the_input() {
    let small = crate::Limits { max_joints: 3, ..crate::Limits::DEFAULT };
    assert!(matches!(small.scope(|| parse_bvh(SMALL)), Err(RigError::Limit(_))));
    let keys = crate::Limits { max_keys: 5, ..crate::Limits::DEFAULT };
    assert!(matches!(keys.scope(|| parse_bvh(SMALL)), Err(RigError::Limit(_))));
    let bytes = crate::Limits { max_file_bytes: 100, ..crate::Limits::DEFAULT };
    assert!(matches!(bytes.scope(|| parse_bvh(SMALL)), Err(RigError::Limit(_))));
    let deep = crate::Limits { max_nesting: 2, ..crate::Limits::DEFAULT };
    assert!(matches!(deep.scope(|| parse_bvh(SMALL)), Err(RigError::Parse { line: 10, .. })));
}

#[test]
fn the_example_file_parses() {
    let text = include_str!("../../../../examples/anim/wave.bvh");
    let b = parse_bvh(text).unwrap();
    assert!(b.frames >= 2);
    let back =
        parse_bvh(&write_bvh(&b.skeleton, &b.clip, b.frame_time, b.frames).unwrap()).unwrap();
    assert_eq!(back.skeleton.names(), b.skeleton.names());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(s in "\\PC{0,400}") {
        let _ = parse_bvh(&s);
    }

    #[test]
    fn mutated_files_never_panic(edits in proptest::collection::vec((any::<usize>(), any::<u8>(), 0u8..3), 1..8)) {
        let mut bytes = SMALL.as_bytes().to_vec();
        for (at, b, op) in edits {
            let i = at % (bytes.len() + 1);
            match op {
                0 if i < bytes.len() => bytes[i] = b,
                1 => bytes.insert(i, b),
                _ if i < bytes.len() => { bytes.remove(i); }
                _ => {}
            }
        }
        let text = String::from_utf8_lossy(&bytes);
        let _ = parse_bvh(&text);
    }
}
