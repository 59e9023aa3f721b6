//! The library's files import each other top-down: no circles (issue 27;
//! what counts as an import: slushsim_testkit::imports).

use std::path::Path;

/// Circles allowed, each with its reason: none any more (the last three,
/// model/params ↔ thermal, scenario → tiretest → scenario and tire/fit ↔
/// solve, went with model/error.rs, tiretest::SpecError and tire/point.rs).
/// The test fails on any circle, and on a listed one once it is gone.
const KNOWN: &[(&[&str], &str)] = &[];

#[test]
fn no_import_circles_between_the_library_files() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let circles = slushsim_testkit::imports::circles(&src).unwrap();
    slushsim_testkit::imports::assert_only_known(&circles, KNOWN);
}
