#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _accepted = ww_model::fuzz::score_request(data);
});
