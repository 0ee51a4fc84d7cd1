//! The tracker can only reach poses inside the joint limits, so every shipped scenario's ground
//! truth must lie inside the booth's limits (checked every 5th frame, all four joints).
#![allow(clippy::unwrap_used)]
use std::path::Path;
use ww_model::body::{Side, UpperBodyPose, swing_angles};
use ww_model::config::Booth;

#[test]
fn every_shipped_scenario_stays_inside_the_joint_limits() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let booth = Booth::load(&root.join("config/booth.toml")).unwrap();
    let mut scenarios: Vec<_> = std::fs::read_dir(root.join("config/scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    scenarios.sort();
    assert!(scenarios.len() >= 5, "expected the shipped scenarios, found {scenarios:?}");
    let mut outside = Vec::new();
    for path in &scenarios {
        let sim = ww_sim::Sim::load(&booth, path).unwrap();
        for k in (0..sim.frame_count()).step_by(5) {
            let pose = UpperBodyPose::from_joints(&sim.truth(k).joints_mm);
            for side in [Side::Left, Side::Right] {
                let arm = pose.arm(side);
                for (joint, q, limit) in [
                    ("shoulder", arm.shoulder, booth.limits.shoulder(side)),
                    ("elbow", arm.elbow, booth.limits.elbow(side)),
                ] {
                    if !limit.contains(q) {
                        let deg = swing_angles(q).map(|a| a.to_degrees().round());
                        outside.push(format!("{} frame {k} {side:?} {joint} swing {deg:?}", path.display()));
                    }
                }
            }
        }
    }
    assert!(outside.is_empty(), "{} truth swings outside the limits:\n{}", outside.len(), outside.join("\n"));
}
