//! Measurement CSV bytes → import → analysis, fit and drive tables.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    slushsim_testkit::fuzz_cases::measurement_csv_bytes(data);
});
