#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| ww_model::fuzz::feature_frame(data));
