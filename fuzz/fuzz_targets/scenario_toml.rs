#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| ww_sim::fuzz::scenario_toml(data));
