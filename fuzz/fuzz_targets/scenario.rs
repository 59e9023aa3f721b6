//! Scenario text → parse → validate → a short run (capped in the harness).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    slushsim_testkit::fuzz_cases::scenario_bytes(data);
});
