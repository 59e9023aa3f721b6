//! The contents of `slushsim run`'s outputs for the reference scenario: every
//! checked column against the quantity its name promises (README "Output"),
//! computed independently (closed forms of the reference drive, or the SciPy
//! reference of `reference_values.rs`); the summary against the same; and
//! the SVG figures against the data they draw.

use std::path::Path;

use assert_cmd::Command;

use crate::reference_values::REFERENCE;
use crate::tempdir;

const N: usize = 9;
const VDR: f64 = 48.0 / 3.6;

use slushsim_testkit::read_csv;

fn rel(got: f64, want: f64) -> f64 {
    ((got - want) / want).abs()
}

fn reference_run(dir: &Path) {
    Command::cargo_bin("slushsim")
        .unwrap()
        .args(["run", "-q", "--out"])
        .arg(dir)
        .assert()
        .success();
}

#[test]
fn reference_outputs_hold_the_quantities_their_names_promise() {
    let tmp = tempdir();
    let out = tmp.path().join("r");
    reference_run(&out);
    let c = read_csv(&out.join("timeseries.csv"));
    let col =
        |name: &str| -> &Vec<f64> { c.get(name).unwrap_or_else(|| panic!("no column {name}")) };
    let t = col("t");
    assert_eq!(t.len(), 14001);
    assert_eq!(t[14000], 14.0);
    for k in 0..t.len() {
        let tk = t[k];
        // the reference drive (docs/model.md §11): V_dr = 48 km/h, S_x = 0.3 t/14,
        // V_T = V_dr (1 + S_x), F_z = 4000 N, F_n = F_z A/A_print, h linear 40 → 20 mm
        let s = 0.3 * tk / 14.0;
        assert!((col("V_dr")[k] - VDR).abs() < 1e-12, "V_dr at {tk}");
        // S_x = (V_T − V_dr)/V_dr cancels digits: absolute
        assert!((col("S_x")[k] - s).abs() <= 1e-14, "S_x at {tk}");
        assert!(rel(col("V_T")[k], VDR * (1.0 + s)) < 1e-14, "V_T at {tk}");
        assert_eq!(col("F_z")[k], 4000.0);
        assert!(rel(col("F_n")[k], 4000.0 * 1e-4 / 0.0191) < 1e-15);
        assert!(
            rel(col("h")[k], 0.04 - 0.02 * tk / 14.0) < 1e-14,
            "h at {tk}"
        );
        assert_eq!(col("rho")[k], 850.0);
        // μ_T = F_T / F_n
        let mu = col("F_T")[k] / col("F_n")[k];
        assert!(
            (col("mu_T")[k] - mu).abs() <= 1e-14 * mu.abs(),
            "mu_T at {tk}"
        );
        // q_b − deflection = x_T = ∫ V_T dt = V_dr (t + 0.3 t²/28)
        let x_t = VDR * (tk + 0.3 * tk * tk / 28.0);
        let q = col("q_b")[k] - col("deflection")[k];
        assert!(
            (q - x_t).abs() < 1e-9 * x_t.max(1.0),
            "x_T at {tk}: {q} vs {x_t}"
        );
        // Q_i = P_{i−1}, Q_N = P_{N−1} + P_T (docs/model.md §8)
        for i in 1..N {
            assert_eq!(col(&format!("Q_{i}"))[k], col(&format!("P_{}", i - 1))[k]);
        }
        let qn = col(&format!("P_{}", N - 1))[k] + col("P_T")[k];
        assert!((col(&format!("Q_{N}"))[k] - qn).abs() <= 1e-14 * qn.abs());
    }
    // x_T(14 s) = 13.333 (14 + 2.1) = 214.667 m
    let q_end = col("q_b")[14000] - col("deflection")[14000];
    assert!((q_end - 214.666_666_666_666_66).abs() < 1e-9, "{q_end}");
    // the columns of the SciPy reference instants (tolerances: reference_run.rs)
    for row in REFERENCE.iter() {
        let k = (row[0] * 1e3).round() as usize;
        for i in 0..N {
            let v = col(&format!("v_{}", i + 1))[k];
            assert!(rel(v, row[1 + i]) < 3e-8, "v_{} at {}", i + 1, row[0]);
            let e = col(&format!("E_{}", i + 1))[k];
            assert!(rel(e, row[N + 3 + i]) < 1.5e-5, "E_{} at {}", i + 1, row[0]);
        }
        assert!(rel(col("v_b")[k], row[N + 1]) < 3e-8, "v_b at {}", row[0]);
        assert!(rel(col("mu_T")[k], row[N + 2]) < 3e-7, "mu_T at {}", row[0]);
    }

    // summary.json
    let s = crate::summary(&out);
    let peak = REFERENCE.iter().find(|r| r[0] == 6.792).unwrap();
    // the peak is located on the dense output, within one output interval
    // of the largest sample (6.792 s)
    let peak_time = s["peak_time"].as_f64().unwrap();
    assert!((peak_time - 6.792).abs() < 1e-3, "{peak_time}");
    assert!(rel(s["peak_force_coefficient"].as_f64().unwrap(), peak[N + 2]) < 3e-7);
    assert!(rel(s["peak_slip"].as_f64().unwrap(), 0.3 * peak_time / 14.0) < 1e-12);
    let end = &REFERENCE[REFERENCE.len() - 1];
    for i in 0..N {
        let e = s["heat_per_layer"][i].as_f64().unwrap();
        assert!(rel(e, end[N + 3 + i]) < 1.5e-5, "heat_per_layer[{i}]");
        assert!(rel(e, col(&format!("E_{}", i + 1))[14000]) < 1e-14);
    }
    assert_eq!(s["samples"].as_u64().unwrap(), 14001);
    check_figures(&out.join("figures"));
}

/// A polyline of an SVG: stroke colour and points (x, y) in pixels.
fn polylines(svg: &str) -> Lines {
    let mut out = Vec::new();
    for part in svg.split("<polyline").skip(1) {
        let tag = &part[..part.find('>').unwrap()];
        let attr = |name: &str| {
            let key = format!("{name}=\"");
            let start = tag.find(&key).unwrap() + key.len();
            tag[start..start + tag[start..].find('"').unwrap()].to_string()
        };
        let pts = attr("points")
            .split_whitespace()
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect();
        out.push((attr("stroke"), pts));
    }
    out
}

/// Stroke colour and points of each polyline.
type Lines = Vec<(String, Vec<(f64, f64)>)>;

/// Data lines (coloured, more than `min` points) and the x extent of the axes.
fn data_lines(dir: &Path, name: &str, min: usize) -> (Lines, f64, f64) {
    let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
    let lines = polylines(&svg);
    let axes: Vec<f64> = lines
        .iter()
        .filter(|(c, _)| c == "#000000")
        .flat_map(|(_, p)| p.iter().map(|q| q.0))
        .collect();
    let (x0, x1) = (
        axes.iter().cloned().fold(f64::INFINITY, f64::min),
        axes.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    );
    let data: Vec<_> = lines
        .into_iter()
        .filter(|(c, p)| c != "#000000" && p.len() > min)
        .collect();
    assert!(!data.is_empty(), "{name}: no data line drawn");
    (data, x0, x1)
}

fn x_span(p: &[(f64, f64)]) -> (f64, f64) {
    p.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
            (a.min(q.0), b.max(q.0))
        })
}

fn check_figures(dir: &Path) {
    // every time-series figure draws lines across the whole run (0 → 14 s)
    for name in [
        "fig4_force_coefficient",
        "fig5_sub_block_load",
        "fig6_layer_velocities",
        "fig7_sub_block_velocity",
        "fig8_9_heat_flow",
        "energy_budget",
    ] {
        let (data, x0, x1) = data_lines(dir, name, 100);
        for (colour, p) in &data {
            let (a, b) = x_span(p);
            assert!(
                b - a > 0.98 * (x1 - x0),
                "{name}: line {colour} spans x {a}..{b} of the axes' {x0}..{x1}"
            );
        }
    }
    // Fig. 4: the highest point of F_T/F_n is at the peak time, 6.792 of 14 s
    let (data, _, _) = data_lines(dir, "fig4_force_coefficient", 100);
    let p = &data[0].1;
    let (a, b) = x_span(p);
    let top = p
        .iter()
        .cloned()
        .fold((0.0, f64::INFINITY), |m, q| if q.1 < m.1 { q } else { m });
    let x_peak = a + (b - a) * 6.792 / 14.0;
    assert!(
        (top.0 - x_peak).abs() <= 3.0,
        "peak drawn at x {} not {x_peak}",
        top.0
    );
    // Fig. 6: V_dr is flat and V_T a straight rising line starting on it
    // (V_T = V_dr (1 + 0.3 t/14)); the layers lie between them at the end
    let (data, _, _) = data_lines(dir, "fig6_layer_velocities", 100);
    let flat: Vec<_> = data
        .iter()
        .filter(|(_, p)| p.iter().all(|q| q.1 == p[0].1))
        .collect();
    assert_eq!(flat.len(), 1, "one flat line (V_dr)");
    let vdr_y = flat[0].1[0].1;
    let rising: Vec<_> = data
        .iter()
        .filter(|(_, p)| {
            let (first, last) = (p[0], p[p.len() - 1]);
            last.1 < first.1
                && p.iter().all(|q| {
                    let line = first.1 + (last.1 - first.1) * (q.0 - first.0) / (last.0 - first.0);
                    (q.1 - line).abs() <= 1.5 // pixel rounding of x and y
                })
        })
        .collect();
    assert_eq!(rising.len(), 1, "one straight rising line (V_T)");
    assert_eq!(rising[0].1[0].1, vdr_y, "V_T starts at V_dr");
    // heat per layer: 9 bars growing from layer 1 to 9 (E_i increases, C3)
    let svg = std::fs::read_to_string(dir.join("heat_per_layer.svg")).unwrap();
    let mut bars: Vec<(f64, f64)> = svg
        .split("<rect")
        .skip(1)
        .filter(|r| !r.contains("#FFFFFF"))
        .map(|r| {
            let num = |key: &str| -> f64 {
                let k = format!(" {key}=\"");
                let s = r.find(&k).unwrap() + k.len();
                r[s..s + r[s..].find('"').unwrap()].parse().unwrap()
            };
            (num("x"), num("height"))
        })
        .collect();
    bars.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    assert_eq!(bars.len(), N, "{bars:?}");
    assert!(bars.windows(2).all(|w| w[1].1 > w[0].1), "{bars:?}");
    // velocity profile: four instants, each drum + 9 layers + sub-block
    let (data, _, _) = data_lines(dir, "velocity_profile", 5);
    assert_eq!(data.len(), 4);
    assert!(data.iter().all(|(_, p)| p.len() == N + 2));
}
