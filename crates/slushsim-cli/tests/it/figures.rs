//! Figures and the report (issue 4): written, non-empty, the declared size,
//! decodable; the report holds every figure and the claims table.

use std::path::Path;

use predicates::prelude::*;

use crate::tempdir;

use slushsim_testkit::slushsim;

const FIGURES: [&str; 9] = [
    "fig4_force_coefficient",
    "fig5_sub_block_load",
    "fig6_layer_velocities",
    "fig7_sub_block_velocity",
    "fig8_9_heat_flow",
    "velocity_profile",
    "heat_per_layer",
    "energy_budget",
    "melt",
];

/// Decodes a PNG and returns (width, height, distinct colours seen).
fn decode_png(bytes: &[u8]) -> (u32, u32, usize) {
    let dec = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let px = &buf[..info.buffer_size()];
    let mut colours = std::collections::HashSet::new();
    for c in px.chunks(3).step_by(97) {
        colours.insert((c[0], c[1], c[2]));
    }
    (info.width, info.height, colours.len())
}

fn check_figure(dir: &Path, name: &str) {
    let png = std::fs::read(dir.join(format!("figures/{name}.png"))).unwrap();
    let (w, h, colours) = decode_png(&png);
    assert_eq!((w, h), (1200, 750), "{name}");
    // a blank image has one colour; lines, text and axes give many
    assert!(
        colours > 10,
        "{name}: only {colours} colours, the figure looks empty"
    );
    let svg = std::fs::read_to_string(dir.join(format!("figures/{name}.svg"))).unwrap();
    assert!(
        svg.contains("<svg") && svg.contains("width=\"1200\"") && svg.contains("height=\"750\""),
        "{name}"
    );
    assert!(
        svg.contains("<text") && svg.trim_end().ends_with("</svg>"),
        "{name}"
    );
}

#[test]
fn run_draws_every_figure_and_plot_and_report_follow() {
    let dir = tempdir();
    let out = dir.path().join("r");
    slushsim()
        .args(["run", "--duration", "8", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("drew 9 figures"));
    for f in FIGURES {
        check_figure(&out, f);
    }
    // the axis labels are in the SVG text
    let svg = std::fs::read_to_string(out.join("figures/fig6_layer_velocities.svg")).unwrap();
    assert!(
        svg.contains("velocity [m/s]")
            && svg.contains("time t [s]")
            && svg.contains("v_8")
            && svg.contains("v_9")
    );

    // redraw with other layers and instants
    std::fs::remove_dir_all(out.join("figures")).unwrap();
    slushsim()
        .arg("plot")
        .arg(&out)
        .args([
            "--layers",
            "1,5,9",
            "--heat-layers",
            "9,2",
            "--instants",
            "0.5,4,8",
        ])
        .assert()
        .success();
    for f in FIGURES {
        check_figure(&out, f);
    }
    let svg = std::fs::read_to_string(out.join("figures/fig6_layer_velocities.svg")).unwrap();
    assert!(svg.contains("v_1") && svg.contains("v_5"));
    let svg = std::fs::read_to_string(out.join("figures/velocity_profile.svg")).unwrap();
    assert!(svg.contains("t = 4.00 s"));

    // the report: every figure embedded, the claims table, no external resource
    slushsim().arg("report").arg(&out).assert().success();
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(
        html.matches("data:image/png;base64,").count(),
        FIGURES.len()
    );
    for f in FIGURES {
        assert!(
            html.contains(&format!("<figure id=\"{f}\"")),
            "{f} missing from the report"
        );
    }
    for c in ["C1", "C2", "C3", "C4"] {
        assert!(html.contains(&format!("<td>{c}</td>")), "{c} missing");
    }
    assert!(html.contains("class=\"pass\"") || html.contains("class=\"fail\""));
    assert!(
        html.contains("relative residual")
            && html.contains("accepted steps")
            && html.contains("[sub_block]")
    );
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"));
    // an embedded image decodes
    use base64::Engine as _;
    let start = html.find("data:image/png;base64,").unwrap() + "data:image/png;base64,".len();
    let end = start + html[start..].find('"').unwrap();
    let png = base64::engine::general_purpose::STANDARD
        .decode(&html[start..end])
        .unwrap();
    assert_eq!(decode_png(&png).0, 1200);
}

#[test]
fn a_measurement_run_adds_the_mu_slip_figure() {
    let dir = tempdir();
    let syn = dir.path().join("syn.csv");
    slushsim()
        .args(["measure", "synth", "--out"])
        .arg(&syn)
        .assert()
        .success();
    let out = dir.path().join("m");
    slushsim()
        .arg("run")
        .arg("--drive")
        .arg(&syn)
        .args(["--cutoff", "20", "--out"])
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("drew 10 figures"));
    check_figure(&out, "fig4b_mu_slip");
    let svg = std::fs::read_to_string(out.join("figures/fig4b_mu_slip.svg")).unwrap();
    assert!(svg.contains("Magic Formula") && svg.contains("B = 14."));
    let svg = std::fs::read_to_string(out.join("figures/fig4_force_coefficient.svg")).unwrap();
    assert!(svg.contains("measured"));
    slushsim().arg("report").arg(&out).assert().success();
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(html.matches("data:image/png;base64,").count(), 10);
    assert!(html.contains("synthetic"));
}

#[test]
fn no_figures_and_bad_plot_options() {
    let dir = tempdir();
    let out = dir.path().join("r");
    slushsim()
        .args(["run", "--duration", "0.5", "--no-figures", "--out"])
        .arg(&out)
        .assert()
        .success();
    assert!(!out.join("figures").exists());
    slushsim()
        .arg("plot")
        .arg(&out)
        .args(["--layers", "12"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "layer 12 does not exist; layers are 1 to 9",
        ));
    slushsim()
        .arg("plot")
        .arg(&out)
        .args(["--instants", "3"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("outside the run"));
    assert!(!out.join("figures").exists());
    slushsim()
        .arg("report")
        .arg(dir.path().join("nothing"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("cannot read"));
}
