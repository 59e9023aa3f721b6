//! Fig. 4b of a driven run (issue 7, item 15): the model's F_T/F_n over the
//! noisy measured slip is drawn as dots inside the plot area, not as a line
//! that zigzags across the figure and, in the PNG, through the title.

use assert_cmd::Command;

use crate::tempdir;

/// The model's colour in the figures (the first of the palette).
const MODEL: (u8, u8, u8) = (31, 119, 180);

#[test]
fn the_model_is_dots_inside_the_plot_area_of_the_mu_slip_figure() {
    let dir = tempdir();
    let syn = dir.path().join("syn.csv");
    Command::cargo_bin("slushsim")
        .unwrap()
        .args(["measure", "synth", "--out"])
        .arg(&syn)
        .assert()
        .success();
    let out = dir.path().join("m");
    // no --cutoff: the raw, noisy slip of the synthetic test
    Command::cargo_bin("slushsim")
        .unwrap()
        .args(["run", "-q", "--drive"])
        .arg(&syn)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let svg = std::fs::read_to_string(out.join("figures/fig4b_mu_slip.svg")).unwrap();
    let blue = format!("#{:02X}{:02X}{:02X}", MODEL.0, MODEL.1, MODEL.2);
    let model_lines = svg
        .split("<polyline")
        .skip(1)
        .filter(|p| p.split('>').next().unwrap().contains(&blue))
        .count();
    assert_eq!(model_lines, 0, "the model is drawn as a line");
    assert!(svg.matches(&format!("fill=\"{blue}\"")).count() > 1000);
    // the PNG: no model pixel above the plot area (the title band) or left
    // of it (the axis labels)
    let png = std::fs::read(out.join("figures/fig4b_mu_slip.png")).unwrap();
    let mut reader = png::Decoder::new(std::io::Cursor::new(png))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let w = info.width as usize;
    let stray = buf[..info.buffer_size()]
        .chunks(3)
        .enumerate()
        .filter(|(i, c)| {
            let (x, y) = (i % w, i / w);
            (y < 45 || x < 110) && (c[0], c[1], c[2]) == MODEL
        })
        .count();
    assert_eq!(stray, 0, "model pixels outside the plot area");
}
