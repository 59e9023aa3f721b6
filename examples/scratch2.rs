use slushsim::model::*;
use slushsim::run::*;
use slushsim::solver::*;
fn go(rtol: f64, atol: f64, out: f64) -> (Recorder, RunResult) {
    let opts = RunOptions { duration: 14.0, output_interval: out };
    let m = Model::new(ModelParams::default(), 14.0).unwrap();
    let mut so = SolverOptions::default();
    so.rtol = rtol; so.atol = atol; so.max_step = std::env::var("HMAX").map(|s| s.parse().unwrap()).unwrap_or(0.01);
    let mut rec = Recorder::default();
    let r = run(&m, &opts, &so, &mut rec).unwrap();
    (rec, r)
}
fn main() {
    let (rf, rr) = go(1e-12, 1e-14, 1e-3);
    println!("ref {:?}", rr.stats);
    for (rtol, atol) in [(1e-5,1e-9),(1e-6, 1e-9), (1e-7, 1e-9), (1e-7,1e-8), (1e-8, 1e-10)] {
        let (r, res) = go(rtol, atol, 1e-3);
        let mut worst: f64 = 0.0;
        for i in 0..9 { for k in 0..r.len() { worst = worst.max(((r.v[i][k]-rf.v[i][k])/rf.v[i][k]).abs()); } }
        let mut wb: f64 = 0.0; for k in 0..r.len() { wb = wb.max(((r.v_b[k]-rf.v_b[k])/rf.v_b[k]).abs()); }
        let (_, r2) = go(rtol, atol, 1.0);
        println!("rtol {rtol:e} atol {atol:e}: max rel err v {worst:.2e} vb {wb:.2e} steps {} rhs {} wall {:.4} (no-sample wall {:.4}) relres {:.2e}", res.stats.steps, res.stats.rhs_evals, res.solve_wall_s, r2.solve_wall_s, res.budget.relative_residual);
    }
}
