//! Scripted motion: named actions one after the other, blended smoothly at the joins.
//!
//! Arm poses are computed in the torso's yaw frame (x the user's right, -z forward, y up) and
//! turned into the world with the current facing. Actions that place the palm (reach, clay,
//! tai chi) use two-bone inverse kinematics on the subject's own bone lengths.

use std::f64::consts::{PI, TAU};

use glam::DVec3;
use ww_model::body::Side;

use super::standing_shoulders;
use crate::scenario::{Arm, ArmAction, ArmChoice, Step, SubjectSpec};
use crate::subject::{ArmDirs, BodyState, LegDirs, SubjectDims, solve_arm, yaw_rotation};

/// Longest cross-fade between two actions, s.
const BLEND_S: f64 = 0.6;
/// Walking: leg cycles per second.
const GAIT_HZ: f64 = 0.9;

/// A script with its step start times.
#[derive(Debug, Clone)]
pub struct ScriptMotion {
    steps: Vec<Step>,
    starts: Vec<f64>,
    /// Feet centre and facing at each step's start.
    roots: Vec<(DVec3, f64)>,
    dims: SubjectDims,
}

/// The arms' directions in the yaw frame, left then right.
type Arms = [ArmDirs; 2];

impl ScriptMotion {
    /// Lays out the steps in time and the walks and turns in space.
    pub fn new(steps: &[Step], subject: &SubjectSpec, dims: SubjectDims) -> Self {
        let mut starts = Vec::with_capacity(steps.len());
        let mut roots = Vec::with_capacity(steps.len());
        let (mut t, mut root, mut yaw) =
            (0.0, DVec3::new(subject.position_mm[0], 0.0, subject.position_mm[2]), subject.yaw_deg.to_radians());
        for step in steps {
            starts.push(t);
            roots.push((root, yaw));
            t += step.seconds();
            match step {
                Step::Walk { to_mm, .. } => root = DVec3::new(to_mm[0], 0.0, to_mm[2]),
                Step::Turn { yaw_deg, .. } => yaw = yaw_deg.to_radians(),
                _ => {}
            }
        }
        Self { steps: steps.to_vec(), starts, roots, dims }
    }

    /// The body at time `t_s` (before the first step: its start; after the last: its end).
    pub fn state_at(&self, t_s: f64) -> BodyState {
        let k = self.starts.iter().rposition(|&s| s <= t_s).unwrap_or_default();
        let tau = (t_s - self.starts[k]).clamp(0.0, self.steps[k].seconds());
        let (root, yaw, legs) = self.root_at(k, tau);
        let arms = self.arms_blended(k, tau, root, yaw);
        let turn = yaw_rotation(yaw);
        BodyState {
            root_mm: root,
            yaw_rad: yaw,
            torso_dir: DVec3::Y,
            head_dir: DVec3::Y,
            arms: arms.map(|a| ArmDirs { upper: turn * a.upper, fore: turn * a.fore }),
            legs,
            pelvis_raise_mm: 0.0,
        }
    }

    fn root_at(&self, k: usize, tau: f64) -> (DVec3, f64, [LegDirs; 2]) {
        let (root, yaw) = self.roots[k];
        let secs = self.steps[k].seconds();
        match &self.steps[k] {
            Step::Walk { to_mm, .. } => {
                let to = DVec3::new(to_mm[0], 0.0, to_mm[2]);
                let u = smootherstep(tau / secs);
                let pos = root.lerp(to, u);
                let dir = (to - root).normalize_or(DVec3::NEG_Z);
                (pos, yaw, gait(dir, tau, envelope(tau, secs)))
            }
            Step::Turn { yaw_deg, .. } => {
                (root, yaw + (yaw_deg.to_radians() - yaw) * smootherstep(tau / secs), [LegDirs::STRAIGHT; 2])
            }
            _ => (root, yaw, [LegDirs::STRAIGHT; 2]),
        }
    }

    fn arms_blended(&self, k: usize, tau: f64, root: DVec3, yaw: f64) -> Arms {
        let now = self.arms_of(k, tau, root, yaw);
        let blend = BLEND_S.min(0.5 * self.steps[k].seconds());
        if k == 0 || tau >= blend {
            return now;
        }
        let prev = self.arms_at_end(k - 1);
        let w = smootherstep(tau / blend);
        [0, 1].map(|i| ArmDirs { upper: mix(prev[i].upper, now[i].upper, w), fore: mix(prev[i].fore, now[i].fore, w) })
    }

    fn arms_at_end(&self, k: usize) -> Arms {
        let secs = self.steps[k].seconds();
        let (root, yaw, _) = self.root_at(k, secs);
        self.arms_of(k, secs, root, yaw)
    }

    /// The arms during step `k` at `tau` seconds into it, before blending.
    fn arms_of(&self, k: usize, tau: f64, root: DVec3, yaw: f64) -> Arms {
        let secs = self.steps[k].seconds();
        let both = |f: &dyn Fn(Side) -> ArmDirs| [f(Side::Left), f(Side::Right)];
        match &self.steps[k] {
            Step::Still { .. } | Step::Turn { .. } => both(&rest),
            Step::ArmsUpDown { period_s, .. } => both(&|s| up_down(s, tau, period_s.unwrap_or(4.0))),
            Step::ArmsForwardBack { period_s, .. } => both(&|s| forward_back(s, tau, period_s.unwrap_or(4.0))),
            Step::Wave { arm, .. } => both(&|s| if chosen(*arm, s) { wave(s, tau) } else { rest(s) }),
            Step::Reach { target_mm, arm, .. } => {
                let target = DVec3::from_array(*target_mm);
                both(&|s| if chosen(*arm, s) { self.reach(s, tau, secs, target, root, yaw) } else { rest(s) })
            }
            Step::Point { target_mm, arm, .. } => {
                let target = DVec3::from_array(*target_mm);
                both(&|s| if chosen(*arm, s) { self.point(s, target, root, yaw) } else { rest(s) })
            }
            Step::Clay { .. } => both(&|s| self.clay(s, tau, root, yaw)),
            Step::TaiChi { .. } => both(&|s| self.tai_chi(s, tau, root, yaw)),
            Step::OneArmStill { arm, other, .. } => {
                let held = if k == 0 { both(&rest) } else { self.arms_at_end(k - 1) };
                let still_side = match arm {
                    Arm::Left => Side::Left,
                    Arm::Right => Side::Right,
                };
                both(&|s| {
                    if s == still_side { held[s.index()] } else { self.arm_action(*other, s, tau, root, yaw) }
                })
            }
            Step::Walk { .. } => both(&|s| walk_swing(s, tau, envelope(tau, secs))),
        }
    }

    fn arm_action(&self, action: ArmAction, side: Side, tau: f64, root: DVec3, yaw: f64) -> ArmDirs {
        match action {
            ArmAction::Still => rest(side),
            ArmAction::ArmsUpDown => up_down(side, tau, 4.0),
            ArmAction::ArmsForwardBack => forward_back(side, tau, 4.0),
            ArmAction::Wave => wave(side, tau),
            ArmAction::Clay => self.clay(side, tau, root, yaw),
            ArmAction::TaiChi => self.tai_chi(side, tau, root, yaw),
        }
    }

    /// IK toward a palm target given in the yaw frame relative to the shoulder's own frame.
    fn palm_to(&self, side: Side, palm_world: DVec3, root: DVec3, yaw: f64, pole_local: DVec3) -> ArmDirs {
        let turn = yaw_rotation(yaw);
        let shoulder = standing_shoulders(&self.dims, root, yaw)[side.index()];
        let a =
            solve_arm(shoulder, palm_world, self.dims.upper_arm_mm, self.dims.palm_from_elbow_mm(), turn * pole_local);
        let back = turn.inverse();
        ArmDirs { upper: back * a.upper, fore: back * a.fore }
    }

    fn rest_palm_world(&self, side: Side, root: DVec3, yaw: f64) -> DVec3 {
        let r = rest(side);
        let turn = yaw_rotation(yaw);
        let shoulder = standing_shoulders(&self.dims, root, yaw)[side.index()];
        shoulder + turn * (r.upper * self.dims.upper_arm_mm + r.fore * self.dims.palm_from_elbow_mm())
    }

    fn reach(&self, side: Side, tau: f64, secs: f64, target: DVec3, root: DVec3, yaw: f64) -> ArmDirs {
        let u = tau / secs;
        let w = if u < 0.4 {
            smootherstep(u / 0.4)
        } else if u < 0.6 {
            1.0
        } else {
            1.0 - smootherstep((u - 0.6) / 0.4)
        };
        let from = self.rest_palm_world(side, root, yaw);
        self.palm_to(side, from.lerp(target, w), root, yaw, DVec3::new(lateral(side) * 0.6, -1.0, 0.4))
    }

    fn point(&self, side: Side, target: DVec3, root: DVec3, yaw: f64) -> ArmDirs {
        let shoulder = standing_shoulders(&self.dims, root, yaw)[side.index()];
        let d = yaw_rotation(yaw).inverse() * (target - shoulder).normalize_or(DVec3::NEG_Z);
        ArmDirs { upper: d, fore: d }
    }

    /// Kneading a ball of clay about 30 cm in front of the chest: 2 to 4 cm movements.
    fn clay(&self, side: Side, tau: f64, root: DVec3, yaw: f64) -> ArmDirs {
        let h = self.dims.height_mm;
        let s = lateral(side);
        let w = TAU * 0.7 * tau;
        let local = DVec3::new(
            s * (0.055 * h + 25.0 * w.sin()),
            0.69 * h + 20.0 * (w + s * PI / 2.0).sin(),
            -0.17 * h - 18.0 * w.cos(),
        );
        let palm = world_point(root, yaw, local);
        self.palm_to(side, palm, root, yaw, DVec3::new(s * 0.9, -1.0, 0.2))
    }

    /// Tai chi: slow arcs of about 8 cm, eight seconds a cycle.
    fn tai_chi(&self, side: Side, tau: f64, root: DVec3, yaw: f64) -> ArmDirs {
        let h = self.dims.height_mm;
        let s = lateral(side);
        let w = TAU * tau / 8.0 + if side == Side::Left { PI } else { 0.0 };
        let local = DVec3::new(s * (0.1 * h + 30.0 * w.sin()), 0.66 * h + 45.0 * w.sin(), -0.16 * h - 40.0 * w.cos());
        let palm = world_point(root, yaw, local);
        self.palm_to(side, palm, root, yaw, DVec3::new(s * 0.8, -1.0, 0.3))
    }
}

/// A point given in the yaw frame (x right, -z forward) above the feet centre.
fn world_point(root: DVec3, yaw: f64, local: DVec3) -> DVec3 {
    DVec3::new(root.x, 0.0, root.z) + yaw_rotation(yaw) * local
}

fn lateral(side: Side) -> f64 {
    side.rest_direction().x
}

fn chosen(choice: ArmChoice, side: Side) -> bool {
    matches!((choice, side), (ArmChoice::Both, _) | (ArmChoice::Left, Side::Left) | (ArmChoice::Right, Side::Right))
}

/// A direction by elevation from straight down (0) to straight up (180) and azimuth from
/// sideways (0) to forward (90), degrees.
fn dir(side: Side, elevation_deg: f64, azimuth_deg: f64) -> DVec3 {
    let (e, a) = (elevation_deg.to_radians(), azimuth_deg.to_radians());
    DVec3::new(lateral(side) * e.sin() * a.cos(), -e.cos(), -e.sin() * a.sin()).normalize()
}

/// Relaxed: upper arms a little away from the body, elbows slightly bent.
fn rest(side: Side) -> ArmDirs {
    let s = lateral(side);
    ArmDirs { upper: DVec3::new(0.12 * s, -1.0, -0.04).normalize(), fore: DVec3::new(0.06 * s, -1.0, -0.3).normalize() }
}

fn up_down(side: Side, tau: f64, period: f64) -> ArmDirs {
    let e = 10.0 + 150.0 * 0.5 * (1.0 - (TAU * tau / period).cos());
    ArmDirs { upper: dir(side, e, 15.0), fore: dir(side, (e + 12.0).min(175.0), 28.0) }
}

fn forward_back(side: Side, tau: f64, period: f64) -> ArmDirs {
    let e = 10.0 + 85.0 * 0.5 * (1.0 - (TAU * tau / period).cos());
    ArmDirs { upper: dir(side, e, 80.0), fore: dir(side, e + 8.0, 82.0) }
}

fn wave(side: Side, tau: f64) -> ArmDirs {
    let s = lateral(side);
    let w = (25f64).to_radians() * (TAU * 1.2 * tau).sin();
    ArmDirs { upper: dir(side, 95.0, 20.0), fore: DVec3::new(s * (w.sin() + 0.1), w.cos(), -0.25).normalize() }
}

fn walk_swing(side: Side, tau: f64, amp: f64) -> ArmDirs {
    let r = rest(side);
    let phase = TAU * GAIT_HZ * tau + if side == Side::Left { 0.0 } else { PI };
    let swing = glam::DQuat::from_rotation_x(amp * 15f64.to_radians() * phase.sin());
    ArmDirs { upper: swing * r.upper, fore: swing * r.fore }
}

/// Legs of a walk toward `dir` (world), `amp` in 0..1.
fn gait(dir: DVec3, tau: f64, amp: f64) -> [LegDirs; 2] {
    [0.0, PI].map(|offset| {
        let phase = TAU * GAIT_HZ * tau + offset;
        let hip = amp * 22f64.to_radians() * phase.sin();
        let knee = amp * 35f64.to_radians() * (0.5 * (1.0 + (phase + PI / 2.0).sin())).powi(2);
        let along = |angle: f64| (DVec3::NEG_Y * angle.cos() + dir * angle.sin()).normalize();
        LegDirs { thigh: along(hip), shin: along(hip - knee) }
    })
}

/// Ramps a walk's gait up and down over its first and last half second.
fn envelope(tau: f64, secs: f64) -> f64 {
    let ramp = 0.5f64.min(secs / 3.0);
    smootherstep(tau / ramp).min(smootherstep((secs - tau) / ramp))
}

fn smootherstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (x * (x * 6.0 - 15.0) + 10.0)
}

fn mix(a: DVec3, b: DVec3, w: f64) -> DVec3 {
    a.lerp(b, w).normalize_or(b)
}
