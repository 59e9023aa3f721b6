//! `slushsim scenario`: the reference scenario as a commented TOML file.

use std::path::PathBuf;

use anyhow::Result;
use slushsim::scenario::REFERENCE_TOML;

#[derive(clap::Args)]
pub struct ScenarioArgs {
    /// Write it to this file instead of standard output (an existing file needs --force).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Overwrite an existing --out file.
    #[arg(long)]
    force: bool,
}

pub fn run(a: ScenarioArgs) -> Result<()> {
    match a.out {
        None => {
            out!("{REFERENCE_TOML}");
            Ok(())
        }
        Some(p) => super::write_new_file(&p, REFERENCE_TOML.as_bytes(), a.force),
    }
}
