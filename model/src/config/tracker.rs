//! The tracker's parameters in booth.toml (`[tracker]`). The particle filters read them; the
//! meaning of each is documented in docs/tracker.md.

use serde::{Deserialize, Serialize};

/// Which particle-filter scheme runs (section 4.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// Chained filters: root, then both shoulders, then both elbows (the thesis's winner).
    #[default]
    Decomposed,
    /// One filter over the whole upper body, with occlusion and `L_body` (scheme A).
    Whole,
}

/// Particles per filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleCounts {
    /// Root filter (head centre and torso yaw).
    pub root: usize,
    /// Each shoulder filter.
    pub shoulder: usize,
    /// Each elbow filter.
    pub elbow: usize,
    /// The whole-body filter.
    pub whole: usize,
}

impl Default for ParticleCounts {
    fn default() -> Self {
        Self { root: 1000, shoulder: 1000, elbow: 1000, whole: 3000 }
    }
}

/// How raw counts become weights.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LikelihoodConfig {
    /// Sharpening: weights are `exp(beta * (score - best score))`.
    pub beta: f64,
    /// Best score above which the filter counts as tracking (the thesis's 1.7 on its scale).
    pub tracking_threshold: f64,
    /// Best score below which a part counts as not moving (the thesis's 1.2).
    pub zero_movement_threshold: f64,
}

impl Default for LikelihoodConfig {
    fn default() -> Self {
        Self { beta: 30.0, tracking_threshold: 0.45, zero_movement_threshold: 0.2 }
    }
}

/// `[tracker]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackerConfig {
    /// Filter scheme.
    #[serde(default)]
    pub scheme: Scheme,
    /// Seed of the filters' random numbers (runs are reproducible).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// How long a scoring round waits for the cameras, ms; late cameras are left out.
    #[serde(default = "default_deadline")]
    pub round_deadline_ms: u64,
    /// Particles per filter.
    #[serde(default)]
    pub particles: ParticleCounts,
    /// Likelihood shaping.
    #[serde(default)]
    pub likelihood: LikelihoodConfig,
}

fn default_seed() -> u64 {
    1
}

fn default_deadline() -> u64 {
    25
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self {
            scheme: Scheme::default(),
            seed: default_seed(),
            round_deadline_ms: default_deadline(),
            particles: ParticleCounts::default(),
            likelihood: LikelihoodConfig::default(),
        }
    }
}

impl TrackerConfig {
    /// Checks ranges; the error names the field.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let p = &self.particles;
        for (name, n) in [
            ("particles.root", p.root),
            ("particles.shoulder", p.shoulder),
            ("particles.elbow", p.elbow),
            ("particles.whole", p.whole),
        ] {
            if n == 0 || n > 100_000 {
                return Err((name, format!("{n} particles: use 1 to 100000")));
            }
        }
        if self.round_deadline_ms == 0 || self.round_deadline_ms > 10_000 {
            return Err(("round_deadline_ms", format!("{} ms: use 1 to 10000", self.round_deadline_ms)));
        }
        let l = &self.likelihood;
        if !(l.beta > 0.0 && l.beta.is_finite()) {
            return Err(("likelihood.beta", format!("{} must be above 0", l.beta)));
        }
        if !(l.zero_movement_threshold.is_finite() && l.tracking_threshold.is_finite())
            || l.zero_movement_threshold >= l.tracking_threshold
        {
            return Err(("likelihood.zero_movement_threshold", "must be below likelihood.tracking_threshold".into()));
        }
        Ok(())
    }
}
