//! `slushsim plot`: the figures of a results directory, and any columns of
//! one or more runs on one figure (a front over `slushsim::figures`).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use slushsim::figures::{
    Columns, Figure, PlotOptionError, PlotOptions, Results, overlay, render_all,
};
use slushsim::output::{Summary, write_atomic};

/// Which layers and instants the figures show.
#[derive(clap::Args, Clone, Default)]
pub struct PlotArgs {
    /// Layers of the velocity figure, comma-separated, 1-based [default: N-1,N].
    #[arg(long, value_delimiter = ',')]
    pub layers: Option<Vec<usize>>,
    /// Layers of the heat-flow figure [default: N-1,N/2].
    #[arg(long, value_delimiter = ',')]
    pub heat_layers: Option<Vec<usize>>,
    /// Instants of the velocity profile, in s [default: 0.1 t_end, peak, 0.75 t_end, t_end].
    #[arg(long, allow_hyphen_values = true, value_delimiter = ',')]
    pub instants: Option<Vec<f64>>,
}

/// A [`PlotOptionError`] with the option named by its flag.
pub fn flag_message(e: &PlotOptionError) -> String {
    e.with_name(match e.option() {
        "velocity_layers" => "--layers",
        "heat_layers" => "--heat-layers",
        _ => "--instants",
    })
}

impl PlotArgs {
    pub fn options(&self) -> PlotOptions {
        PlotOptions {
            velocity_layers: self.layers.clone(),
            heat_layers: self.heat_layers.clone(),
            instants: self.instants.clone(),
        }
    }
}

#[derive(clap::Args)]
pub struct PlotCmd {
    /// Results directories (timeseries.csv and summary.json); several only with --columns.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Draw these columns of timeseries.csv against time, comma-separated (e.g. v_9,v_b), on one figure.
    #[arg(long, value_delimiter = ',')]
    columns: Option<Vec<String>>,
    /// With --columns: the figure's file, .png or .svg [default: DIR/figures/columns_<names>.png and .svg].
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    plot: PlotArgs,
    /// Print nothing but errors.
    #[arg(long, short)]
    quiet: bool,
}

/// Reads a results directory (the time series through a bounded decimated copy).
pub fn load_results(dir: &Path) -> Result<Results> {
    let json_path = dir.join("summary.json");
    let json = std::fs::read_to_string(&json_path)
        .with_context(|| format!("cannot read {}", json_path.display()))?;
    let summary: Summary = serde_json::from_str(&json)
        .with_context(|| format!("{} is not a slushsim summary", json_path.display()))?;
    let columns = Columns::read(&dir.join("timeseries.csv"), None, &["mu_T"])?;
    Ok(Results { columns, summary })
}

/// Writes the figures of `r` into `dir/figures` (each file atomically).
pub fn write_figures(dir: &Path, figs: &[Figure]) -> Result<usize> {
    slushsim::output::write_figures(dir, figs)
        .with_context(|| format!("cannot write the figures into {}", dir.display()))
}

pub fn run(a: PlotCmd) -> Result<()> {
    let Some(cols) = &a.columns else {
        if a.dirs.len() > 1 || a.out.is_some() {
            bail!("several directories and --out need --columns (e.g. --columns mu_T)");
        }
        let dir = &a.dirs[0];
        if super::rolling::is_rolling_dir(dir) {
            return super::rolling::plot(dir);
        }
        let r = load_results(dir)?;
        let figs = render_all(&r, &a.plot.options())?;
        let k = write_figures(dir, &figs)?;
        if !a.quiet {
            outln!(
                "slushsim plot: drew {k} figures into {}/figures (PNG and SVG)",
                dir.display()
            );
        }
        return Ok(());
    };
    let mut series = Vec::new();
    for d in &a.dirs {
        let c = Columns::read(
            &d.join("timeseries.csv"),
            Some(cols),
            &cols.iter().map(String::as_str).collect::<Vec<_>>(),
        )?;
        series.push((d.display().to_string(), c));
    }
    let fig = overlay(&series, cols).context("--columns")?;
    let written = match &a.out {
        Some(p) => {
            let bytes = match p.extension().and_then(|e| e.to_str()) {
                Some("png") => fig.png.clone(),
                Some("svg") => fig.svg.clone().into_bytes(),
                _ => bail!(
                    "--out {}: the figure's file must end in .png or .svg",
                    p.display()
                ),
            };
            write_atomic(p, &bytes).with_context(|| format!("cannot write {}", p.display()))?;
            p.display().to_string()
        }
        None => {
            write_figures(&a.dirs[0], std::slice::from_ref(&fig))?;
            format!("{}/figures/{}.png and .svg", a.dirs[0].display(), fig.name)
        }
    };
    if !a.quiet {
        outln!("slushsim plot: drew {} into {written}", cols.join(", "));
    }
    Ok(())
}
