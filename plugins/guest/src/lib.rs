//! ww-plugin-guest: what a Watching Window feature plugin is made of.
//!
//! A plugin is a `#![no_std]` type implementing [`Plugin`]; `export_plugin!(Type)` turns it
//! into the versioned core-module ABI of plugins/README.md when built for wasm32, and expands to
//! nothing natively, so the same code runs in native tests and benchmarks through [`Native`].
//!
//! The guest owns its buffers: the host asks for a parameter buffer and an input buffer once,
//! copies bytes in, and reads `width * height` output bytes at the pointer `ww_process` returns.
//! Nothing is allocated per frame.

#![no_std]

extern crate alloc;

use alloc::vec;
use alloc::vec::Vec;

/// The ABI version this crate implements; the host refuses any other.
pub const ABI_VERSION: u32 = 1;

/// Why a plugin refused to start. Messages are static: plugins carry no formatting code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InitError {
    /// What is wrong.
    pub message: &'static str,
    /// The parameter concerned, if any (copied from the parameter blob).
    pub key: Option<&'static str>,
}

impl InitError {
    /// An error without a parameter.
    pub const fn new(message: &'static str) -> Self {
        Self { message, key: None }
    }
}

/// The `key=value` lines the host passes at init (ASCII, one per line).
#[derive(Debug, Clone, Copy)]
pub struct Params<'a> {
    blob: &'a [u8],
}

fn trim(mut s: &[u8]) -> &[u8] {
    while let [first, rest @ ..] = s {
        if first.is_ascii_whitespace() { s = rest } else { break }
    }
    while let [rest @ .., last] = s {
        if last.is_ascii_whitespace() { s = rest } else { break }
    }
    s
}

impl<'a> Params<'a> {
    /// Wraps a parameter blob.
    pub fn new(blob: &'a [u8]) -> Self {
        Self { blob }
    }

    fn entries(&self) -> impl Iterator<Item = (&'a [u8], &'a [u8])> + 'a {
        self.blob.split(|&b| b == b'\n').filter_map(|line| {
            let line = trim(line);
            if line.is_empty() || line[0] == b'#' {
                return None;
            }
            let eq = line.iter().position(|&b| b == b'=').unwrap_or(line.len());
            Some((trim(&line[..eq]), trim(line.get(eq + 1..).unwrap_or(&[]))))
        })
    }

    fn raw(&self, key: &str) -> Option<&'a [u8]> {
        self.entries().filter(|(k, _)| *k == key.as_bytes()).map(|(_, v)| v).last()
    }

    /// Every key must be one of `known`; the error names the first other one.
    pub fn only(&self, known: &[&'static str]) -> Result<(), InitError> {
        for (k, _) in self.entries() {
            if !known.iter().any(|n| n.as_bytes() == k) {
                return Err(InitError::new("unknown parameter"));
            }
        }
        Ok(())
    }

    /// An unsigned integer parameter, `default` when absent, within `lo..=hi`.
    pub fn u32(&self, key: &'static str, default: u32, lo: u32, hi: u32) -> Result<u32, InitError> {
        let Some(v) = self.raw(key) else { return Ok(default) };
        let bad = InitError { message: "not a whole number in range", key: Some(key) };
        if v.is_empty() || v.len() > 9 || !v.iter().all(u8::is_ascii_digit) {
            return Err(bad);
        }
        let n = v.iter().fold(0u32, |acc, d| acc * 10 + u32::from(d - b'0'));
        if n < lo || n > hi { Err(bad) } else { Ok(n) }
    }

    /// A decimal parameter (`12`, `0.5`, `2.25`), `default` when absent, within `lo..=hi`.
    pub fn f32(&self, key: &'static str, default: f32, lo: f32, hi: f32) -> Result<f32, InitError> {
        let Some(v) = self.raw(key) else { return Ok(default) };
        let bad = InitError { message: "not a decimal number in range", key: Some(key) };
        let (int, frac) = match v.iter().position(|&b| b == b'.') {
            Some(dot) => (&v[..dot], &v[dot + 1..]),
            None => (v, &v[v.len()..]),
        };
        if int.is_empty() || int.len() > 6 || frac.len() > 6 || !int.iter().chain(frac).all(u8::is_ascii_digit) {
            return Err(bad);
        }
        let mut x = int.iter().fold(0.0f32, |acc, d| acc * 10.0 + f32::from(d - b'0'));
        let mut scale = 0.1f32;
        for d in frac {
            x += f32::from(d - b'0') * scale;
            scale *= 0.1;
        }
        if x < lo || x > hi { Err(bad) } else { Ok(x) }
    }
}

/// A feature stage: frames in (undistorted, `channels` bytes per pixel), one byte per pixel out
/// (0 or 255).
pub trait Plugin: Sized {
    /// Short name, e.g. `motion-edge`.
    const NAME: &'static str;
    /// Parameter documentation, one `name=default: meaning` per line.
    const PARAMS: &'static str;

    /// Starts a plugin for frames of this size; all buffers are allocated here.
    fn new(width: u32, height: u32, channels: u32, params: &Params<'_>) -> Result<Self, InitError>;

    /// Processes one frame. `input` has `width * height * channels` bytes, `output`
    /// `width * height`.
    fn process(&mut self, input: &[u8], output: &mut [u8]);
}

/// Luma of an RGB pixel (BT.601 weights in 1/256), or the byte itself for grey.
#[inline]
pub fn luma(px: &[u8]) -> u8 {
    match px {
        [r, g, b, ..] => ((77 * u32::from(*r) + 150 * u32::from(*g) + 29 * u32::from(*b) + 128) >> 8) as u8,
        [v] => *v,
        _ => 0,
    }
}

/// Converts a frame to grey into `out` (`width * height` bytes), with [`luma`]'s weights.
/// RGB is taken 16 pixels at a time from fixed-size arrays so the compiler can de-interleave
/// with shuffles; the tail goes pixel by pixel.
pub fn to_grey(input: &[u8], channels: usize, out: &mut [u8]) {
    if channels == 1 {
        out.copy_from_slice(&input[..out.len()]);
        return;
    }
    let blocks = out.len() / 16;
    let (head, tail) = out.split_at_mut(blocks * 16);
    for (o, px) in head.chunks_exact_mut(16).zip(input.chunks_exact(48)) {
        let (Ok(o), Ok(px)) = (<&mut [u8; 16]>::try_from(o), <&[u8; 48]>::try_from(px)) else { continue };
        for i in 0..16 {
            let (r, g, b) = (u16::from(px[3 * i]), u16::from(px[3 * i + 1]), u16::from(px[3 * i + 2]));
            o[i] = ((77 * r + 150 * g + 29 * b + 128) >> 8) as u8;
        }
    }
    for (o, px) in tail.iter_mut().zip(input[blocks * 48..].chunks_exact(channels)) {
        *o = luma(px);
    }
}

/// The guest side of the ABI for one plugin type: its buffers and its instance.
#[derive(Debug)]
pub struct Guest<P> {
    params: Vec<u8>,
    input: Vec<u8>,
    output: Vec<u8>,
    plugin: Option<P>,
    error: &'static str,
    error_key: &'static str,
}

impl<P: Plugin> Default for Guest<P> {
    fn default() -> Self {
        Self { params: Vec::new(), input: Vec::new(), output: Vec::new(), plugin: None, error: "", error_key: "" }
    }
}

impl<P: Plugin> Guest<P> {
    /// A buffer of `len` bytes for the parameter blob.
    pub fn alloc_params(&mut self, len: u32) -> *mut u8 {
        self.params = vec![0; len as usize];
        self.params.as_mut_ptr()
    }

    /// Starts the plugin; 0 on success, -1 with [`Self::error`] set otherwise.
    pub fn init(&mut self, width: u32, height: u32, channels: u32, params_len: u32) -> i32 {
        self.plugin = None;
        let n = params_len as usize;
        if n > self.params.len() {
            self.error = "parameter length exceeds the parameter buffer";
            return -1;
        }
        if width == 0 || height == 0 || width > 8192 || height > 8192 || !(channels == 1 || channels == 3) {
            self.error = "frame size or channels not supported (1 or 3 channels, at most 8192 pixels a side)";
            return -1;
        }
        match P::new(width, height, channels, &Params::new(&self.params[..n])) {
            Ok(p) => {
                let pixels = width as usize * height as usize;
                self.input = vec![0; pixels * channels as usize];
                self.output = vec![0; pixels];
                self.plugin = Some(p);
                0
            }
            Err(e) => {
                self.error = e.message;
                self.error_key = e.key.unwrap_or("");
                -1
            }
        }
    }

    /// The input buffer (its length must be the frame's size), or null.
    pub fn alloc_input(&mut self, len: u32) -> *mut u8 {
        if self.plugin.is_none() || len as usize != self.input.len() {
            return core::ptr::null_mut();
        }
        self.input.as_mut_ptr()
    }

    /// Processes the input buffer; the output pointer, or null before a successful init.
    pub fn process(&mut self) -> *const u8 {
        match &mut self.plugin {
            Some(p) => {
                p.process(&self.input, &mut self.output);
                self.output.as_ptr()
            }
            None => core::ptr::null(),
        }
    }

    /// The last init error (and the parameter it concerns, or empty).
    pub fn error(&self) -> (&'static str, &'static str) {
        (self.error, self.error_key)
    }
}

/// The same plugin run natively, with the same contract as the wasm host (tests, benchmarks).
#[derive(Debug)]
pub struct Native<P> {
    plugin: P,
    output: Vec<u8>,
    input_len: usize,
}

impl<P: Plugin> Native<P> {
    /// Starts the plugin with a parameter blob.
    pub fn new(width: u32, height: u32, channels: u32, params: &[u8]) -> Result<Self, InitError> {
        let plugin = P::new(width, height, channels, &Params::new(params))?;
        let pixels = width as usize * height as usize;
        Ok(Self { plugin, output: vec![0; pixels], input_len: pixels * channels as usize })
    }

    /// Processes a frame (`None` if its size is wrong) and returns the feature image.
    pub fn process(&mut self, input: &[u8]) -> Option<&[u8]> {
        if input.len() != self.input_len {
            return None;
        }
        self.plugin.process(input, &mut self.output);
        Some(&self.output)
    }
}

/// Interior mutability for the single guest instance of a wasm module (wasm32 guests are single
/// threaded and the host calls one export at a time).
#[derive(Debug)]
pub struct GuestCell<T>(core::cell::UnsafeCell<Option<T>>);

// SAFETY: only compiled into single-threaded wasm32 modules; see `get`.
unsafe impl<T> Sync for GuestCell<T> {}

impl<T> GuestCell<T> {
    /// An empty cell.
    pub const fn new() -> Self {
        Self(core::cell::UnsafeCell::new(None))
    }

    /// The value, created on first use.
    ///
    /// # Safety
    /// No other reference from `get` may be alive: true for the exports generated by
    /// `export_plugin!`, each of which takes one reference for the duration of one host call.
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn get(&self, make: impl FnOnce() -> T) -> &mut T {
        // SAFETY: guaranteed by the caller (one host call at a time, single thread).
        let slot = unsafe { &mut *self.0.get() };
        slot.get_or_insert_with(make)
    }
}

impl<T> Default for GuestCell<T> {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(target_arch = "wasm32")]
mod wasm_runtime;

/// Exports `$plugin` through the ABI (wasm32 only; nothing natively).
#[macro_export]
macro_rules! export_plugin {
    ($plugin:ty) => {
        #[cfg(target_arch = "wasm32")]
        mod __ww_exports {
            #[allow(unused_imports)]
            use super::*;
            use $crate::{Guest, GuestCell, Plugin};
            static GUEST: GuestCell<Guest<$plugin>> = GuestCell::new();

            fn guest() -> &'static mut Guest<$plugin> {
                // SAFETY: each export below takes this reference for one host call only.
                unsafe { GUEST.get(Guest::default) }
            }

            #[unsafe(no_mangle)]
            pub extern "C" fn ww_abi_version() -> u32 {
                $crate::ABI_VERSION
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn ww_name_ptr() -> *const u8 {
                <$plugin as Plugin>::NAME.as_ptr()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn ww_name_len() -> u32 {
                <$plugin as Plugin>::NAME.len() as u32
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn ww_params_ptr() -> *const u8 {
                <$plugin as Plugin>::PARAMS.as_ptr()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn ww_params_len() -> u32 {
                <$plugin as Plugin>::PARAMS.len() as u32
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn ww_alloc_params(len: u32) -> *mut u8 {
                guest().alloc_params(len)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn ww_init(width: u32, height: u32, channels: u32, params_len: u32) -> i32 {
                guest().init(width, height, channels, params_len)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn ww_error_ptr() -> *const u8 {
                guest().error().0.as_ptr()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn ww_error_len() -> u32 {
                guest().error().0.len() as u32
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn ww_error_key_ptr() -> *const u8 {
                guest().error().1.as_ptr()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn ww_error_key_len() -> u32 {
                guest().error().1.len() as u32
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn ww_alloc_input(len: u32) -> *mut u8 {
                guest().alloc_input(len)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn ww_process() -> *const u8 {
                guest().process()
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_parse_and_check() {
        let p = Params::new(b"threshold = 12\n# comment\nscale=0.25\n\n");
        assert_eq!(p.u32("threshold", 3, 0, 255), Ok(12));
        assert_eq!(p.u32("other", 3, 0, 255), Ok(3));
        assert_eq!(p.f32("scale", 1.0, 0.0, 1.0), Ok(0.25));
        assert!(p.only(&["threshold", "scale"]).is_ok());
        assert!(p.only(&["threshold"]).is_err());
        let bad = Params::new(b"threshold=-4\nscale=x");
        assert_eq!(bad.u32("threshold", 3, 0, 255).unwrap_err().key, Some("threshold"));
        assert!(bad.f32("scale", 1.0, 0.0, 1.0).is_err());
        assert!(Params::new(b"threshold=300").u32("threshold", 3, 0, 255).is_err());
    }

    #[test]
    fn luma_weights_sum_to_one() {
        assert_eq!(luma(&[255, 255, 255]), 255);
        assert_eq!(luma(&[0, 0, 0]), 0);
        assert_eq!(luma(&[9]), 9);
    }
}
