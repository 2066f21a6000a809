//! The SSP averaging forms (slides "2nd Order (Accurate) Runge Kutta" and
//! "3rd Order (Accurate) Runge Kutta") and what they buy.
//!
//! The lecture writes RK2 as two forward-Euler steps averaged with the start,
//! yⁿ⁺¹ = ½yⁿ + ½y⁽²⁾, and RK3 as y^(n+½) = ¾yⁿ + ¼y⁽²⁾ followed by a third
//! Euler step and yⁿ⁺¹ = ⅓yⁿ + ⅔y^(n+3/2) — the Shu–Osher forms. Each stage
//! is a convex combination of forward-Euler steps of size Δt, so whatever
//! forward Euler keeps (a total variation that does not grow, values that
//! stay in [0, 1]) the method keeps for Δt ≤ C·Δt_FE, with the SSP
//! coefficient C = 1 for both. "If the solution is well behaved for each
//! F.E. step, then since linear interpolation is well behaved, the result is
//! well behaved."
//!
//! The study (1) steps the lecture's averaging forms written out here and the
//! catalog's `ssp_rk2`/`ssp_rk3` side by side (they must agree to rounding);
//! (2) computes every compared method's SSP coefficient from its Butcher
//! tableau as the radius of absolute monotonicity (Kraaijevanger 1991): the
//! largest r with (I + rK) invertible, K(I + rK)⁻¹ ≥ 0 and (I + rK)⁻¹𝟙 ≥ 0
//! elementwise, K = [[A, 0], [bᵀ, 0]]; (3) evolves a square wave under
//! inviscid Burgers u_t + (u²/2)_x = 0 (a rarefaction and a shock) with a
//! MUSCL minmod upwind discretisation — TVD under forward Euler for
//! ν = Δt·max u/h ≤ ½ — at ν = ½ with each method, counting the growth of
//! the total variation, overshoots above 1, negative values and new extrema
//! (Gottlieb & Shu's own test). The non-SSP comparators of the same order are Gottlieb &
//! Shu's second-order example (Math. Comp. 67, 1998: u⁽¹⁾ = uⁿ − 20ΔtL(uⁿ),
//! uⁿ⁺¹ = uⁿ + (41/40)ΔtL(uⁿ) − (1/40)ΔtL(u⁽¹⁾)), Kutta's third-order method
//! and classical RK4.

use serde::{Deserialize, Serialize};

use crate::StudyError;
use ode::tableau::known;
use ode::{Catalog, DynStepper, ExplicitRk, OdeSystem, Tableau};

/// Grid cells of the advection test.
pub const CELLS: usize = 100;
/// CFL number ν = Δt·max u/h (max u = 1).
pub const CFL: f64 = 0.5;
/// Evolved time (before the fan reaches the shock at t = 0.6).
pub const T_END: f64 = 0.5;

/// Inviscid Burgers u_t + (u²/2)_x = 0 on [0, 1) periodic for u ≥ 0:
/// upwind fluxes F_(i+½) = ½u_L² of the minmod-limited left state
/// u_L = uᵢ + ½ minmod(uᵢ₊₁ − uᵢ, uᵢ − uᵢ₋₁) (MUSCL), TVD under forward
/// Euler for Δt·max u/h ≤ ½.
#[derive(Debug, Clone, Copy)]
pub struct BurgersMuscl {
    /// Number of cells.
    pub n: usize,
}

fn minmod(a: f64, b: f64) -> f64 {
    if a * b <= 0.0 {
        0.0
    } else if a.abs() < b.abs() {
        a
    } else {
        b
    }
}

impl OdeSystem for BurgersMuscl {
    fn dim(&self) -> usize {
        self.n
    }
    fn rhs(&self, _t: f64, u: &[f64], d: &mut [f64]) {
        let n = self.n;
        let h = 1.0 / n as f64;
        let flux = |i: usize| {
            let (l, c, r) = (u[(i + n - 1) % n], u[i], u[(i + 1) % n]);
            let ul = c + 0.5 * minmod(r - c, c - l);
            0.5 * ul * ul
        };
        for (i, di) in d.iter_mut().enumerate() {
            *di = -(flux(i) - flux((i + n - 1) % n)) / h;
        }
    }
}

/// Square wave: 1 on [0.2, 0.5), 0 elsewhere (cell centres).
pub fn square_wave(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let x = (i as f64 + 0.5) / n as f64;
            if (0.2..0.5).contains(&x) { 1.0 } else { 0.0 }
        })
        .collect()
}

fn total_variation(u: &[f64]) -> f64 {
    let n = u.len();
    (0..n).map(|i| (u[(i + 1) % n] - u[i]).abs()).sum()
}

/// Local extrema beyond the square wave's one maximum and one minimum: the
/// sign changes of the successive differences (those above 10⁻¹³, taken
/// cyclically) minus the initial two.
fn new_extrema(u: &[f64]) -> usize {
    let n = u.len();
    let d: Vec<f64> = (0..n)
        .map(|i| u[(i + 1) % n] - u[i])
        .filter(|d| d.abs() > 1e-13)
        .collect();
    let m = d.len();
    let changes = (0..m).filter(|&i| d[i] * d[(i + 1) % m] < 0.0).count();
    changes.saturating_sub(2)
}

/// Radius of absolute monotonicity of an explicit tableau (the SSP
/// coefficient), by bisection on r ∈ [0, 10] to 10⁻¹⁰.
pub fn ssp_coefficient(t: &Tableau) -> f64 {
    let s = t.stages();
    let m = s + 1;
    let mut k = nalgebra::DMatrix::<f64>::zeros(m, m);
    for i in 0..s {
        for j in 0..s {
            k[(i, j)] = t.a(i, j);
        }
        k[(s, i)] = t.b()[i];
    }
    let ok = |r: f64| {
        let ir = nalgebra::DMatrix::<f64>::identity(m, m) + &k * r;
        let Some(inv) = ir.try_inverse() else {
            return false;
        };
        let p = &k * &inv;
        let e = &inv * nalgebra::DVector::<f64>::from_element(m, 1.0);
        p.iter().all(|v| *v >= -1e-14) && e.iter().all(|v| *v >= -1e-14)
    };
    if !ok(1e-9) {
        return 0.0;
    }
    let (mut lo, mut hi) = (1e-9, 10.0);
    if ok(hi) {
        return hi;
    }
    while hi - lo > 1e-10 {
        let mid = 0.5 * (lo + hi);
        if ok(mid) { lo = mid } else { hi = mid }
    }
    lo
}

/// Gottlieb & Shu's non-TVD second-order method (1998, eq. (2.9)).
pub fn gottlieb_shu_rk2() -> Result<Tableau, ode::OdeError> {
    Tableau::new(
        "gottlieb_shu_rk2",
        2,
        vec![vec![0.0, 0.0], vec![-20.0, 0.0]],
        vec![41.0 / 40.0, -1.0 / 40.0],
        vec![0.0, -20.0],
    )
}

/// Kutta's third-order method (Hairer–Nørsett–Wanner I, Table II.1.1):
/// a₃₁ = −1 makes it not SSP.
pub fn kutta3() -> Result<Tableau, ode::OdeError> {
    Tableau::new(
        "kutta3",
        3,
        vec![
            vec![0.0, 0.0, 0.0],
            vec![0.5, 0.0, 0.0],
            vec![-1.0, 2.0, 0.0],
        ],
        vec![1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
        vec![0.0, 0.5, 1.0],
    )
}

/// One method's advection run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SspRun {
    /// Method id.
    pub method: String,
    /// Order.
    pub order: u32,
    /// `catalog` or `comparator` (a tableau built here).
    pub origin: String,
    /// SSP coefficient from the tableau.
    pub ssp_coefficient: f64,
    /// Largest TV(uⁿ) − TV(u⁰) over the steps (0 for a TVD run).
    pub tv_increase: f64,
    /// max uⁿ − 1 over the run (> 0: overshoot).
    pub overshoot: f64,
    /// −min uⁿ over the run (> 0: negative values, lost positivity).
    pub undershoot: f64,
    /// Cells with a negative value at the end.
    pub negative_cells: usize,
    /// New local extrema at the end.
    pub new_extrema: usize,
    /// The final profile (cell centre, u); empty in `lecture.json`, plotted
    /// in `lecture/ssp.json`.
    pub profile: Vec<(f64, f64)>,
}

/// The lecture's averaging form written out against the catalog's tableau.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FormCheck {
    /// Catalog id.
    pub method: String,
    /// The form, in the lecture's notation.
    pub form: String,
    /// max |catalog step − averaging form| over 50 steps of the advection test.
    pub max_difference: f64,
}

/// The whole SSP demonstration.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SspDemo {
    /// Cells, CFL, time.
    pub cells: usize,
    /// ν = Δt/h.
    pub cfl: f64,
    /// Advected time.
    pub t_end: f64,
    /// Averaging forms against the catalog.
    pub forms: Vec<FormCheck>,
    /// One run per method.
    pub runs: Vec<SspRun>,
    /// The exact solution at t_end (empty in `lecture.json`, plotted in
    /// `lecture/ssp.json`).
    pub exact: Vec<(f64, f64)>,
}

/// The lecture's RK2: two Euler steps, averaged with the start.
fn lecture_rk2(sys: &BurgersMuscl, dt: f64, u: &mut [f64]) {
    let n = u.len();
    let (mut f, mut y1, mut y2) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    sys.rhs(0.0, u, &mut f);
    for i in 0..n {
        y1[i] = u[i] + dt * f[i];
    }
    sys.rhs(0.0, &y1, &mut f);
    for i in 0..n {
        y2[i] = y1[i] + dt * f[i];
        u[i] = 0.5 * u[i] + 0.5 * y2[i];
    }
}

/// The lecture's RK3: two Euler steps, ¾/¼ average, a third Euler step,
/// ⅓/⅔ average.
fn lecture_rk3(sys: &BurgersMuscl, dt: f64, u: &mut [f64]) {
    let n = u.len();
    let (mut f, mut y, mut yh) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    sys.rhs(0.0, u, &mut f);
    for i in 0..n {
        y[i] = u[i] + dt * f[i];
    }
    sys.rhs(0.0, &y, &mut f);
    for i in 0..n {
        yh[i] = 0.75 * u[i] + 0.25 * (y[i] + dt * f[i]);
    }
    sys.rhs(0.0, &yh, &mut f);
    for i in 0..n {
        u[i] = u[i] / 3.0 + 2.0 / 3.0 * (yh[i] + dt * f[i]);
    }
}

fn advect(
    mut st: DynStepper,
    sys: &BurgersMuscl,
    dt: f64,
    steps: usize,
) -> Result<(Vec<f64>, f64, f64, f64), StudyError> {
    let mut u = square_wave(sys.n);
    let tv0 = total_variation(&u);
    let (mut tv, mut over, mut under) = (0.0f64, 0.0f64, 0.0f64);
    st.reset();
    for k in 0..steps {
        st.step(sys, k as f64 * dt, dt, &mut u)?;
        tv = tv.max(total_variation(&u) - tv0);
        over = over.max(u.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v)) - 1.0);
        under = under.max(-u.iter().fold(f64::INFINITY, |m, v| m.min(*v)));
    }
    Ok((u, tv, over, under))
}

/// Run the demonstration with the catalog's forward Euler and SSP methods
/// (those present) and the comparators.
pub fn demo(cat: &Catalog) -> Result<SspDemo, StudyError> {
    let sys = BurgersMuscl { n: CELLS };
    let h = 1.0 / CELLS as f64;
    let dt = CFL * h;
    let steps = (T_END / dt).round() as usize;
    let mut forms = Vec::new();
    type Form = fn(&BurgersMuscl, f64, &mut [f64]);
    let lectures: [(&str, &str, Form); 2] = [
        (
            "ssp_rk2",
            "yⁿ⁺¹ = ½yⁿ + ½y⁽²⁾, y⁽²⁾ two Euler steps",
            lecture_rk2,
        ),
        (
            "ssp_rk3",
            "y^(n+½) = ¾yⁿ + ¼y⁽²⁾, yⁿ⁺¹ = ⅓yⁿ + ⅔y^(n+3/2)",
            lecture_rk3,
        ),
    ];
    for (id, form, f) in lectures {
        if !cat.ids().any(|i| i == id) {
            continue;
        }
        let mut st = cat.build(id, CELLS)?;
        let (mut a, mut b) = (square_wave(CELLS), square_wave(CELLS));
        let mut diff = 0.0f64;
        for k in 0..50 {
            st.step(&sys, k as f64 * dt, dt, &mut a)?;
            f(&sys, dt, &mut b);
            diff = diff.max(
                a.iter()
                    .zip(&b)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max),
            );
        }
        forms.push(FormCheck {
            method: id.into(),
            form: form.into(),
            max_difference: diff,
        });
    }
    let mut methods: Vec<(String, String, Tableau)> = Vec::new();
    for (id, t) in [
        ("forward_euler", known::forward_euler()),
        ("ssp_rk2", known::ssp_rk2()),
        ("ssp_rk3", known::ssp_rk3()),
        ("rk4", known::rk4()),
    ] {
        if cat.ids().any(|i| i == id) {
            methods.push((id.into(), "catalog".into(), t));
        }
    }
    methods.push((
        "gottlieb_shu_rk2".into(),
        "comparator".into(),
        gottlieb_shu_rk2()?,
    ));
    methods.push(("kutta3".into(), "comparator".into(), kutta3()?));
    let mut runs = Vec::new();
    for (id, origin, t) in methods {
        let st: DynStepper = if origin == "catalog" {
            cat.build(&id, CELLS)?
        } else {
            Box::new(ExplicitRk::new(t.clone(), CELLS)?)
        };
        let (u, tv, over, under) = advect(st, &sys, dt, steps)?;
        // A run that overflowed reports the largest finite value.
        let fin = |v: f64| if v.is_finite() { v } else { f64::MAX };
        let (tv, over, under) = (fin(tv), fin(over), fin(under));
        runs.push(SspRun {
            method: id,
            order: t.order(),
            origin,
            ssp_coefficient: ssp_coefficient(&t),
            tv_increase: tv.max(0.0),
            overshoot: over.max(0.0),
            undershoot: under.max(0.0),
            negative_cells: u.iter().filter(|v| **v < -1e-12).count(),
            new_extrema: new_extrema(&u),
            profile: u
                .iter()
                .enumerate()
                .map(|(i, v)| ((i as f64 + 0.5) * h, *v))
                .collect(),
        });
    }
    // Exact: a rarefaction fan from x = 0.2 (u = (x − 0.2)/t) up to the
    // head at 0.2 + t, then u = 1 up to the shock at 0.5 + t/2 (valid for
    // t ≤ 0.6, when the fan reaches the shock).
    let exact = (0..=400)
        .map(|k| {
            let x = k as f64 / 400.0;
            let t = T_END;
            let u = if x < 0.2 || x >= 0.5 + 0.5 * t {
                0.0
            } else if x < 0.2 + t {
                (x - 0.2) / t
            } else {
                1.0
            };
            (x, u)
        })
        .collect();
    Ok(SspDemo {
        cells: CELLS,
        cfl: CFL,
        t_end: T_END,
        forms,
        runs,
        exact,
    })
}
