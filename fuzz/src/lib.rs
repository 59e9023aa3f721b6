//! The fuzz harnesses, shared by the libFuzzer targets (`fuzz_targets/`) and
//! the property tests of the default suite (`crates/slushsim/tests/it/fuzz_props.rs`
//! includes `cases.rs`).

pub mod cases;
