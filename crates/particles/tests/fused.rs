//! The fused symplectic Euler pass computes what the layered step computes
//! (forces into a buffer, a = M⁻¹F, the update, the collision hook), bit for
//! bit with gravity and still-air drag, in one pass over the arrays.

use ode::mechanical::SymplecticEuler;
use particles::{Scene, Simulation};

fn room(contacts: bool) -> Scene {
    let path = format!("{}/scenes/room.json", env!("CARGO_MANIFEST_DIR"));
    let mut spec = Scene::load(path).unwrap().spec;
    spec.lattices[0].counts = [8, 8, 4];
    if !contacts {
        spec.ball_contacts = None;
    }
    Scene::from_spec(spec).unwrap()
}

#[test]
fn fused_and_layered_symplectic_euler_agree_bit_for_bit() {
    for contacts in [false, true] {
        let fused_scene = room(contacts);
        let dt = fused_scene.spec.dt;
        let mut fused = fused_scene.into_simulation().unwrap();
        let layered_scene = room(contacts);
        let dof = 3 * layered_scene.system.particles().len();
        let mut layered = Simulation::with_stepper(
            layered_scene.system,
            Box::new(SymplecticEuler::new(dof)),
            dt,
        )
        .unwrap();
        let rf = fused.run(1.0, 100, |_, _, _| {}).unwrap();
        let rl = layered.run(1.0, 100, |_, _, _| {}).unwrap();
        assert_eq!((rf.driver, rl.driver), ("fused", "mechanical"));
        assert_eq!(fused.x(), layered.x(), "contacts {contacts}");
        assert_eq!(fused.v(), layered.v(), "contacts {contacts}");
        // The ledger too: contacts exactly, drag from the velocity moments
        // instead of a second pass (equal up to rounding).
        let (lf, ll) = (rf.energy.ledger, rl.energy.ledger);
        assert_eq!((lf.collisions, lf.friction), (ll.collisions, ll.friction));
        assert!(lf.collisions > 0.0 && lf.friction > 0.0);
        assert!((lf.drag - ll.drag).abs() < 1e-12 * ll.drag, "{lf:?} {ll:?}");
    }
}

#[test]
fn the_shipped_room_runs_fused_and_a_non_uniform_force_does_not() {
    let path = |n: &str| format!("{}/scenes/{n}.json", env!("CARGO_MANIFEST_DIR"));
    let mut sim = Scene::load(path("room"))
        .unwrap()
        .into_simulation()
        .unwrap();
    sim.step().unwrap();
    assert_eq!(sim.report().driver, "fused");
    // The paddle's kinematic particle does not stop fusing (it is put on
    // its path after the pass); springs do.
    let mut sim = Scene::load(path("paddle"))
        .unwrap()
        .into_simulation()
        .unwrap();
    sim.step().unwrap();
    assert_eq!(sim.report().driver, "fused");
    let mut spec = Scene::load(path("cloth")).unwrap().spec;
    spec.integrator = "symplectic_euler".into();
    let mut sim = Scene::from_spec(spec).unwrap().into_simulation().unwrap();
    sim.step().unwrap();
    assert_eq!(sim.report().driver, "mechanical");
}
