#![no_main]
use std::sync::{Arc, LazyLock};

use ww_camera_agent::plugin::{Limits, PluginEngine};

static ENGINE: LazyLock<Arc<PluginEngine>> =
    LazyLock::new(|| PluginEngine::new(Limits { frame_deadline_ms: 50, memory_mib: 64 }).expect("engine"));

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _loaded = ww_camera_agent::fuzz::plugin_module(&ENGINE, data);
});
