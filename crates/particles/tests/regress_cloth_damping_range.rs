//! Regression: absurd damping made the implicit solver grind.
//!
//! Story: a cloth with k_d = 1.8·10¹⁹ kg/s was accepted, and every
//! `lecture_newmark` step then ran CG for its 10 000 iterations before
//! failing: Δt k_d/m = 1.8·10¹⁸ makes the velocity solve's matrix
//! M − (Δt/2)∂F/∂v hopelessly ill-conditioned. No range was checked beyond
//! k_d ≥ 0.
//!
//! Fix: the loader checks dampers and springs against dimensionless ranges
//! (Δt k_d/m ≤ 10⁶, Δt² k/m ≤ 10⁴, m the lighter end's mass, for cloths,
//! springs and drag) and names the field and the range; `tests/limits.rs`
//! measures where the solver really stops converging.

use particles::{ParticleError, Scene};

fn cloth(kd: f64, k: f64) -> String {
    serde_json::json!({
        "name": "c", "integrator": "lecture_newmark", "dt": 0.001, "t_end": 0.01,
        "cloths": [{ "origin": [0, 1, 0], "u": [0.1, 0, 0], "w": [0, 0, 0.1], "nu": 4, "nw": 4,
                     "mass": 0.01, "k": k, "kd": kd }]
    })
    .to_string()
}

fn out_of_range(text: &str) -> (String, &'static str) {
    match Scene::from_json(text) {
        Err(ParticleError::OutOfRange { field, allowed, .. }) => (field, allowed),
        other => panic!("{other:?}"),
    }
}

#[test]
fn damping_and_stiffness_beyond_their_ranges_are_rejected_by_name() {
    let (f, a) = out_of_range(&cloth(1.8e19, 500.0));
    assert_eq!(f, "cloths[0].kd");
    assert!(a.contains("dt kd/m <= 1e6"), "{a}");
    // Δt k_d/m = 10⁶ (k_d = 10⁷ kg/s here) is allowed, just above is not.
    assert!(Scene::from_json(&cloth(1e7, 500.0)).is_ok());
    assert_eq!(out_of_range(&cloth(1.01e7, 500.0)).0, "cloths[0].kd");
    // Δt² k/m ≤ 10⁴: k ≤ 10⁸ N/m here.
    assert!(Scene::from_json(&cloth(0.5, 1e8)).is_ok());
    let (f, a) = out_of_range(&cloth(0.5, 1.01e8));
    assert_eq!(f, "cloths[0].k");
    assert!(a.contains("dt^2 k/m <= 1e4"), "{a}");
    // The same ranges for free springs (the lighter end) and drag.
    let springs = serde_json::json!({
        "name": "s", "integrator": "rk4", "dt": 0.01, "t_end": 0.1,
        "particles": [ { "position": [0, 0, 0], "mass": 1.0 }, { "position": [1, 0, 0], "mass": 0.001 } ],
        "forces": { "springs": [ { "a": 0, "b": 1, "k": 1.0, "kd": 1e6, "rest": 1.0 } ] }
    });
    assert_eq!(out_of_range(&springs.to_string()).0, "forces.springs[0].kd");
    let mut drag = springs.clone();
    drag["forces"] = serde_json::json!({ "drag": { "k": 1e6 } });
    assert_eq!(out_of_range(&drag.to_string()).0, "forces.drag.k");
}
