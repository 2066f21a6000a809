//! Kinematic degrees of freedom (inverse mass 0, slide "Particle Motion":
//! infinite mass) follow their prescribed path exactly under every scheme,
//! and the velocity hooks run where the lecture's scheme says (slide "A
//! Newmark Method...": steps 2 and 5).

mod newmark_support;

use std::cell::RefCell;

use ode::mechanical::{MechanicalSystem, Newmark, VelocityHook, catalog};

/// A wall (dof 0) driven along x₀ = 0.3 sin 2t, joined by a spring and a
/// damper to dof 1, which is joined to dof 2 the same way. The force on the
/// wall is non-zero: the integrator must ignore it.
struct Driven {
    inv_mass: [f64; 3],
    hooks: RefCell<Vec<(VelocityHook, f64)>>,
}

impl Driven {
    fn new() -> Self {
        Driven {
            inv_mass: [0.0, 1.0, 0.5],
            hooks: RefCell::new(Vec::new()),
        }
    }
    fn path(t: f64) -> (f64, f64) {
        (0.3 * (2.0 * t).sin(), 0.6 * (2.0 * t).cos())
    }
}

impl MechanicalSystem for Driven {
    fn dof(&self) -> usize {
        3
    }
    fn inv_mass(&self) -> &[f64] {
        &self.inv_mass
    }
    fn force(&self, _t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        let s01 = -4.0 * (x[0] - x[1]) - 0.3 * (v[0] - v[1]);
        let s12 = -3.0 * (x[1] - x[2]) - 0.2 * (v[1] - v[2]);
        f[0] = s01;
        f[1] = -s01 + s12;
        f[2] = -s12;
    }
    fn linear_in_v(&self) -> bool {
        true
    }
    fn prescribe(&self, t: f64, x: &mut [f64], v: &mut [f64]) {
        (x[0], v[0]) = Driven::path(t);
    }
    fn modify_velocity(&self, hook: VelocityHook, t: f64, _x: &mut [f64], _v: &mut [f64]) {
        self.hooks.borrow_mut().push((hook, t));
    }
}

fn all_schemes() -> Vec<(String, ode::mechanical::DynMechStepper)> {
    let mut v: Vec<_> = catalog()
        .into_iter()
        .map(|e| (e.id.to_string(), (e.build)(3).unwrap()))
        .collect();
    v.push((
        "newmark(½, 1)".into(),
        Box::new(Newmark::new(0.5, 1.0, 3).unwrap()),
    ));
    v
}

#[test]
fn prescribed_paths_are_followed_exactly() {
    let sys = Driven::new();
    for (id, mut s) in all_schemes() {
        let dt = 0.01;
        let (x0, v0) = Driven::path(0.0);
        let (mut x, mut v) = ([x0, 0.1, -0.2], [v0, 0.0, 0.3]);
        for k in 0..300 {
            let t = k as f64 * dt;
            s.step(&sys as &dyn MechanicalSystem, t, dt, &mut x, &mut v)
                .unwrap();
            let (xp, vp) = Driven::path(t + dt);
            assert_eq!((x[0], v[0]), (xp, vp), "{id} at step {k}");
        }
        // The free degrees of freedom did move (the wall drives them).
        assert!(x[1] != 0.1 && x[2] != -0.2, "{id}");
    }
}

/// Without `prescribe`, a kinematic degree of freedom has zero acceleration:
/// at rest it stays put bit for bit; moving, it moves uniformly.
#[test]
fn default_prescription_is_uniform_motion() {
    struct Free([f64; 2]);
    impl MechanicalSystem for Free {
        fn dof(&self) -> usize {
            2
        }
        fn inv_mass(&self) -> &[f64] {
            &self.0
        }
        fn force(&self, _t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
            // A huge force on the kinematic dof: it must not move it.
            f[0] = 1e300 * (1.0 + x[0]);
            f[1] = -(x[1] - x[0]) - 0.1 * v[1];
        }
    }
    let sys = Free([0.0, 1.0]);
    for e in catalog() {
        let mut s = (e.build)(2).unwrap();
        let (mut x, mut v) = ([2.0, 0.0], [0.0, 0.0]);
        for k in 0..100 {
            s.step(
                &sys as &dyn MechanicalSystem,
                k as f64 * 0.05,
                0.05,
                &mut x,
                &mut v,
            )
            .unwrap();
        }
        assert_eq!((x[0], v[0]), (2.0, 0.0), "{}", e.id);
        let (mut x, mut v) = ([2.0, 0.0], [0.5, 0.0]);
        for k in 0..100 {
            s.step(
                &sys as &dyn MechanicalSystem,
                k as f64 * 0.05,
                0.05,
                &mut x,
                &mut v,
            )
            .unwrap();
        }
        assert_eq!(v[0], 0.5, "{}", e.id);
        assert!((x[0] - 4.5).abs() < 1e-12, "{}: x = {}", e.id, x[0]);
    }
}

#[test]
fn hooks_run_at_the_lectures_steps() {
    for (id, mut s) in all_schemes() {
        let sys = Driven::new();
        let (mut x, mut v) = ([0.0, 0.1, -0.2], [0.6, 0.0, 0.3]);
        for k in 0..3 {
            let t = k as f64 * 0.1;
            s.step(&sys as &dyn MechanicalSystem, t, 0.1, &mut x, &mut v)
                .unwrap();
        }
        let calls = sys.hooks.borrow().clone();
        let expect: Vec<(VelocityHook, f64)> = if id == "lecture_newmark" {
            (0..3)
                .flat_map(|k| {
                    let t = k as f64 * 0.1;
                    [
                        (VelocityHook::HalfStep, t + 0.05),
                        (VelocityHook::EndOfStep, t + 0.1),
                    ]
                })
                .collect()
        } else {
            (0..3)
                .map(|k| (VelocityHook::EndOfStep, k as f64 * 0.1 + 0.1))
                .collect()
        };
        assert_eq!(calls.len(), expect.len(), "{id}: {calls:?}");
        for (c, e) in calls.iter().zip(&expect) {
            assert!(c.0 == e.0 && (c.1 - e.1).abs() < 1e-15, "{id}: {calls:?}");
        }
    }
}

/// A collision hook that reflects v changes the state the kept aₙ belongs
/// to; with drag (F depends on v) Newmark must then recompute aₙ, so a
/// continued run equals one reset before every step up to the Newton
/// tolerance (a kept aₙ is Newton's, a recomputed one is M⁻¹F exactly). A
/// stale aₙ after a bounce would be off by the drag reversal, 2·0.3v² ≈ 1.
#[test]
fn a_hook_that_changes_v_invalidates_the_kept_acceleration() {
    struct Ball([f64; 1]);
    impl MechanicalSystem for Ball {
        fn dof(&self) -> usize {
            1
        }
        fn inv_mass(&self) -> &[f64] {
            &self.0
        }
        fn force(&self, _t: f64, _x: &[f64], v: &[f64], f: &mut [f64]) {
            f[0] = -9.81 - 0.3 * v[0] * v[0].abs();
        }
        fn modify_velocity(&self, _h: VelocityHook, _t: f64, x: &mut [f64], v: &mut [f64]) {
            if x[0] < 0.0 && v[0] < 0.0 {
                v[0] *= -0.8;
            }
        }
    }
    let ball = Ball([1.0]);
    for e in catalog().into_iter().filter(|e| e.beta.is_some()) {
        let mut a = (e.build)(1).unwrap();
        let mut b = (e.build)(1).unwrap();
        let (mut xa, mut va) = ([1.0], [0.0]);
        let (mut xb, mut vb) = ([1.0], [0.0]);
        let mut bounces = 0;
        for k in 0..400 {
            let t = k as f64 * 0.01;
            let before = va[0];
            a.step(&ball as &dyn MechanicalSystem, t, 0.01, &mut xa, &mut va)
                .unwrap();
            b.reset();
            b.step(&ball as &dyn MechanicalSystem, t, 0.01, &mut xb, &mut vb)
                .unwrap();
            let d = (xa[0] - xb[0]).abs() + (va[0] - vb[0]).abs();
            assert!(d < 1e-9, "{} at step {k}: runs differ by {d}", e.id);
            if before < 0.0 && va[0] > 0.0 {
                bounces += 1;
            }
        }
        assert!(bounces >= 2, "{}: {bounces} bounces", e.id);
    }
}
