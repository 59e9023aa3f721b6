//! The library's files import each other top-down: no circles (issue 27;
//! what counts as an import: slushsim_testkit::imports).

use std::path::Path;

/// Circles left to their owners, each with the reason; the test fails on any
/// other, and on one of these once it is gone (so the list shrinks).
const KNOWN: &[(&[&str], &str)] = &[
    (
        &["model/params.rs", "model/thermal.rs"],
        "ParamError lives in params.rs, which thermal.rs raises and params.rs builds on; model/ is the lead's",
    ),
    (
        &["scenario/mod.rs", "tiretest/mod.rs", "tiretest/spec.rs"],
        "the scenario holds the [tire_test] section (tiretest/spec.rs), which imports TireTestError from \
         tiretest/mod.rs, which runs scenarios; moving TireTestError to tiretest/error.rs breaks it (tiretest/ is another helper's)",
    ),
    (
        &["tire/fit.rs", "tire/solve.rs"],
        "tire/ is another helper's",
    ),
];

#[test]
fn no_import_circles_between_the_library_files() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let circles = slushsim_testkit::imports::circles(&src).unwrap();
    slushsim_testkit::imports::assert_only_known(&circles, KNOWN);
}
