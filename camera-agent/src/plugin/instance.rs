//! One running plugin instance: its own store, the ABI's functions, the frame copied in and the
//! feature image read out through checked slices, every call under the epoch deadline.

use wasmtime::{Instance, Memory, Store, Trap, TypedFunc};

use super::PluginError;
use super::engine::{HostState, Limits, PluginCode, PluginEngine};

/// The ABI's functions of an instance.
pub(crate) struct Exports {
    memory: Memory,
    alloc_params: TypedFunc<u32, u32>,
    init: TypedFunc<(u32, u32, u32, u32), i32>,
    error_ptr: TypedFunc<(), u32>,
    error_len: TypedFunc<(), u32>,
    error_key_ptr: TypedFunc<(), u32>,
    error_key_len: TypedFunc<(), u32>,
    alloc_input: TypedFunc<u32, u32>,
    process: TypedFunc<(), u32>,
}

impl std::fmt::Debug for Exports {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Exports")
    }
}

impl Exports {
    pub(crate) fn get(instance: &Instance, store: &mut Store<HostState>) -> Result<Self, PluginError> {
        let missing =
            |name: &'static str| move |e: wasmtime::Error| PluginError::MissingExport { name, detail: e.to_string() };
        Ok(Self {
            memory: instance
                .get_memory(&mut *store, "memory")
                .ok_or(PluginError::MissingExport { name: "memory", detail: "no exported memory".into() })?,
            alloc_params: instance
                .get_typed_func(&mut *store, "ww_alloc_params")
                .map_err(missing("ww_alloc_params"))?,
            init: instance.get_typed_func(&mut *store, "ww_init").map_err(missing("ww_init"))?,
            error_ptr: instance.get_typed_func(&mut *store, "ww_error_ptr").map_err(missing("ww_error_ptr"))?,
            error_len: instance.get_typed_func(&mut *store, "ww_error_len").map_err(missing("ww_error_len"))?,
            error_key_ptr: instance
                .get_typed_func(&mut *store, "ww_error_key_ptr")
                .map_err(missing("ww_error_key_ptr"))?,
            error_key_len: instance
                .get_typed_func(&mut *store, "ww_error_key_len")
                .map_err(missing("ww_error_key_len"))?,
            alloc_input: instance.get_typed_func(&mut *store, "ww_alloc_input").map_err(missing("ww_alloc_input"))?,
            process: instance.get_typed_func(&mut *store, "ww_process").map_err(missing("ww_process"))?,
        })
    }
}

/// Turns a wasmtime error from a call into the plugin's fault.
pub(crate) fn fault(e: wasmtime::Error, store: &Store<HostState>, limits: &Limits) -> PluginError {
    if e.downcast_ref::<Trap>() == Some(&Trap::Interrupt) {
        return PluginError::Timeout { budget_ms: limits.frame_deadline_ms };
    }
    if store.data().denied {
        return PluginError::MemoryLimit { limit_mib: limits.memory_mib };
    }
    match e.downcast_ref::<Trap>() {
        Some(trap) => PluginError::Trap { message: trap.to_string() },
        None => PluginError::Trap { message: format!("{e:#}") },
    }
}

/// A checked copy of `len` bytes at `ptr` of the instance's memory.
fn slice<'a>(
    memory: &Memory,
    store: &'a Store<HostState>,
    ptr: u32,
    len: usize,
    what: &str,
) -> Result<&'a [u8], PluginError> {
    let data = memory.data(store);
    let start = ptr as usize;
    start.checked_add(len).and_then(|end| data.get(start..end)).ok_or_else(|| PluginError::BadOutput {
        message: format!("{what} [{start}, {start}+{len}) lies outside the plugin's {} bytes of memory", data.len()),
    })
}

/// Reads a string the plugin exports as a pointer and a length function.
pub(crate) fn read_string(
    instance: &Instance,
    store: &mut Store<HostState>,
    ptr_fn: &'static str,
    len_fn: &'static str,
    limits: &Limits,
) -> Result<String, PluginError> {
    let ptr = instance
        .get_typed_func::<(), u32>(&mut *store, ptr_fn)
        .map_err(|e| PluginError::MissingExport { name: ptr_fn, detail: e.to_string() })?
        .call(&mut *store, ())
        .map_err(|e| fault(e, store, limits))?;
    let len = instance
        .get_typed_func::<(), u32>(&mut *store, len_fn)
        .map_err(|e| PluginError::MissingExport { name: len_fn, detail: e.to_string() })?
        .call(&mut *store, ())
        .map_err(|e| fault(e, store, limits))?;
    let memory = instance
        .get_memory(&mut *store, "memory")
        .ok_or(PluginError::MissingExport { name: "memory", detail: "no exported memory".into() })?;
    let bytes = slice(&memory, store, ptr, (len as usize).min(4096), ptr_fn)?;
    Ok(String::from_utf8_lossy(bytes).into_owned())
}

/// A started plugin.
#[derive(Debug)]
pub struct PluginInstance {
    store: Store<HostState>,
    exports: Exports,
    input_ptr: u32,
    input_len: usize,
    output_len: usize,
    limits: Limits,
    frame_ticks: u64,
}

impl PluginInstance {
    /// Instantiates `code` in a fresh store and starts it for frames of `width x height x
    /// channels` with the `key=value` parameter blob.
    pub fn start(
        engine: &PluginEngine,
        code: &PluginCode,
        width: u32,
        height: u32,
        channels: u32,
        params: &[u8],
    ) -> Result<Self, PluginError> {
        code.info.check_params(params)?;
        let limits = engine.limits;
        let mut store = engine.store();
        store.set_epoch_deadline(engine.ticks(limits.frame_deadline_ms * 10));
        let instance = code.pre.instantiate(&mut store).map_err(|e| fault(e, &store, &limits))?;
        let exports = Exports::get(&instance, &mut store)?;
        let params_len = u32::try_from(params.len())
            .map_err(|_| PluginError::Init { message: "parameter blob too large".into() })?;
        let pptr = exports.alloc_params.call(&mut store, params_len).map_err(|e| fault(e, &store, &limits))?;
        let dst = (pptr as usize)..(pptr as usize).saturating_add(params.len());
        exports
            .memory
            .data_mut(&mut store)
            .get_mut(dst)
            .ok_or_else(|| PluginError::BadOutput { message: "parameter buffer outside the plugin's memory".into() })?
            .copy_from_slice(params);
        let status = exports
            .init
            .call(&mut store, (width, height, channels, params_len))
            .map_err(|e| fault(e, &store, &limits))?;
        if status != 0 {
            let msg_ptr = exports.error_ptr.call(&mut store, ()).map_err(|e| fault(e, &store, &limits))?;
            let msg_len = exports.error_len.call(&mut store, ()).map_err(|e| fault(e, &store, &limits))?;
            let key_ptr = exports.error_key_ptr.call(&mut store, ()).map_err(|e| fault(e, &store, &limits))?;
            let key_len = exports.error_key_len.call(&mut store, ()).map_err(|e| fault(e, &store, &limits))?;
            let msg = String::from_utf8_lossy(slice(
                &exports.memory,
                &store,
                msg_ptr,
                (msg_len as usize).min(1024),
                "error",
            )?)
            .into_owned();
            let key = String::from_utf8_lossy(slice(
                &exports.memory,
                &store,
                key_ptr,
                (key_len as usize).min(256),
                "error key",
            )?)
            .into_owned();
            let message = if key.is_empty() { msg } else { format!("{key}: {msg}") };
            return Err(PluginError::Init { message });
        }
        let pixels = width as usize * height as usize;
        let input_len = pixels * channels as usize;
        let input_len_u32 =
            u32::try_from(input_len).map_err(|_| PluginError::Init { message: "frame too large".into() })?;
        let input_ptr = exports.alloc_input.call(&mut store, input_len_u32).map_err(|e| fault(e, &store, &limits))?;
        slice(&exports.memory, &store, input_ptr, input_len, "input buffer")?;
        if input_ptr == 0 {
            return Err(PluginError::BadOutput { message: "the plugin gave no input buffer".into() });
        }
        Ok(Self {
            store,
            exports,
            input_ptr,
            input_len,
            output_len: pixels,
            limits,
            frame_ticks: engine.ticks(limits.frame_deadline_ms),
        })
    }

    /// Runs one frame; the feature image (`width * height` bytes) borrowed from the plugin.
    pub fn process(&mut self, frame: &[u8]) -> Result<&[u8], PluginError> {
        if frame.len() != self.input_len {
            return Err(PluginError::FrameSize { got: frame.len(), expected: self.input_len });
        }
        let start = self.input_ptr as usize;
        // The memory may have grown (and moved) since: take the slice again each frame.
        self.exports
            .memory
            .data_mut(&mut self.store)
            .get_mut(start..start + self.input_len)
            .ok_or_else(|| PluginError::BadOutput { message: "input buffer outside the plugin's memory".into() })?
            .copy_from_slice(frame);
        self.store.set_epoch_deadline(self.frame_ticks);
        let limits = self.limits;
        let out = self.exports.process.call(&mut self.store, ()).map_err(|e| fault(e, &self.store, &limits))?;
        if out == 0 {
            return Err(PluginError::BadOutput { message: "null output pointer".into() });
        }
        slice(&self.exports.memory, &self.store, out, self.output_len, "output")
    }
}
