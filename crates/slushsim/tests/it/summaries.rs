//! The numbers of the result files against independent computations
//! (issue 29): the melting record of summary.json (the initial ice from the
//! initial column, the melted ice from the heat balance), every column of a
//! rolling run's passages.csv in its unit, the tolerances a rolling run
//! and a sliding run record, the energy budget of summary.json against
//! its time series, and the peak of a filtered measurement in
//! measurement.json.

use slushsim::measure::AnalysisOptions;
use slushsim::measure::csv::{ImportOptions, parse};
use slushsim::model::{ContactMode, ContactParams, Model, ModelParams, PassageWindow};
use slushsim::output::Summary;
use slushsim::rolling::output::{RollingSummary, passages_csv};
use slushsim::rolling::{record_passage, rolling};
use slushsim::run::{Recorder, run};
use slushsim::scenario::Scenario;
use slushsim::solver::{Method, SolverOptions};

fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs().max(1e-300),
        "{what}: {got} vs {want} (relative {:.2e}, allowed {rel:.0e})",
        (got - want).abs() / want.abs()
    );
}

/// A resolved scenario run with a recorder; the summary of it.
fn recorded(sc: Scenario) -> (Scenario, Recorder, Summary) {
    let sc = sc.resolved("test").unwrap();
    let model = sc.build("test").unwrap();
    let mut rec = Recorder::default();
    let res = run(&model, &sc.run, &sc.solver, &mut rec).unwrap();
    let s = Summary::new(&sc, &res);
    (sc, rec, s)
}

/// The melting record on a column of constant height (no slush leaves):
/// the initial ice is φ0·ρ(0)·A·h(0) of the time series' first row; the
/// frictional heat of every layer went into melting ice and, once a layer
/// has melted out, into warming its water, so Σ E_i = L_f·(melted ice) +
/// c_w·Σ m_i T_i (the exact one-way solution, docs/model.md); the
/// melt-out instants are where the recorded ice first falls below
/// 1e-6·φ0; the final temperatures and the melted mass are the last
/// sample's.
#[test]
fn the_melting_record_balances_the_heat_and_starts_from_the_initial_column() {
    let mut sc = Scenario::default();
    sc.run.duration = 2.0;
    sc.run.output_interval = 1e-3;
    sc.column.height_final = sc.column.height_initial;
    sc.thermal.ice_fraction = 0.002;
    let (sc, rec, s) = recorded(sc);
    let m = s.melting.as_ref().unwrap();
    let area = sc.sub_block.contact_area;
    let phi0 = 0.002;
    let n = rec.ice.len();
    assert_eq!(m.ice_fraction_initial, phi0);
    let m0 = phi0 * rec.density[0] * area * rec.height[0];
    close(m.ice_mass_initial, m0, 1e-12, "initial ice");
    close(
        m0,
        0.002 * 850.0 * 1e-4 * 0.04,
        1e-12,
        "initial ice by hand",
    );
    let last = rec.len() - 1;
    let layer_mass = rec.density[last] * area * rec.height[last] / n as f64;
    let heat: f64 = s.heat_per_layer.iter().sum();
    let warm: f64 = m.final_temperature.iter().sum::<f64>() * layer_mass * 4186.0;
    close(
        m.melted_mass * 333.55e3 + warm,
        heat,
        1e-6,
        "heat into the layers = latent + sensible",
    );
    let ice_left: f64 = (0..n).map(|i| rec.ice[i][last]).sum::<f64>() * layer_mass;
    close(
        m.melted_mass,
        m0 - ice_left,
        1e-9,
        "melted = initial − left",
    );
    assert!(m.melted_mass > 0.0 && m.melted_mass < m0);
    assert_eq!(m.heat_carried_out, 0.0, "no slush left the column");
    // some layers melt out in this run, the bottom one does not
    let out: Vec<usize> = (0..n).filter(|&i| m.melt_out_time[i].is_some()).collect();
    assert!(
        !out.is_empty() && m.melt_out_time[0].is_none(),
        "{:?}",
        m.melt_out_time
    );
    for i in 0..n {
        let first_below = (0..rec.len()).find(|&k| rec.ice[i][k] < 1e-6 * phi0);
        match (m.melt_out_time[i], first_below) {
            (Some(t), Some(k)) => {
                assert!(
                    t <= rec.t[k] + 1e-12 && t > rec.t[k] - 1e-3 - 1e-12,
                    "layer {}: melt-out at {t}, first sample below at {}",
                    i + 1,
                    rec.t[k]
                );
            }
            (None, None) => {}
            (t, k) => panic!("layer {}: melt-out {t:?}, first sample below {k:?}", i + 1),
        }
        assert_eq!(m.final_temperature[i], rec.temperature[i][last]);
        assert!(m.final_temperature[i] >= 0.0);
    }
    let hot = *out.last().unwrap();
    assert!(m.final_temperature[hot] > 0.0, "a melted-out layer warms");
}

/// With a height table the initial column is the table's first height,
/// not `column.height_initial` (which the table replaces): the initial ice
/// follows it.
#[test]
fn the_initial_ice_follows_a_height_table() {
    let text = "[run]\nduration = 0.2\n[column]\nheight_profile = \"table\"\n\
                height_table = { t = [0.0, 0.2], h = [0.03, 0.025] }\n";
    let sc = Scenario::from_toml(text, "table.toml").unwrap();
    assert_eq!(sc.column.height_initial, 0.040);
    let (sc, rec, s) = recorded(sc);
    let m = s.melting.unwrap();
    close(rec.height[0], 0.03, 1e-15, "h(0)");
    let want = sc.thermal.ice_fraction * rec.density[0] * sc.sub_block.contact_area * 0.03;
    close(
        m.ice_mass_initial,
        want,
        1e-12,
        "initial ice of a table column",
    );
}

/// The default rolling run over 1 s (8 passages of a slip ramp 0 → 0.3).
fn rolling_run() -> (Model, ContactParams, slushsim::rolling::RollingResult) {
    let model = Model::new(ModelParams::default(), 1.0).unwrap();
    let contact = ContactParams {
        mode: ContactMode::Rolling,
        ..ContactParams::default()
    };
    let r = rolling(&model, &contact, &SolverOptions::default(), 1.0).unwrap();
    (model, contact, r)
}

/// passages.csv of a rolling run: its header and its rows of numbers.
struct PassagesCsv {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl PassagesCsv {
    fn of(r: &slushsim::rolling::RollingResult) -> Self {
        let csv = passages_csv(r, None);
        let mut lines = csv.lines();
        let header = lines.next().unwrap().split(',').map(String::from).collect();
        let rows = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        PassagesCsv { header, rows }
    }

    /// Column `name` of passage `k`.
    fn get(&self, k: usize, name: &str) -> f64 {
        let j = self.header.iter().position(|h| h == name).unwrap();
        self.rows[k][j]
    }
}

/// The contact length L_c = A_contact/a_print of the default scenario \[m\].
const CONTACT_LENGTH: f64 = 0.0191 / 0.16;

/// A rolling run's work is the sum of its passages' (steps, rejections,
/// evaluations, Jacobians, LU decompositions), one passage a revolution.
#[test]
fn a_rolling_runs_work_is_the_sum_of_its_passages() {
    let (_, _, r) = rolling_run();
    assert_eq!(r.revolutions, 8);
    assert_eq!(r.passages.len(), 8);
    let sum = |f: &dyn Fn(&slushsim::solver::Stats) -> u64| -> u64 {
        r.passages.iter().map(|p| f(&p.stats)).sum()
    };
    assert_eq!(r.stats.steps, sum(&|s| s.steps));
    assert_eq!(r.stats.rejected_steps, sum(&|s| s.rejected_steps));
    assert_eq!(r.stats.rhs_evals, sum(&|s| s.rhs_evals));
    assert_eq!(r.stats.jacobian_evals, sum(&|s| s.jacobian_evals));
    assert_eq!(r.stats.lu_decompositions, sum(&|s| s.lu_decompositions));
}

/// The columns of passages.csv that the schedule and the drive give
/// (README: `t_start`, `t_c` \[s\], `S_x` \[–\], `V_dr`, `V_T` \[m/s\],
/// `F_n_mean` \[N\], `h` \[m\], `steps`), against what they are by their
/// definition: the revolution times t_{k+1} = t_k + 2πR/V_T and
/// t_c = L_c/V_T with L_c = 0.0191/0.16 m, the drive's speeds and load at
/// t_k, the linear height profile; `steps` is the passage's own count.
#[test]
fn passages_csv_schedule_and_drive_columns_are_the_drive_at_each_revolution() {
    let (model, _, r) = rolling_run();
    let csv = PassagesCsv::of(&r);
    assert_eq!(csv.rows.len(), 8);
    let mut t = 0.0;
    for (k, p) in r.passages.iter().enumerate() {
        let get = |name: &str| csv.get(k, name);
        let inp = model.inputs(t);
        let v_t = 13.333_333_333_333_334 * (1.0 + 0.3 * t);
        let what = |c: &str| format!("passage {k}, {c}");
        assert_eq!(get("index"), k as f64);
        close(get("t_start"), t, 1e-12, &what("t_start [s]"));
        close(get("V_dr"), 48.0 / 3.6, 1e-12, &what("V_dr [m/s]"));
        close(get("V_T"), v_t, 1e-12, &what("V_T [m/s]"));
        close(get("t_c"), CONTACT_LENGTH / v_t, 1e-12, &what("t_c [s]"));
        if t > 0.0 {
            close(get("S_x"), 0.3 * t, 1e-12, &what("S_x [-]"));
        } else {
            assert_eq!(get("S_x"), 0.0);
        }
        close(
            get("F_n_mean"),
            4000.0 * 1e-4 / 0.0191,
            1e-12,
            &what("F_n_mean [N]"),
        );
        close(get("h"), 0.040 - 0.020 * t, 1e-12, &what("h [m]"));
        assert_eq!(get("steps"), p.stats.steps as f64);
        assert!(get("steps") >= 1.0 && get("steps").fract() == 0.0);
        // the next revolution starts one wheel turn later
        t += 2.0 * std::f64::consts::PI * inp.radius / inp.tire_speed;
        assert_eq!(inp.radius, 0.30);
    }
}

/// `∫ y dτ` over a recorded passage by trapezoids.
fn trapz(series: &slushsim::rolling::PassageSeries, y: &dyn Fn(usize) -> f64) -> f64 {
    (1..series.t.len())
        .map(|i| 0.5 * (y(i) + y(i - 1)) * (series.t[i] - series.t[i - 1]))
        .sum()
}

/// The integrals and extremes of passage `k` in passages.csv (README:
/// `mu_bar`, `mu_peak`, `sliding_fraction` \[–\], `E_i`, `E_contact` \[J\])
/// against its own time series: μ̄ = ∫F_T dτ / ∫F_n dτ, the peak of F_T/F_n,
/// the sliding share, ∫P_T dτ (trapezoids within 1e-4, the largest sample
/// within 1e-3, the sliding share within 2e-3); the layers' heat is the
/// passage's.
fn check_integrals(
    csv: &PassagesCsv,
    k: usize,
    p: &slushsim::rolling::Passage,
    series: &slushsim::rolling::PassageSeries,
) {
    let get = |name: &str| csv.get(k, name);
    let what = |c: &str| format!("passage {k}, {c}");
    let mu_bar = trapz(series, &|i| series.force[i]) / trapz(series, &|i| series.load[i]);
    close(get("mu_bar"), mu_bar, 1e-4, &what("mu_bar [-]"));
    let peak = series.coefficient.iter().cloned().fold(f64::MIN, f64::max);
    // (the passage's own peak is located on 9 points of every step:
    // the samples miss a sharp peak by up to 2e-4 of it)
    close(get("mu_peak"), peak, 1e-3, &what("mu_peak [-]"));
    let sliding = trapz(series, &|i| {
        (series.slip_velocity[i].abs() > 0.01) as u8 as f64
    });
    assert!(
        (get("sliding_fraction") - sliding / get("t_c")).abs() < 2e-3,
        "{}: {} vs sampled {}",
        what("sliding_fraction [-]"),
        get("sliding_fraction"),
        sliding / get("t_c")
    );
    let contact_heat = trapz(series, &|i| series.contact_heat_flow[i]);
    close(get("E_contact"), contact_heat, 1e-4, &what("E_contact [J]"));
    let layers: Vec<f64> = (1..=9).map(|i| get(&format!("E_{i}"))).collect();
    assert_eq!(layers, p.heat_per_layer);
    assert!(layers.iter().all(|e| *e >= 0.0) && get("E_9") >= get("E_contact"));
}

/// The gross energy that normalises a passage's residual,
/// ∫(|P_drum| + |P_carcass| + |P_cf|) dτ of the recorded states observed by
/// the model with the passage's window (section 17: the column of t_k,
/// frozen) \[J\].
fn gross_energy(
    model: &Model,
    contact: &ContactParams,
    p: &slushsim::rolling::Passage,
    series: &slushsim::rolling::PassageSeries,
) -> f64 {
    let mut windowed = model.clone();
    let mut column = model.column_at(p.start);
    column.height_rate = 0.0;
    column.density_rate = 0.0;
    column.layer_mass_rate = 0.0;
    windowed.set_passage(Some(PassageWindow {
        start: p.start,
        duration: p.duration,
        distribution: contact.pressure_distribution,
        column,
    }));
    let mut obs = windowed.new_observation();
    let mut y = windowed.initial_state();
    let gross_power: Vec<f64> = (0..series.t.len())
        .map(|i| {
            for (j, v) in series.layer_velocity.iter().enumerate() {
                y[windowed.iv(j)] = v[i];
            }
            y[windowed.ivb()] = series.sub_block_velocity[i];
            y[windowed.id()] = series.deflection[i];
            windowed.observe(series.t[i], &y, &mut obs);
            obs.power.drum.abs() + obs.power.carcass.abs() + obs.power.centrifugal.abs()
        })
        .collect();
    trapz(series, &|i| gross_power[i])
}

/// The energy columns of passage `k` (README: `energy_residual` \[J\],
/// `relative_residual` \[–\]): the passage's residual, and the residual over
/// the gross energy of its recorded states (within 1e-4).
fn check_residual(csv: &PassagesCsv, k: usize, p: &slushsim::rolling::Passage, gross: f64) {
    let get = |name: &str| csv.get(k, name);
    let what = |c: &str| format!("passage {k}, {c}");
    close(
        get("energy_residual"),
        p.energy_residual,
        1e-15,
        &what("energy_residual [J]"),
    );
    if get("energy_residual") == 0.0 {
        assert_eq!(get("relative_residual"), 0.0);
    } else {
        close(
            get("energy_residual") / get("relative_residual"),
            gross,
            1e-4,
            &what("relative_residual [-] (energy_residual / gross energy)"),
        );
    }
    assert!(get("relative_residual").abs() < 1e-6);
}

/// The columns of passages.csv that integrate a passage, against the
/// passage's own time series (recorded on 4001 points): its integrals and
/// extremes ([`check_integrals`]) and its energy residual
/// ([`check_residual`]).
#[test]
fn passages_csv_integrals_are_those_of_the_recorded_passage() {
    let (model, contact, r) = rolling_run();
    let csv = PassagesCsv::of(&r);
    assert_eq!(csv.rows.len(), r.passages.len());
    for (k, p) in r.passages.iter().enumerate() {
        let series = record_passage(&model, &contact, &SolverOptions::default(), p, 4001).unwrap();
        check_integrals(&csv, k, p, &series);
        check_residual(&csv, k, p, gross_energy(&model, &contact, p, &series));
    }
}

/// A rolling run records the tolerances it integrated with: rolling mode's
/// 1e-7 and 1e-9 when none is set, a set one as set (with the other one at
/// rolling mode's default), and the same in its resolved scenario.
#[test]
fn a_rolling_run_records_the_tolerances_it_used() {
    let model = Model::new(ModelParams::default(), 0.5).unwrap();
    let contact = ContactParams {
        mode: ContactMode::Rolling,
        ..ContactParams::default()
    };
    for (rtol, atol, want) in [
        (None, None, (1e-7, 1e-9)),
        (Some(1e-9), None, (1e-9, 1e-9)),
        (None, Some(1e-11), (1e-7, 1e-11)),
        (Some(3e-8), Some(2e-10), (3e-8, 2e-10)),
    ] {
        let solver = SolverOptions {
            rtol,
            atol,
            ..SolverOptions::default()
        };
        let r = rolling(&model, &contact, &solver, 0.5).unwrap();
        let mut sc = Scenario::default();
        sc.run.duration = 0.5;
        sc.contact = contact.clone();
        sc.solver = solver.clone();
        let resolved = sc.resolved("t").unwrap();
        let s = RollingSummary::new(&resolved, &r, "rodas4");
        assert_eq!(
            (s.solver.rtol, s.solver.atol),
            want,
            "set {rtol:?} {atol:?}"
        );
        assert_eq!(
            (resolved.solver.rtol, resolved.solver.atol),
            (Some(want.0), Some(want.1))
        );
        // and the run integrated with them: the same work as with both set
        let both = SolverOptions::default().with_tolerances(want.0, want.1);
        assert_eq!(
            s.solver.stats,
            rolling(&model, &contact, &both, 0.5).unwrap().stats
        );
    }
}

/// measurement.json's peak with a cut-off is the filtered series' peak,
/// all three of its numbers at one sample: the largest |μ_x| of the
/// filtered F_x/F_z, the slip (V_T − V_dr)/V_dr of the filtered speeds and
/// the time at that sample. The noise puts the raw peak elsewhere.
#[test]
fn a_filtered_measurement_reports_the_filtered_peak_and_its_slip() {
    let mut csv = String::from("t,F_z,F_x,V_T,V_dr\n");
    let mut x: u64 = 7;
    let mut noise = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        let s = 0.2 * t;
        let mu = 0.3 * (1.4 * (12.0 * s).atan()).sin();
        let fx = 4000.0 * mu + 150.0 * noise();
        let vt = 13.0 * (1.0 + s) + 0.05 * noise();
        csv += &format!("{t},4000,{fx},{vt},13\n");
    }
    let m = parse(&csv, "noisy.csv", &ImportOptions::default()).unwrap();
    let o = AnalysisOptions {
        cutoff_hz: Some(20.0),
        ..AnalysisOptions::default()
    };
    let a = m.analyze(&o).unwrap();
    let f = a.filtered.as_ref().unwrap();
    let mu: Vec<f64> = f
        .longitudinal_force
        .iter()
        .zip(&f.wheel_load)
        .map(|(x, z)| x / z)
        .collect();
    let p = (0..mu.len())
        .max_by(|&i, &j| mu[i].abs().total_cmp(&mu[j].abs()).then(j.cmp(&i)))
        .unwrap();
    let raw_p = (0..m.t.len())
        .max_by(|&i, &j| {
            a.raw.force_coefficient[i]
                .abs()
                .total_cmp(&a.raw.force_coefficient[j].abs())
        })
        .unwrap();
    assert!(p.abs_diff(raw_p) > 20, "filtered {p}, raw {raw_p}");
    let s = &a.summary;
    close(s.peak_force_coefficient, mu[p], 1e-12, "peak μ_x");
    let slip = (f.tire_speed[p] - f.drum_speed[p]) / f.drum_speed[p];
    close(s.peak_slip, slip, 1e-9, "peak slip");
    assert!((s.peak_slip - a.raw.slip[raw_p]).abs() > 1e-3);
    assert_eq!(s.peak_time_s, m.t[p]);
    // and the file says the same
    let dir = crate::tempdir();
    slushsim::output::measurement::write_analysis(dir.path(), &m, &a)
        .unwrap()
        .expect("the twin's Magic Formula fit");
    let j: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("measurement.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(j["peak_slip"].as_f64().unwrap(), s.peak_slip);
    assert_eq!(j["peak_time_s"].as_f64().unwrap(), s.peak_time_s);
    assert_eq!(j["cutoff_hz"].as_f64().unwrap(), 20.0);
}

/// summary.json's energy budget against the time series it summarises
/// (docs/model.md, the energy budget): every work term is its cumulative
/// column at the last row; the frictional heat is Σ E_i there; the contact
/// share is ∫ P_T dt (trapezoids of the 1 ms samples, 1e-5 relative); the
/// mechanical energy change is K + U at the end less at the start; the
/// residual is that change less the net work W_drum + W_carcass + W_cf −
/// Σ E_i − W_sub_block_damping − W_layer_damping − W_mass_change, the
/// energy_residual column at the end; the relative residual is it over
/// W_gross.
#[test]
fn the_energy_budget_of_summary_json_is_its_time_series_at_the_end() {
    let mut sc = Scenario::default();
    sc.run.duration = 2.0;
    sc.run.output_interval = 1e-3;
    let (_, rec, s) = recorded(sc);
    let b = &s.energy_budget;
    let last = rec.len() - 1;
    assert_eq!(rec.t[last], 2.0);
    let w = rec.budget[last];
    let (drum, carcass, cf, sbd, ld, mass, gross) = (w[0], w[1], w[2], w[3], w[4], w[5], w[6]);
    for (got, want, what) in [
        (b.drum_work, drum, "W_drum"),
        (b.carcass_work, carcass, "W_carcass"),
        (b.centrifugal_work, cf, "W_centrifugal"),
        (b.sub_block_damping, sbd, "W_sub_block_damping"),
        (b.layer_damping, ld, "W_layer_damping"),
        (b.mass_change, mass, "W_mass_change"),
        (b.gross_input, gross, "W_gross"),
    ] {
        if want == 0.0 {
            assert_eq!(got, 0.0, "{what}");
        } else {
            close(got, want, 1e-12, what);
        }
    }
    assert!(drum.abs() > 1.0 && gross >= drum.abs(), "{b:?}");
    let heat: f64 = rec.heat.iter().map(|e| e[last]).sum();
    close(b.friction_heat, heat, 1e-12, "friction heat = Σ E_i");
    let p_t: f64 = (1..rec.len())
        .map(|k| 0.5 * (rec.contact_heat[k] + rec.contact_heat[k - 1]) * (rec.t[k] - rec.t[k - 1]))
        .sum();
    assert!(p_t > 0.0);
    close(b.contact_heat, p_t, 1e-5, "contact heat = ∫ P_T dt");
    let me = rec.mechanical_energy[last] - rec.mechanical_energy[0];
    assert!(
        (b.mechanical_energy_change - me).abs() <= 1e-12 * gross,
        "ΔE_mech: {} vs {me}",
        b.mechanical_energy_change
    );
    let residual = me - (drum + carcass + cf - heat - sbd - ld - mass);
    assert!(
        (b.residual - residual).abs() <= 1e-12 * gross,
        "residual: {} vs {residual}",
        b.residual
    );
    assert!(
        (b.residual - rec.energy_residual[last]).abs() <= 1e-12 * gross,
        "residual {} vs the energy_residual column's {}",
        b.residual,
        rec.energy_residual[last]
    );
    close(
        b.relative_residual,
        b.residual / gross,
        1e-12,
        "relative residual",
    );
    // and summary.json says the same
    let j: serde_json::Value = serde_json::from_str(&s.to_json()).unwrap();
    assert_eq!(
        j["energy_budget"]["contact_heat"].as_f64().unwrap(),
        b.contact_heat
    );
    assert_eq!(j["energy_budget"]["residual"].as_f64().unwrap(), b.residual);
}

/// A sliding run records the tolerances it integrated with: the
/// continuous defaults 1e-8 and 1e-10 when none is set, a set one as set,
/// in summary.json's solver record and its resolved scenario; the run's
/// work is that of a run given both explicitly (and differs between the
/// tolerances, so the work tells them apart). An rk4 run records its fixed
/// step, and took duration/dt steps of it.
#[test]
fn a_sliding_run_records_the_tolerances_it_used() {
    let base = {
        let mut sc = Scenario::default();
        sc.run.duration = 0.3;
        sc
    };
    let mut works = Vec::new();
    for (rtol, atol, want) in [
        (None, None, (1e-8, 1e-10)),
        (Some(1e-6), None, (1e-6, 1e-10)),
        (None, Some(1e-8), (1e-8, 1e-8)),
    ] {
        let mut sc = base.clone();
        sc.solver.rtol = rtol;
        sc.solver.atol = atol;
        let (resolved, _, s) = recorded(sc.clone());
        assert_eq!(
            (s.solver.rtol, s.solver.atol),
            want,
            "set {rtol:?} {atol:?}"
        );
        assert_eq!(
            (s.scenario.solver.rtol, s.scenario.solver.atol),
            (Some(want.0), Some(want.1)),
            "the resolved scenario, set {rtol:?} {atol:?}"
        );
        assert_eq!(s.solver.dt, None);
        let mut both = base.clone();
        both.solver = SolverOptions::default().with_tolerances(want.0, want.1);
        let (_, _, sb) = recorded(both);
        assert_eq!(s.solver.stats, sb.solver.stats, "set {rtol:?} {atol:?}");
        assert_eq!(resolved.solver, s.scenario.solver);
        works.push(s.solver.stats);
    }
    assert_ne!(works[0], works[1]);
    assert_ne!(works[0], works[2]);
    let mut sc = base;
    sc.run.duration = 1e-4;
    sc.run.output_interval = 1e-5;
    sc.solver.method = Method::Rk4;
    sc.solver.dt = 1e-7;
    let (_, _, s) = recorded(sc);
    assert_eq!(s.solver.name, "rk4");
    assert_eq!(s.solver.dt, Some(1e-7));
    assert_eq!(s.solver.stats.steps, 1000);
}
