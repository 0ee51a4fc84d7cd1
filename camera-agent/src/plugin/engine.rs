//! The wasmtime engine of an agent and compiled plugins: one engine (epoch interruption, the
//! pooling allocator, a 5 ms epoch ticker), plugins compiled and checked against the ABI once.

use std::sync::Arc;
use std::time::Duration;

use sha2::{Digest, Sha256};
use wasmtime::{
    Config, Engine, InstanceAllocationStrategy, InstancePre, Linker, Module, PoolingAllocationConfig, ResourceLimiter,
    Store,
};

use super::PluginError;
use super::instance::read_string;

/// The ABI version this host speaks (plugins/README.md).
pub const ABI_VERSION: u32 = 1;
/// Epoch tick, the granularity of deadlines. 5 ms, not 1: three agents waking a thousand times a
/// second each cost about 5 % of an agent's CPU on two cores, and a 50 ms deadline needs no finer
/// grain.
const TICK_MS: u64 = 5;
const TICK: Duration = Duration::from_millis(TICK_MS);
/// Instances the pool holds at once (active, candidate, fallback, probes).
const POOL_INSTANCES: u32 = 16;

/// Per-plugin limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Deadline of one frame, ms (init gets ten times as long).
    pub frame_deadline_ms: u64,
    /// Memory cap of one plugin instance, MiB.
    pub memory_mib: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Self { frame_deadline_ms: 50, memory_mib: 64 }
    }
}

/// Store data: the memory limiter, which remembers that it refused a grow.
#[derive(Debug)]
pub struct HostState {
    cap_bytes: usize,
    pub(crate) denied: bool,
}

impl ResourceLimiter for HostState {
    fn memory_growing(&mut self, _current: usize, desired: usize, _maximum: Option<usize>) -> wasmtime::Result<bool> {
        if desired > self.cap_bytes {
            self.denied = true;
            return Ok(false);
        }
        Ok(true)
    }

    fn table_growing(&mut self, _current: usize, desired: usize, _maximum: Option<usize>) -> wasmtime::Result<bool> {
        Ok(desired <= 65_536)
    }
}

/// One parameter a plugin declares.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamDoc {
    /// Name.
    pub name: String,
    /// Default value.
    pub default: String,
    /// What it does.
    pub meaning: String,
}

/// What a plugin says about itself.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PluginInfo {
    /// Its name.
    pub name: String,
    /// Its ABI version.
    pub abi_version: u32,
    /// Its parameters.
    pub params: Vec<ParamDoc>,
    /// SHA-256 of the module bytes, hex.
    pub sha256: String,
    /// Size of the module, bytes.
    pub size_bytes: usize,
}

impl PluginInfo {
    /// The first 12 hex digits of the hash (for logs and status).
    pub fn short_hash(&self) -> &str {
        &self.sha256[..12]
    }

    /// Checks `key=value` lines against the declared parameters.
    pub fn check_params(&self, blob: &[u8]) -> Result<(), PluginError> {
        for line in String::from_utf8_lossy(blob).lines() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let key = line.split('=').next().unwrap_or("").trim();
            if !self.params.iter().any(|p| p.name == key) {
                return Err(PluginError::UnknownParam {
                    key: key.to_owned(),
                    plugin: self.name.clone(),
                    known: self.params.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", "),
                });
            }
        }
        Ok(())
    }
}

/// A compiled, checked plugin, ready to instantiate (cheap: microseconds with the pool).
pub struct PluginCode {
    pub(crate) pre: InstancePre<HostState>,
    /// What it says about itself.
    pub info: PluginInfo,
}

impl std::fmt::Debug for PluginCode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PluginCode").field("info", &self.info).finish_non_exhaustive()
    }
}

/// The engine shared by an agent's plugins.
#[derive(Debug)]
pub struct PluginEngine {
    engine: Engine,
    linker: Linker<HostState>,
    /// The limits every instance runs under.
    pub limits: Limits,
}

impl PluginEngine {
    /// An engine with epoch interruption and a pooled memory cap; starts the epoch ticker.
    pub fn new(limits: Limits) -> Result<Arc<Self>, PluginError> {
        let engine_err = |e: wasmtime::Error| PluginError::Engine { message: e.to_string() };
        let mut config = Config::new();
        config.epoch_interruption(true);
        let mut pool = PoolingAllocationConfig::new();
        pool.total_memories(POOL_INSTANCES)
            .total_tables(POOL_INSTANCES)
            .total_core_instances(POOL_INSTANCES)
            .max_memory_size((limits.memory_mib as usize) << 20);
        config.allocation_strategy(InstanceAllocationStrategy::Pooling(pool));
        let engine = Engine::new(&config).map_err(engine_err)?;
        let weak = engine.weak();
        std::thread::Builder::new()
            .name("ww-plugin-epoch".into())
            .spawn(move || {
                while let Some(engine) = weak.upgrade() {
                    engine.increment_epoch();
                    drop(engine);
                    std::thread::sleep(TICK);
                }
            })
            .map_err(|e| PluginError::Engine { message: format!("epoch ticker: {e}") })?;
        let linker = Linker::new(&engine);
        Ok(Arc::new(Self { engine, linker, limits }))
    }

    /// A store for one instance, under the limits.
    pub(crate) fn store(&self) -> Store<HostState> {
        let mut store =
            Store::new(&self.engine, HostState { cap_bytes: (self.limits.memory_mib as usize) << 20, denied: false });
        store.limiter(|s| s);
        store
    }

    /// Epoch ticks for a budget in ms.
    pub(crate) fn ticks(&self, ms: u64) -> u64 {
        ms.div_ceil(TICK_MS).max(1)
    }

    /// Compiles and checks a plugin: a WebAssembly module with the ABI's exports and version.
    pub fn load(&self, bytes: &[u8]) -> Result<Arc<PluginCode>, PluginError> {
        if !bytes.starts_with(b"\0asm") {
            return Err(PluginError::NotWasm {
                message: "the file does not start with the WebAssembly magic number".into(),
            });
        }
        let module =
            Module::new(&self.engine, bytes).map_err(|e| PluginError::NotWasm { message: format!("{e:#}") })?;
        let pre = self.linker.instantiate_pre(&module).map_err(|e| PluginError::MissingExport {
            name: "(imports)",
            detail: format!("the module imports something the host does not provide: {e}"),
        })?;
        let mut store = self.store();
        store.set_epoch_deadline(self.ticks(self.limits.frame_deadline_ms * 10));
        let instance = pre.instantiate(&mut store).map_err(|e| super::instance::fault(e, &store, &self.limits))?;
        let version = instance
            .get_typed_func::<(), u32>(&mut store, "ww_abi_version")
            .map_err(|e| PluginError::MissingExport { name: "ww_abi_version", detail: e.to_string() })?
            .call(&mut store, ())
            .map_err(|e| super::instance::fault(e, &store, &self.limits))?;
        if version != ABI_VERSION {
            return Err(PluginError::AbiMismatch { found: version, expected: ABI_VERSION });
        }
        let name = read_string(&instance, &mut store, "ww_name_ptr", "ww_name_len", &self.limits)?;
        let params_doc = read_string(&instance, &mut store, "ww_params_ptr", "ww_params_len", &self.limits)?;
        // Every function the frame path needs must exist with the right type now, not later.
        super::instance::Exports::get(&instance, &mut store)?;
        let info = PluginInfo {
            name,
            abi_version: version,
            params: parse_params_doc(&params_doc),
            sha256: hex(&Sha256::digest(bytes)),
            size_bytes: bytes.len(),
        };
        Ok(Arc::new(PluginCode { pre, info }))
    }
}

fn parse_params_doc(doc: &str) -> Vec<ParamDoc> {
    doc.lines()
        .filter_map(|line| {
            let (decl, meaning) = line.split_once(':').unwrap_or((line, ""));
            let (name, default) = decl.split_once('=').unwrap_or((decl, ""));
            let name = name.trim();
            (!name.is_empty()).then(|| ParamDoc {
                name: name.to_owned(),
                default: default.trim().to_owned(),
                meaning: meaning.trim().to_owned(),
            })
        })
        .collect()
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}
