//! Regression: the `paddle` scene started with the paddle overlapping two
//! balls.
//!
//! Story: the paddle (radius 0.15, oscillating about x = 0 with phase 0, so
//! at x = 0 at t = 0) sat 0.15 m from balls of radius 0.08 at x = ±0.15:
//! 0.08 m of overlap, resolved in the first step by a push nobody asked
//! for. Fix: the paddle starts at the left end of its swing and the balls
//! are placed clear of it; this test checks every shipped scene's initial
//! state for overlapping balls and particles inside colliders.

use particles::{Force, Scene};

#[test]
fn no_shipped_scene_starts_with_overlaps() {
    let dir = format!("{}/scenes", env!("CARGO_MANIFEST_DIR"));
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    names.sort();
    assert!(names.len() >= 8, "{names:?}");
    for path in names {
        let scene = Scene::load(&path).unwrap();
        let sim = scene.into_simulation().unwrap();
        let (p, x) = (sim.system().particles(), sim.x());
        let n = p.len();
        let alive = |i: usize| p.inv_mass_of(i) > 0.0 || p.kinematic().iter().any(|(k, _)| *k == i);
        for i in 0..n {
            if !alive(i) {
                continue;
            }
            for j in i + 1..n {
                if !alive(j) {
                    continue;
                }
                let rr = p.radius_of(i) + p.radius_of(j);
                if rr == 0.0 {
                    continue;
                }
                let d: f64 = (0..3)
                    .map(|k| (x[3 * i + k] - x[3 * j + k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                // Springs tie neighbours closer than their radii on purpose.
                let mut linked = false;
                sim.system()
                    .forces
                    .for_each_link(&mut |a, b| linked |= (a, b) == (i, j) || (a, b) == (j, i));
                assert!(
                    linked || d >= rr * (1.0 - 1e-12),
                    "{}: particles {i} and {j} overlap by {}",
                    path.display(),
                    rr - d
                );
            }
        }
        let inv = sim.invariants();
        assert!(
            inv.residual_penetration < 1e-12,
            "{}: starts {} m inside a collider",
            path.display(),
            inv.residual_penetration
        );
    }
}
