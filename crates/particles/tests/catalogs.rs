//! A scene runs whatever the catalogs it is given hold: a scheme registered
//! under a new id in a `MechCatalog` (or a first-order method in a
//! `Catalog`) steps a particle system exactly as the built-in it copies,
//! and an id in neither catalog is an error naming the catalogs' ids.

use ode::Catalog;
use ode::mechanical::MechCatalog;
use particles::{Gravity, ParticleError, ParticleSystem, Particles, Simulation, Spring, Springs};

fn pair() -> ParticleSystem<(Gravity, Springs)> {
    let mut p = Particles::new();
    let a = p.push_dynamic(1.0, [0.0, 0.0, 0.0], [0.3, 0.0, 0.0]);
    let b = p.push_dynamic(2.0, [1.2, 0.1, 0.0], [0.0, -0.2, 0.0]);
    let springs = Springs(vec![Spring {
        a,
        b,
        k: 40.0,
        kd: 0.5,
        rest: 1.0,
    }]);
    ParticleSystem::new(p, (Gravity::new([0.0, -9.81, 0.0]), springs))
}

fn trajectory(mut sim: Simulation<(Gravity, Springs)>, steps: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for _ in 0..steps {
        sim.step().unwrap();
        out.extend_from_slice(sim.x());
    }
    out
}

#[test]
fn a_registered_scheme_runs_a_scene_like_the_builtin_it_copies() {
    let mut mech = MechCatalog::standard();
    let mut mine = mech.get("generalized_alpha").unwrap().clone();
    mine.id = "my_alpha";
    mech.register(mine);
    let mut first = Catalog::standard();
    first
        .register_tableau(
            ode::Tableau::new(
                "my_rk4",
                4,
                vec![
                    vec![0.0; 4],
                    vec![0.5, 0.0, 0.0, 0.0],
                    vec![0.0, 0.5, 0.0, 0.0],
                    vec![0.0, 0.0, 1.0, 0.0],
                ],
                vec![1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
                vec![0.0, 0.5, 0.5, 1.0],
            )
            .unwrap(),
        )
        .unwrap();
    let dt = 1e-3;
    for (mine, builtin) in [("my_alpha", "generalized_alpha"), ("my_rk4", "rk4")] {
        let a = Simulation::with_catalogs(pair(), mine, dt, &first, &mech).unwrap();
        let b = Simulation::new(pair(), builtin, dt).unwrap();
        let (ta, tb) = (trajectory(a, 200), trajectory(b, 200));
        assert!(ta.iter().all(|v| v.is_finite()));
        assert_eq!(ta, tb, "{mine} vs {builtin}");
    }
}

#[test]
fn an_id_in_neither_catalog_is_an_error_naming_theirs() {
    let mech = MechCatalog::empty();
    let first = Catalog::empty();
    match Simulation::with_catalogs(pair(), "rk4", 1e-3, &first, &mech) {
        Err(ParticleError::UnknownIntegrator { id, known }) => {
            assert_eq!((id.as_str(), known.as_str()), ("rk4", ""));
        }
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("an empty catalog ran rk4"),
    }
}
