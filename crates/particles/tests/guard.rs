//! The opt-in guard ends a run with an error at the first step past its
//! bound: the cloth under forward Euler (energy 21.9 → 58.9 J and springs
//! stretched 44 % in the report) no longer runs to the end silently.

use particles::{Guard, ParticleError, Scene};

fn fe_cloth(guard: Guard) -> Scene {
    let path = format!("{}/scenes/cloth.json", env!("CARGO_MANIFEST_DIR"));
    let mut spec = Scene::load(path).unwrap().spec;
    spec.integrator = "forward_euler".into();
    spec.guard = guard;
    Scene::from_spec(spec).unwrap()
}

/// The first step at which `measure` exceeds `bound`, stepping without a
/// guard.
fn first_past(
    bound: f64,
    measure: impl Fn(&particles::Simulation<particles::ForceList>) -> f64,
) -> u64 {
    let mut sim = fe_cloth(Guard::default()).into_simulation().unwrap();
    for _ in 0..2000 {
        sim.step().unwrap();
        if measure(&sim) > bound {
            return sim.report().steps;
        }
    }
    panic!("never past {bound}");
}

#[test]
fn the_energy_guard_trips_at_the_first_step_the_budget_residual_passes_its_bound() {
    let bound = 0.2;
    let g = Guard {
        energy: Some(bound),
        stretch: None,
    };
    let scene = fe_cloth(g);
    assert_eq!(scene.spec.guard, g);
    let mut sim = scene.into_simulation().unwrap();
    let err = sim.run(2.0, 10, |_, _, _| {}).unwrap_err();
    let ParticleError::GuardTripped {
        what, value, step, ..
    } = err
    else {
        panic!("{err}")
    };
    assert_eq!(what, "energy");
    assert!(value > bound);
    // The ratio the guard uses: |residual| / (K₀ + |U₀| + S₀ + fed in).
    let scale0 = {
        let s = fe_cloth(Guard::default()).into_simulation().unwrap();
        let i = s.invariants();
        i.kinetic + i.potential.abs() + i.spring
    };
    let expect = first_past(bound, |s| {
        let i = s.invariants();
        i.residual.abs() / (scale0 + i.ledger.fed_in().max(0.0))
    });
    assert_eq!(step, expect);
    // The samples up to the failure are kept.
    let r = sim.report();
    assert_eq!(r.steps, step);
    assert!(r.samples.len() > 1);
}

#[test]
fn the_stretch_guard_trips_at_the_first_step_a_spring_is_stretched_past_it() {
    let bound = 0.3;
    let text = {
        let path = format!("{}/scenes/cloth.json", env!("CARGO_MANIFEST_DIR"));
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        v["integrator"] = "forward_euler".into();
        v["guard"] = serde_json::json!({ "stretch": bound });
        v.to_string()
    };
    let mut sim = Scene::from_json(&text).unwrap().into_simulation().unwrap();
    let err = sim.run(2.0, 10, |_, _, _| {}).unwrap_err();
    let ParticleError::GuardTripped { what, step, .. } = err else {
        panic!("{err}")
    };
    assert_eq!(what, "stretch");
    use particles::Force;
    let expect = first_past(bound, |s| s.system().forces.max_stretch(s.x()).unwrap());
    assert_eq!(step, expect);
}

#[test]
fn a_stable_run_passes_the_same_guard() {
    // The shipped cloth (lecture_newmark) does not blow up, but its budget
    // does not close exactly either: projecting the falling sheet onto the
    // sphere is an O(Δt) energy error the ledger does not book (measured
    // over 0.6 s: 14.5 %, 7.7 %, 4.0 %, 2.1 % of the energy scale at
    // Δt = 2, 1, 0.5, 0.25 ms). A guard at 20 % lets it run.
    let path = format!("{}/scenes/cloth.json", env!("CARGO_MANIFEST_DIR"));
    let mut spec = Scene::load(path).unwrap().spec;
    spec.guard = Guard {
        energy: Some(0.2),
        stretch: Some(0.3),
    };
    spec.t_end = 0.5;
    let mut sim = Scene::from_spec(spec).unwrap().into_simulation().unwrap();
    sim.run(0.5, 50, |_, _, _| {}).unwrap();
}
