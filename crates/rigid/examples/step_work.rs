//! Work per step on the scenes of `benches/rigid.rs` (the stack of check 5
//! over 10 s, `tumbling_boxes` without drag), odelab's side only, for
//! counting instructions while tuning (`valgrind --tool=callgrind
//! target/release/examples/step_work stack`):
//! `cargo run --release -p rigid --example step_work -- [stack|tumbling_boxes] [repeats]`.
//! Prints contacts, impacts and Gauss–Seidel sweeps per step, the largest
//! displacement of a body, the largest E/E₀ and the kinetic energy left.

use rigid::scene::Scene;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(String::as_str).unwrap_or("stack");
    let repeats: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut spec = Scene::load(rigid::study::scene_path(name)).unwrap().spec;
    if name == "stack" {
        spec.bodies.truncate(5);
        spec.t_end = 10.0;
    }
    spec.forces.drag = None;

    let scene = Scene::from_spec(spec).unwrap();
    let steps = (scene.spec.t_end / scene.spec.dt).round() as usize;
    let (mut contacts, mut sweeps, mut impacts, mut max_sweeps) = (0, 0, 0, 0);
    let mut drift: f64 = 0.0;
    let mut emax: f64 = f64::MIN;
    let mut e0 = 0.0;
    let mut ke = 0.0;
    for _ in 0..repeats {
        let mut sim = scene.simulation().unwrap();
        e0 = sim.invariants().total;
        for _ in 0..steps {
            sim.step().unwrap();
            let inv = sim.invariants();
            emax = emax.max(inv.total);
            ke = inv.kinetic;
            for i in 0..scene.system.bodies.len() {
                let d = rigid::math::sub(
                    rigid::body::v3(sim.state(), i, rigid::body::X),
                    rigid::body::v3(&scene.y0, i, rigid::body::X),
                );
                drift = drift.max(rigid::math::norm(d));
            }
            let s = sim.contact_stats();
            contacts += s.contacts;
            sweeps += s.sweeps;
            impacts += s.impacts;
            max_sweeps = max_sweeps.max(s.sweeps);
        }
    }
    let n = (steps * repeats) as f64;
    println!(
        "{name}: {steps} steps x {repeats}; per step {:.2} contacts, {:.2} sweeps (max {max_sweeps}), {:.3} impacts",
        contacts as f64 / n,
        sweeps as f64 / n,
        impacts as f64 / n
    );
    println!(
        "  max displacement {drift:.4e} m, max E/E0 {:.8}, kinetic energy left {ke:.4e} J",
        emax / e0
    );
}
