//! `ww plugin ...`: feature plugins from the command line.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Subcommand;
use ww_camera_agent::plugin::{Limits, PluginEngine, run_sequence};

#[derive(Debug, Subcommand)]
pub enum PluginCommand {
    /// Run a plugin over a PNG sequence (sorted by name), one feature PNG out per frame.
    Run {
        /// The plugin (.wasm).
        plugin: PathBuf,
        /// Folder of input PNGs.
        #[arg(long)]
        input: PathBuf,
        /// Folder for the feature PNGs (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// A plugin parameter (repeatable); `ww plugin info` lists them.
        #[arg(long = "param", value_name = "KEY=VALUE", value_parser = param)]
        params: Vec<String>,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Print a plugin's name, ABI version, parameters and hash.
    Info {
        /// The plugin (.wasm).
        plugin: PathBuf,
    },
}

/// The sandbox limits.
#[derive(Debug, Clone, clap::Args)]
pub struct LimitArgs {
    /// Longest time a frame may take in the plugin, ms.
    #[arg(long, default_value_t = 50)]
    pub deadline_ms: u64,
    /// Most memory the plugin may use, MiB.
    #[arg(long, default_value_t = 64)]
    pub memory_mib: u64,
}

impl LimitArgs {
    pub fn limits(&self) -> Limits {
        Limits { frame_deadline_ms: self.deadline_ms, memory_mib: self.memory_mib }
    }
}

fn param(s: &str) -> Result<String, String> {
    let (k, v) = s.split_once('=').ok_or_else(|| format!("expected KEY=VALUE, got {s:?}"))?;
    if k.trim().is_empty() || v.contains('\n') {
        return Err(format!("expected KEY=VALUE, got {s:?}"));
    }
    Ok(format!("{}={}", k.trim(), v.trim()))
}

fn load(engine: &PluginEngine, path: &PathBuf) -> anyhow::Result<std::sync::Arc<ww_camera_agent::plugin::PluginCode>> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    engine.load(&bytes).with_context(|| format!("{} cannot be used as a plugin", path.display()))
}

impl PluginCommand {
    pub fn run(self) -> anyhow::Result<ExitCode> {
        match self {
            PluginCommand::Run { plugin, input, out, params, limits } => {
                let engine = PluginEngine::new(limits.limits())?;
                let code = load(&engine, &plugin)?;
                let blob = params.join("\n");
                let report = run_sequence(&engine, &code, &input, &out, blob.as_bytes())?;
                outln!(
                    "{}: {} frames, {:.2} ms a frame in the plugin, {} feature pixels on; written to {}",
                    code.info.name,
                    report.frames,
                    report.mean_ms,
                    report.pixels_on,
                    out.display()
                );
            }
            PluginCommand::Info { plugin } => {
                let engine = PluginEngine::new(Limits::default())?;
                let code = load(&engine, &plugin)?;
                let i = &code.info;
                outln!("name         {}", i.name);
                outln!("abi_version  {}", i.abi_version);
                outln!("sha256       {}", i.sha256);
                outln!("size_bytes   {}", i.size_bytes);
                outln!("parameters");
                for p in &i.params {
                    outln!("  {}={}  {}", p.name, p.default, p.meaning);
                }
            }
        }
        Ok(ExitCode::SUCCESS)
    }
}
