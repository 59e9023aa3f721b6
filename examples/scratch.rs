use slushsim::model::*;
use slushsim::run::*;
use slushsim::solver::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let method = args.get(1).map(|s| s.as_str()).unwrap_or("rodas4");
    let dur: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(14.0);
    let rtol: f64 = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(1e-7);
    let dt: f64 = args.get(4).map(|s| s.parse().unwrap()).unwrap_or(2e-7);
    let opts = RunOptions { duration: dur, output_interval: 1e-3 };
    let m = Model::new(ModelParams::default(), 14.0).unwrap();
    let mut so = SolverOptions::default();
    so.method = match method { "rk4" => Method::Rk4, "dopri5" => Method::Dopri5, _ => Method::Rodas4 };
    so.rtol = rtol; so.dt = dt;
    let mut rec = Recorder::default();
    let r = run(&m, &opts, &so, &mut rec);
    match r {
        Err(e) => println!("ERR {e}"),
        Ok(r) => {
            println!("{:?} wall {:.4}", r.stats, r.solve_wall_s);
            println!("budget {:?}", r.budget);
            let p = rec.peak_index();
            println!("peak mu {} at t {}", rec.force_coefficient[p], rec.t[p]);
            println!("E {:?}", r.heat_per_layer);
            for &i in &[0usize, 500, 1000, 3000, 6000, 9000, 11000, 12000, 13000, 14000] {
                if i >= rec.len() { continue; }
                println!("t={:.3} mu={:.4} vb-vN={:.3e} v={:?} vb={:.4} VT={:.4} Q={:?}", rec.t[i], rec.force_coefficient[i], rec.v_b[i]-rec.v[8][i],
                  rec.v.iter().map(|v| (v[i]*1000.0).round()/1000.0).collect::<Vec<_>>(), rec.v_b[i], rec.tire_speed[i],
                  rec.heat_flow.iter().map(|v| (v[i]*1000.0).round()/1000.0).collect::<Vec<_>>());
            }
        }
    }
}
