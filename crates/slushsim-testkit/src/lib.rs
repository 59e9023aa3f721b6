//! Helpers shared by the tests of the slushsim workspace (a dev-only crate,
//! never published): the import-graph check that keeps the layers free of
//! circles ([`imports`]).

pub mod imports;
