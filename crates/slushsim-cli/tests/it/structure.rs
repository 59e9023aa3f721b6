//! The command line's files import each other top-down: no circles
//! (issue 27; what counts as an import: slushsim_testkit::imports).

use std::path::Path;

#[test]
fn no_import_circles_between_the_cli_files() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let circles = slushsim_testkit::imports::circles(&src).unwrap();
    slushsim_testkit::imports::assert_only_known(&circles, &[]);
}
