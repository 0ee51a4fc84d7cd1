//! The report: the thesis's tables beside ours, and the JSON of every metric.

use std::fmt::Write;

use crate::metrics::{Distribution, Summary, thesis};
use crate::run::EvalRun;

fn pct(v: f64) -> String {
    format!("{:5.1}%", 100.0 * v)
}

fn row(label: &str, d: &Distribution) -> String {
    format!(
        "  {label:<26} {:7.2} {:7.2}  {} {} {} {}\n",
        d.mean,
        d.std,
        pct(d.within_5),
        pct(d.within_10),
        pct(d.within_15),
        pct(d.within_20)
    )
}

fn thesis_row(label: &str, t: (f64, f64, [f64; 4])) -> String {
    format!("  {label:<26} {:7.2} {:7.2}  {} {} {} {}\n", t.0, t.1, pct(t.2[0]), pct(t.2[1]), pct(t.2[2]), pct(t.2[3]))
}

/// The tables as text.
pub fn tables(s: &Summary) -> String {
    let mut out = String::new();
    // The whole-body scheme has one filter; its count is that filter's.
    let per = if s.scheme == "whole" { "particles in the whole-body filter" } else { "particles a part" };
    let _ = writeln!(
        out,
        "{} ({} scheme, {} plugin, {} frames, {} {per})",
        s.scenario, s.scheme, s.plugin, s.frames, s.particles_per_part
    );
    let (thesis_hand, thesis_angle, label) = if s.scheme == "whole" {
        (thesis::HAND_CM_A, thesis::ANGLE_DEG_A, "thesis scheme A (table 1-4)")
    } else {
        (thesis::HAND_CM, thesis::ANGLE_DEG, "thesis, 4 users (table 6, 7)")
    };
    let _ = writeln!(out, "  hand error, cm               mean     std   <5cm  <10cm  <15cm  <20cm");
    out.push_str(&row("this run", &s.hand_error_cm));
    out.push_str(&thesis_row(label, thesis_hand));
    let _ = writeln!(out, "  body-part angle error, deg   mean     std   <5deg <10deg <15deg <20deg");
    out.push_str(&row("this run", &s.angle_error_deg));
    out.push_str(&thesis_row(label, thesis_angle));
    let (t_share, t_losses) = if s.scheme == "whole" { thesis::TRACKING[0] } else { thesis::TRACKING[1] };
    let _ = writeln!(
        out,
        "  tracking (table 5)           this run {}, {} losses; thesis {}, {} losses",
        pct(s.tracking_share),
        s.losses,
        pct(t_share),
        t_losses
    );
    let _ = writeln!(
        out,
        "  head error                   mean {:.2} cm, 95% within {:.2} cm",
        s.head_error_cm.mean, s.head_error_cm.p95
    );
    let yaw = &s.shoulder_yaw_error_deg;
    let _ = writeln!(
        out,
        "  shoulder line's yaw error    mean {:.1} deg, {} of frames more than 20 deg off",
        yaw.mean,
        pct(1.0 - yaw.within_20).trim()
    );
    let _ = writeln!(
        out,
        "  speed                        {:.1} fps tracker ({:.1} fps with rendering), {} {per}; thesis {:.1} fps with {}",
        s.tracker_fps,
        s.fps,
        s.particles_per_part,
        thesis::FPS,
        thesis::PARTICLES
    );
    let _ = writeln!(
        out,
        "  sizes                        height {:.0} mm; upper arm {:.0} mm (true {:.0}), forearm {:.0} mm (true {:.0})",
        s.measured_height_mm, s.measured_arm_mm[0], s.true_arm_mm[0], s.measured_arm_mm[1], s.true_arm_mm[1]
    );
    let score = |v: Option<f64>| v.map_or_else(|| "-".to_owned(), |v| format!("{v:.2}"));
    let _ = writeln!(
        out,
        "  best arm score, median       {} with both hands within 5 cm, {} with a hand over 20 cm off",
        score(s.arm_score_median.on_target),
        score(s.arm_score_median.off_target)
    );
    out
}

/// Every metric as JSON (the summary and the per-frame errors).
pub fn json(run: &EvalRun) -> Result<String, serde_json::Error> {
    #[derive(serde::Serialize)]
    struct Out<'a> {
        #[serde(flatten)]
        summary: &'a Summary,
        per_frame: &'a [crate::metrics::FrameErrors],
    }
    serde_json::to_string_pretty(&Out { summary: &run.summary, per_frame: &run.errors })
}
