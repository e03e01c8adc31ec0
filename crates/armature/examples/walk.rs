//! The built-in humanoid walks: build its skeleton, body and walk clip,
//! take the root motion out, skin one pose by dual quaternions, and check
//! what it prints.
//!
//! `cargo run --release -p armature --example walk`

use armature::anim::{humanoid, skin_dqs, skinning_palette, Wrap};
use armature::mesh::Mesh;
use glam::Vec3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let skeleton = humanoid::skeleton();
    let (body, weights) = humanoid::body(&skeleton, 16)?;
    let gait = humanoid::Gait::default();
    let mut walk = humanoid::walk(&skeleton, &gait)?;
    let travel = walk.extract_root_motion(0, skeleton.len(), Vec3::new(1.0, 0.0, 1.0))?;
    println!(
        "walk: {:.2} s per cycle, root motion {:.3} m per cycle ({:.2} m/s)",
        walk.duration(),
        travel.displacement.z,
        travel.velocity().z
    );
    assert!((travel.displacement.z - gait.speed * gait.period).abs() < 1e-4);

    // Half a cycle in: the right foot leads; skin the body there.
    let pose = walk.sample(&skeleton, 0.5 * walk.duration(), Wrap::Loop);
    let mut palette = Vec::new();
    skinning_palette(&skeleton, &pose, &skeleton.inverse_bind_matrices(), &mut palette)?;
    let mut posed = Mesh::new();
    skin_dqs(&body, &weights, &palette, &mut posed)?;
    let worst = posed.normals.iter().map(|n| (n.length() - 1.0).abs()).fold(0.0, f32::max);
    let m = skeleton.model_matrices(&pose);
    let (left, right) = (
        m[skeleton.find("foot_l")?].w_axis.truncate(),
        m[skeleton.find("foot_r")?].w_axis.truncate(),
    );
    println!(
        "{} joints, {} vertices skinned; feet at z = {:.3} (left) and {:.3} (right); normals unit to {worst:.1e}",
        skeleton.len(),
        posed.vertex_count(),
        left.z,
        right.z
    );
    assert!(right.z > left.z, "the right foot leads half a cycle in");
    assert!(worst < 1e-5);
    Ok(())
}
