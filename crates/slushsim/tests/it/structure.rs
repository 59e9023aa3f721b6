//! The library's files import each other top-down: no circles (issue 27;
//! what counts as an import: slushsim_testkit::imports).

use std::path::Path;

/// Circles left to their owners, each with the reason; the test fails on any
/// other, and on one of these once it is gone (so the list shrinks).
const KNOWN: &[(&[&str], &str)] = &[];

#[test]
fn no_import_circles_between_the_library_files() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let circles = slushsim_testkit::imports::circles(&src).unwrap();
    slushsim_testkit::imports::assert_only_known(&circles, KNOWN);
}
