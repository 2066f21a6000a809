//! Regression: static friction below kinetic friction was accepted.
//!
//! Story: `static_friction: 0.1, kinetic_friction: 0.5` loaded without a
//! word; with the lecture's rule (static first, kinetic if that did not
//! clamp) a slow particle then slid past the static test only to be stopped
//! by the larger kinetic one, the reverse of what the coefficients mean.
//!
//! Fix: μ_s ≥ μ_k is required (the error names the field), and an absent
//! μ_s means μ_s = μ_k (documented in SCENES.md), for colliders and for
//! ball contacts; `Material::validate` applies the same rule to materials
//! built in code.

use particles::{Material, ParticleError, Scene};

fn with(
    collider: serde_json::Value,
    balls: Option<serde_json::Value>,
) -> Result<Scene, ParticleError> {
    let mut v = serde_json::json!({
        "name": "f", "integrator": "rk4", "dt": 0.01, "t_end": 0.1,
        "particles": [ { "position": [0, 1, 0], "mass": 1.0, "radius": 0.1 } ],
        "colliders": [ collider ]
    });
    if let Some(b) = balls {
        v["ball_contacts"] = b;
    }
    Scene::from_json(&v.to_string())
}

fn plane(extra: serde_json::Value) -> serde_json::Value {
    let mut c = serde_json::json!({
        "shape": { "plane": { "point": [0, 0, 0], "normal": [0, 1, 0] } }, "restitution": 0.5 });
    for (k, x) in extra.as_object().unwrap() {
        c[k] = x.clone();
    }
    c
}

#[test]
fn static_friction_below_kinetic_is_rejected_and_absent_static_means_kinetic() {
    match with(
        plane(serde_json::json!({ "static_friction": 0.1, "kinetic_friction": 0.5 })),
        None,
    ) {
        Err(ParticleError::OutOfRange { field, allowed, .. }) => {
            assert_eq!(field, "colliders[0].static_friction");
            assert!(allowed.contains(">= kinetic_friction"), "{allowed}");
        }
        other => panic!("{other:?}"),
    }
    let s = with(plane(serde_json::json!({ "kinetic_friction": 0.4 })), None).unwrap();
    let m = s.system.colliders()[0].material;
    assert_eq!((m.static_friction, m.kinetic_friction), (0.4, 0.4));
    let r = with(
        plane(serde_json::json!({})),
        Some(
            serde_json::json!({ "restitution": 0.5, "static_friction": 0.2, "kinetic_friction": 0.3 }),
        ),
    );
    match r {
        Err(ParticleError::OutOfRange { field, .. }) => {
            assert_eq!(field, "ball_contacts.static_friction")
        }
        other => panic!("{other:?}"),
    }
    let m = Material {
        restitution: 0.5,
        static_friction: 0.2,
        kinetic_friction: 0.3,
    };
    assert!(m.validate("").is_err());
}
