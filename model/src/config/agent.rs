//! The camera agents' parameters in booth.toml (`[agent]`).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// `[agent]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentConfig {
    /// The feature plugin: a shipped name (`motion-edge`, `hough-lines`, `silhouette`) or a
    /// `.wasm` path (relative to the booth file).
    #[serde(default = "default_plugin")]
    pub plugin: String,
    /// Parameters passed to a plugin at init, per plugin name.
    #[serde(default)]
    pub plugin_params: BTreeMap<String, BTreeMap<String, toml::Value>>,
    /// Longest a plugin may take for one frame, ms.
    #[serde(default = "default_deadline")]
    pub frame_deadline_ms: u64,
    /// Most memory a plugin may use, MiB.
    #[serde(default = "default_memory")]
    pub memory_mib: u64,
    /// Processed frames kept for scoring (the tracker names the frame it scores).
    #[serde(default = "default_ring")]
    pub ring_frames: usize,
    /// Raw frames waiting to be processed; when full the oldest is dropped (and counted).
    #[serde(default = "default_queue")]
    pub queue_frames: usize,
    /// Particles accepted in one scoring request.
    #[serde(default = "default_max_particles")]
    pub max_particles: u32,
    /// Scoring threads beside the first, at idle priority (Linux): they take a request's
    /// particles only while a core would otherwise wait (0: none).
    #[serde(default = "default_idle_helpers")]
    pub idle_helpers: usize,
    /// A boundary pixel within this distance of a feature pixel matches, pixels.
    #[serde(default = "default_tolerance")]
    pub edge_tolerance_px: f32,
    /// Distances to the nearest feature pixel are capped here, pixels.
    #[serde(default = "default_cap")]
    pub distance_cap_px: u16,
    /// A preview of the undistorted frame every this many frames (0: none).
    #[serde(default = "default_preview_every")]
    pub preview_every: u32,
    /// The preview is the undistorted frame shrunk by this factor.
    #[serde(default = "default_preview_scale")]
    pub preview_scale: u32,
}

fn default_plugin() -> String {
    "motion-edge".into()
}
fn default_deadline() -> u64 {
    50
}
fn default_memory() -> u64 {
    64
}
fn default_ring() -> usize {
    8
}
fn default_queue() -> usize {
    2
}
fn default_max_particles() -> u32 {
    20_000
}
fn default_idle_helpers() -> usize {
    1
}
fn default_tolerance() -> f32 {
    2.0
}
fn default_cap() -> u16 {
    12
}
fn default_preview_every() -> u32 {
    3
}
fn default_preview_scale() -> u32 {
    4
}

impl Default for AgentConfig {
    fn default() -> Self {
        Self {
            plugin: default_plugin(),
            plugin_params: BTreeMap::new(),
            frame_deadline_ms: default_deadline(),
            memory_mib: default_memory(),
            ring_frames: default_ring(),
            queue_frames: default_queue(),
            max_particles: default_max_particles(),
            idle_helpers: default_idle_helpers(),
            edge_tolerance_px: default_tolerance(),
            distance_cap_px: default_cap(),
            preview_every: default_preview_every(),
            preview_scale: default_preview_scale(),
        }
    }
}

impl AgentConfig {
    /// The `key=value` lines for a plugin of this name.
    pub fn params_blob(&self, plugin: &str) -> Vec<u8> {
        let Some(table) = self.plugin_params.get(plugin) else { return Vec::new() };
        let mut out = String::new();
        for (k, v) in table {
            let v = match v {
                toml::Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            out.push_str(&format!("{k}={v}\n"));
        }
        out.into_bytes()
    }

    /// Checks ranges; the error names the field.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        if self.plugin.trim().is_empty() {
            return Err(("plugin", "must name a plugin".into()));
        }
        if !(1..=10_000).contains(&self.frame_deadline_ms) {
            return Err(("frame_deadline_ms", format!("{} ms: use 1 to 10000", self.frame_deadline_ms)));
        }
        if !(1..=4096).contains(&self.memory_mib) {
            return Err(("memory_mib", format!("{} MiB: use 1 to 4096", self.memory_mib)));
        }
        if !(1..=256).contains(&self.ring_frames) {
            return Err(("ring_frames", format!("{}: use 1 to 256", self.ring_frames)));
        }
        if !(1..=64).contains(&self.queue_frames) {
            return Err(("queue_frames", format!("{}: use 1 to 64", self.queue_frames)));
        }
        if self.max_particles == 0 {
            return Err(("max_particles", "must be above 0".into()));
        }
        if self.idle_helpers > 16 {
            return Err(("idle_helpers", format!("{}: use 0 to 16", self.idle_helpers)));
        }
        if !(self.edge_tolerance_px >= 0.0 && self.edge_tolerance_px <= 64.0) {
            return Err(("edge_tolerance_px", format!("{}: use 0 to 64", self.edge_tolerance_px)));
        }
        if !(1..=255).contains(&self.distance_cap_px) {
            return Err(("distance_cap_px", format!("{}: use 1 to 255", self.distance_cap_px)));
        }
        if !(1..=32).contains(&self.preview_scale) {
            return Err(("preview_scale", format!("{}: use 1 to 32", self.preview_scale)));
        }
        for (plugin, table) in &self.plugin_params {
            for (k, v) in table {
                if !matches!(v, toml::Value::Integer(_) | toml::Value::Float(_) | toml::Value::String(_)) {
                    return Err(("plugin_params", format!("{plugin}.{k}: use a number or a string")));
                }
            }
        }
        Ok(())
    }
}
