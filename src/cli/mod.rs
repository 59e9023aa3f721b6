//! Subcommands of the `slushsim` binary, one file each; each is a thin
//! front over a library module.

pub mod convergence;
