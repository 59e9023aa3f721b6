//! Command-line front ends of the library capabilities, one file each.

pub mod calibrate;
pub mod convergence;
pub mod rolling;
pub mod study;
