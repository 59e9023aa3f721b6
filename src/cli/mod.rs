//! Subcommands of the `slushsim` binary, one file each.

pub mod calibrate;
