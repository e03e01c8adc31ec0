//! Inverse kinematics three ways (Chapter 21, Modeling Techniques): the
//! cosine rule for two bones, Chapter 21's `IKapproach` on a planar chain,
//! and damped least squares moving the humanoid's right hand to a cup
//! within its joint limits — each checked against what it prints.
//!
//! `cargo run --release -p armature --example ik`

use armature::anim::ik::{
    ik_approach, Angles2, ApproachOptions, Dls, Effector, Linkage, LinkagePose, PlanarChain,
    SolveOptions, Solver, Target, TwoBoneChain,
};
use armature::anim::{humanoid, Pose};
use glam::{DVec2, DVec3};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Two bones: both elbows, the one nearer the current pose chosen.
    let chain = TwoBoneChain::new(1.0, 0.8)?;
    let start = Angles2::new(0.3, 0.9);
    let target = DVec2::new(1.2, 0.7);
    let s = chain.solve_2d(DVec2::ZERO, start, target, None, 0.0)?;
    let miss = (s.tip - target).length();
    println!(
        "two bones: elbow at ({:.4}, {:.4}), tip {miss:.1e} from the target, branch {} of 2 \
         (joint change {:.3} rad against {:.3})",
        s.elbow.x,
        s.elbow.y,
        s.chosen + 1,
        s.solutions[s.chosen].distance(&start),
        s.solutions[1 - s.chosen].distance(&start),
    );
    assert!(miss < 1e-12);
    assert!(s.solutions[s.chosen].distance(&start) <= s.solutions[1 - s.chosen].distance(&start));

    // IKapproach: each call moves the chain a little; the distance falls every time.
    let planar = PlanarChain::new(&[0.5, 0.45, 0.4, 0.35, 0.3, 0.25], -1.6, 1.6)?;
    let effector = planar.effector(DVec2::new(0.9, 1.2));
    let mut pose = LinkagePose::zero(planar.linkage().len());
    let mut calls = 0;
    let mut last = f64::INFINITY;
    loop {
        let step =
            ik_approach(planar.linkage(), &effector, &mut pose, &ApproachOptions::default())?;
        calls += 1;
        assert!(step.after < last || step.after < 1e-9, "the distance grew at call {calls}");
        last = step.after;
        if step.after < 1e-6 || !step.moved || calls == 500 {
            break;
        }
    }
    println!("IKapproach: 6 bones, {last:.1e} m from the target after {calls} calls");
    assert!(last < 1e-6);

    // Damped least squares over the whole humanoid, within its joint limits.
    let skeleton = humanoid::skeleton();
    let linkage = Linkage::from_skeleton(&skeleton, &humanoid::limits())?;
    let hand = linkage.find("hand_end_r")?;
    let cup = DVec3::new(-0.25, 1.1, 0.35);
    let reach = [Effector::new(hand, DVec3::ZERO, Target::Position(cup))];
    let mut body = LinkagePose::zero(linkage.len());
    let report = Dls::default().solve(&linkage, &reach, &mut body, &SolveOptions::default())?;
    let violation = linkage.limit_violation(&body);
    println!(
        "humanoid: the right hand {:.1e} m from the cup after {} iterations, limits exceeded by {violation:.1e} rad",
        report.position_error, report.iterations
    );
    assert!(report.reached && report.position_error < 1e-5 && violation <= 1e-6);
    // The pose goes back to the skeleton: its forward kinematics agree.
    let mut p = Pose::rest(&skeleton);
    linkage.write_pose(&body, &mut p)?;
    let m = skeleton.model_matrices(&p);
    let at = m[skeleton.find("hand_end_r")?].w_axis.truncate().as_dvec3();
    assert!((at - cup).length() < 1e-4, "the skeleton's hand is at {at}");
    Ok(())
}
