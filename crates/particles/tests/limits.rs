//! The damping range of the scene loader is where the implicit velocity
//! solve still works: at the bound Δt k_d/m = 10⁶ the shipped cloth steps
//! with `lecture_newmark`, CG converging well inside its 10⁴ iterations
//! (measured while choosing the bound: 456 per step there, 15 at the
//! cloth's own 0.05, failure at 10¹⁰).

use particles::Scene;
use particles::validate::MAX_DAMPING_RATIO;

fn cloth_at(ratio: f64) -> Scene {
    let path = format!("{}/scenes/cloth.json", env!("CARGO_MANIFEST_DIR"));
    let mut spec = Scene::load(path).unwrap().spec;
    spec.cloths[0].kd = ratio * spec.cloths[0].mass / spec.dt;
    spec.t_end = 0.01;
    Scene::from_spec(spec).unwrap()
}

#[test]
fn at_the_damping_bound_cg_converges() {
    let mut sim = cloth_at(MAX_DAMPING_RATIO).into_simulation().unwrap();
    let r = sim.run(0.01, 5, |_, _, _| {}).unwrap();
    let per_step = r.stats.cg_iters as f64 / r.steps as f64;
    assert!(per_step < 2000.0, "{per_step} CG iterations per step");
    // It is a real cost: the conditioning grows with the ratio.
    let mut sim = cloth_at(0.05).into_simulation().unwrap();
    let r = sim.run(0.01, 5, |_, _, _| {}).unwrap();
    assert!((r.stats.cg_iters as f64 / r.steps as f64) < per_step / 5.0);
}
