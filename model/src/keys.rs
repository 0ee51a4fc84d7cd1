//! Every Zenoh key expression of the system, built in one place (DESIGN.md section 8). The
//! prefix is configurable (default `ww`); camera ids are the booth's camera names.

use thiserror::Error;

/// The default key prefix.
pub const DEFAULT_PREFIX: &str = "ww";

/// A prefix that cannot be used.
#[derive(Debug, Error, PartialEq, Eq)]
#[error("key prefix {prefix:?} is not usable: {problem}")]
pub struct KeyError {
    /// The prefix given.
    pub prefix: String,
    /// What is wrong.
    pub problem: &'static str,
}

/// The key expressions under one prefix.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Keys {
    prefix: String,
}

fn valid_chunk(s: &str) -> bool {
    !s.is_empty()
        && !s.contains(['*', '$', '?', '#', ' '])
        && !s.starts_with('/')
        && !s.ends_with('/')
        && !s.contains("//")
}

impl Default for Keys {
    fn default() -> Self {
        Self { prefix: DEFAULT_PREFIX.to_owned() }
    }
}

impl Keys {
    /// Keys under `prefix` (one or more plain chunks, e.g. `ww` or `lab/booth1`).
    pub fn new(prefix: &str) -> Result<Self, KeyError> {
        if !valid_chunk(prefix) {
            return Err(KeyError {
                prefix: prefix.to_owned(),
                problem: "use plain chunks like ww or lab/booth1, no wildcards",
            });
        }
        Ok(Self { prefix: prefix.to_owned() })
    }

    /// The prefix.
    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// Hands (tracker publishes, JSON).
    pub fn hands(&self) -> String {
        format!("{}/hands", self.prefix)
    }

    /// Head (tracker publishes, JSON).
    pub fn head(&self) -> String {
        format!("{}/head", self.prefix)
    }

    /// Full pose (tracker publishes, JSON).
    pub fn pose(&self) -> String {
        format!("{}/pose", self.prefix)
    }

    /// Tracker status (JSON).
    pub fn tracker_status(&self) -> String {
        format!("{}/tracker/status", self.prefix)
    }

    /// Raw frames of one camera (sim, replay or network camera publishes, postcard).
    pub fn cam_raw(&self, camera: &str) -> String {
        format!("{}/cam/{camera}/raw", self.prefix)
    }

    /// Feature images of one camera (agent publishes).
    pub fn cam_feature(&self, camera: &str) -> String {
        format!("{}/cam/{camera}/feature", self.prefix)
    }

    /// Previews of one camera's undistorted frames (agent publishes).
    pub fn cam_preview(&self, camera: &str) -> String {
        format!("{}/cam/{camera}/preview", self.prefix)
    }

    /// Agent status (JSON).
    pub fn cam_status(&self, camera: &str) -> String {
        format!("{}/cam/{camera}/status", self.prefix)
    }

    /// The scoring queryable of one camera.
    pub fn cam_score(&self, camera: &str) -> String {
        format!("{}/cam/{camera}/score", self.prefix)
    }

    /// The scoring queryables of all cameras.
    pub fn cam_score_all(&self) -> String {
        format!("{}/cam/*/score", self.prefix)
    }

    /// Every camera's previews.
    pub fn cam_preview_all(&self) -> String {
        format!("{}/cam/*/preview", self.prefix)
    }

    /// Every camera's feature images.
    pub fn cam_feature_all(&self) -> String {
        format!("{}/cam/*/feature", self.prefix)
    }

    /// The tracker's hands, head and pose in one subscription (every key one chunk under the
    /// prefix; nothing else is published there).
    pub fn tracker_outputs(&self) -> String {
        format!("{}/*", self.prefix)
    }

    /// The tracker's status and the synthetic booth's truth in one subscription (every key two
    /// chunks under the prefix: `tracker/status`, `sim/truth` and liveliness tokens, which are
    /// not samples).
    pub fn status_and_truth(&self) -> String {
        format!("{}/*/*", self.prefix)
    }

    /// The plugin queryable of one camera.
    pub fn cam_plugin(&self, camera: &str) -> String {
        format!("{}/cam/{camera}/plugin", self.prefix)
    }

    /// All agents' status.
    pub fn cam_status_all(&self) -> String {
        format!("{}/cam/*/status", self.prefix)
    }

    /// Ground truth from the synthetic booth (JSON).
    pub fn sim_truth(&self) -> String {
        format!("{}/sim/truth", self.prefix)
    }

    /// Liveliness token of a camera agent.
    pub fn alive_cam(&self, camera: &str) -> String {
        format!("{}/alive/cam/{camera}", self.prefix)
    }

    /// Liveliness tokens of all camera agents.
    pub fn alive_cam_all(&self) -> String {
        format!("{}/alive/cam/*", self.prefix)
    }

    /// Liveliness token of the tracker.
    pub fn alive_tracker(&self) -> String {
        format!("{}/alive/tracker", self.prefix)
    }

    /// Liveliness token of the sim publisher.
    pub fn alive_sim(&self) -> String {
        format!("{}/alive/sim", self.prefix)
    }

    /// Every liveliness token.
    pub fn alive_all(&self) -> String {
        format!("{}/alive/**", self.prefix)
    }

    /// The camera id in a per-camera key (`{prefix}/cam/{id}/...`), if it is one.
    pub fn camera_of<'a>(&self, key: &'a str) -> Option<&'a str> {
        let rest = key.strip_prefix(&self.prefix)?.strip_prefix("/cam/")?;
        rest.split('/').next().filter(|s| !s.is_empty())
    }

    /// The camera id of a camera agent's liveliness token.
    pub fn camera_of_alive<'a>(&self, key: &'a str) -> Option<&'a str> {
        key.strip_prefix(&self.prefix)?.strip_prefix("/alive/cam/").filter(|s| !s.is_empty() && !s.contains('/'))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_follow_the_design() {
        let k = Keys::default();
        assert_eq!(k.hands(), "ww/hands");
        assert_eq!(k.cam_raw("left"), "ww/cam/left/raw");
        assert_eq!(k.cam_score_all(), "ww/cam/*/score");
        assert_eq!(k.alive_cam("right"), "ww/alive/cam/right");
        assert_eq!(k.camera_of("ww/cam/ceiling/feature"), Some("ceiling"));
        assert_eq!(k.camera_of("ww/hands"), None);
        assert_eq!(k.camera_of_alive("ww/alive/cam/left"), Some("left"));
        let lab = Keys::new("lab/booth1").unwrap();
        assert_eq!(lab.head(), "lab/booth1/head");
        assert_eq!(lab.camera_of("ww/cam/left/raw"), None);
    }

    #[test]
    fn bad_prefixes_are_refused() {
        for p in ["", "ww/*", "/ww", "ww/", "a//b", "w w"] {
            assert!(Keys::new(p).is_err(), "{p:?}");
        }
    }
}
