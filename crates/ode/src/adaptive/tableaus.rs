//! Published coefficients of the embedded pairs and their continuous
//! extensions (lecture slides "Runge-Kutta Schemes"; the pairs themselves
//! come from the papers cited on each function).
//!
//! Every pair is stored with its "first same as last" (FSAL) stage as an
//! extra last row of A equal to b (and bₛ = 0), so the last stage derivative
//! is f(tₙ₊₁, yₙ₊₁) and is reused as the first stage of the next step. The
//! order conditions of b and b̂ are checked by [`Tableau::new`] and
//! [`Tableau::with_embedded`] at construction.

// Coefficients keep the digits their sources publish.
#![allow(clippy::excessive_precision)]

use crate::Tableau;

/// Bogacki–Shampine 3(2) (P. Bogacki, L. F. Shampine, *A 3(2) pair of
/// Runge–Kutta formulas*, Appl. Math. Lett. 2 (1989) 321–325).
///
/// c = (0, ½, ¾, 1), b = (2/9, 1/3, 4/9, 0) of order 3 (FSAL: row 4 = b),
/// b̂ = (7/24, 1/4, 1/3, 1/8) of order 2.
pub fn bs3() -> Tableau {
    static T: std::sync::OnceLock<Tableau> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        Tableau::new("bs3", 3, rows(&BS3_A), BS3_B.to_vec(), BS3_C.to_vec())
            .and_then(|t| t.with_embedded(BS3_BHAT.to_vec(), 2))
            .expect("published Bogacki–Shampine coefficients satisfy their order conditions")
    })
    .clone()
}

/// BS3's weights b (order 3; b₄ = 0, FSAL).
pub(crate) const BS3_B: [f64; 4] = [2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0, 0.0];
/// BS3's embedded weights b̂ (order 2).
pub(crate) const BS3_BHAT: [f64; 4] = [7.0 / 24.0, 0.25, 1.0 / 3.0, 0.125];
/// BS3's nodes.
pub(crate) const BS3_C: [f64; 4] = [0.0, 0.5, 0.75, 1.0];
/// BS3's A with the FSAL row 4 = b.
pub(crate) const BS3_A: [[f64; 4]; 4] = [
    [0.0; 4],
    [0.5, 0.0, 0.0, 0.0],
    [0.0, 0.75, 0.0, 0.0],
    [BS3_B[0], BS3_B[1], BS3_B[2], 0.0],
];
/// b − b̂, the weights of BS3's error estimate.
pub(crate) const BS3_E: [f64; 4] = diff(&BS3_B, &BS3_BHAT);

/// The BS3 continuous extension: the cubic Hermite interpolant through
/// (yₙ, fₙ) and (yₙ₊₁, fₙ₊₁), written on the stages as
/// y(tₙ + θΔt) = yₙ + Δt Σᵢ kᵢ (Pᵢ₁θ + Pᵢ₂θ² + Pᵢ₃θ³). Order 3.
pub const BS3_DENSE: [[f64; 3]; 4] = [
    [1.0, -4.0 / 3.0, 5.0 / 9.0],
    [0.0, 1.0, -2.0 / 3.0],
    [0.0, 4.0 / 3.0, -8.0 / 9.0],
    [0.0, -1.0, 1.0],
];

/// Dormand–Prince 5(4) (J. R. Dormand, P. J. Prince, *A family of embedded
/// Runge–Kutta formulae*, J. Comput. Appl. Math. 6 (1980) 19–26), the
/// method of DOPRI5 and `ode45`. 7 stages, FSAL, b of order 5, b̂ of order 4.
pub fn dopri5() -> Tableau {
    static T: std::sync::OnceLock<Tableau> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        Tableau::new(
            "dopri5",
            5,
            rows(&DOPRI5_A),
            DOPRI5_B.to_vec(),
            DOPRI5_C.to_vec(),
        )
        .and_then(|t| t.with_embedded(DOPRI5_BHAT.to_vec(), 4))
        .expect("published Dormand–Prince coefficients satisfy their order conditions")
    })
    .clone()
}

/// DOPRI5's weights b (order 5; b₇ = 0, FSAL).
pub(crate) const DOPRI5_B: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
/// DOPRI5's embedded weights b̂ (order 4).
pub(crate) const DOPRI5_BHAT: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];
/// DOPRI5's nodes.
pub(crate) const DOPRI5_C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
/// DOPRI5's A with the FSAL row 7 = b.
pub(crate) const DOPRI5_A: [[f64; 7]; 7] = [
    [0.0; 7],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
        0.0,
    ],
    DOPRI5_B,
];
/// b − b̂, the weights of DOPRI5's error estimate.
pub(crate) const DOPRI5_E: [f64; 7] = diff(&DOPRI5_B, &DOPRI5_BHAT);

/// `a − b` elementwise, at compile time.
const fn diff<const S: usize>(a: &[f64; S], b: &[f64; S]) -> [f64; S] {
    let mut d = [0.0; S];
    let mut i = 0;
    while i < S {
        d[i] = a[i] - b[i];
        i += 1;
    }
    d
}

/// The rows of a fixed-size matrix as the `Vec`s [`Tableau::new`] takes.
fn rows<const S: usize>(a: &[[f64; S]; S]) -> Vec<Vec<f64>> {
    a.iter().map(|r| r.to_vec()).collect()
}

/// The s×s leading block of a sparse (i, j, aᵢⱼ) list, at compile time.
const fn sparse_block<const S: usize>(entries: &[(usize, usize, f64)]) -> [[f64; S]; S] {
    let mut a = [[0.0; S]; S];
    let mut k = 0;
    while k < entries.len() {
        let (i, j, v) = entries[k];
        if i < S {
            a[i][j] = v;
        }
        k += 1;
    }
    a
}

/// Shampine's continuous extension of Dormand–Prince 5(4) (L. F. Shampine,
/// *Some practical Runge–Kutta formulas*, Math. Comp. 46 (1986) 135–150,
/// the optimal c₆ variant used by DOPRI5 and SciPy's RK45):
/// y(tₙ + θΔt) = yₙ + Δt Σᵢ kᵢ Σₘ Pᵢₘ θᵐ⁺¹. Order 4 between steps.
pub const DOPRI5_DENSE: [[f64; 4]; 7] = [
    [
        1.0,
        -8048581381.0 / 2820520608.0,
        8663915743.0 / 2820520608.0,
        -12715105075.0 / 11282082432.0,
    ],
    [0.0, 0.0, 0.0, 0.0],
    [
        0.0,
        131558114200.0 / 32700410799.0,
        -68118460800.0 / 10900136933.0,
        87487479700.0 / 32700410799.0,
    ],
    [
        0.0,
        -1754552775.0 / 470086768.0,
        14199869525.0 / 1410260304.0,
        -10690763975.0 / 1880347072.0,
    ],
    [
        0.0,
        127303824393.0 / 49829197408.0,
        -318862633887.0 / 49829197408.0,
        701980252875.0 / 199316789632.0,
    ],
    [
        0.0,
        -282668133.0 / 205662961.0,
        2019193451.0 / 616988883.0,
        -1453857185.0 / 822651844.0,
    ],
    [
        0.0,
        40617522.0 / 29380423.0,
        -110615467.0 / 29380423.0,
        69997945.0 / 29380423.0,
    ],
];

/// Nodes of DOP853's 12 stages, the FSAL stage, and the 3 extra stages of
/// its dense output (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.10;
/// coefficients of the Fortran code DOP853).
pub const DOP853_C: [f64; 16] = [
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510,
    0.281649658092772603273242802490,
    0.333333333333333333333333333333,
    0.25,
    0.307692307692307692307692307692,
    0.651282051282051282051282051282,
    0.6,
    0.857142857142857142857142857142,
    1.0,
    1.0,
    0.1,
    0.2,
    0.777777777777777777777777777778,
];

/// DOP853's A for the 12 stages, row 12 (= b, FSAL) and the 3 dense-output
/// stages 13–15, as sparse (i, j, aᵢⱼ).
pub const DOP853_A: &[(usize, usize, f64)] = &[
    (1, 0, 5.26001519587677318785587544488e-2),
    (2, 0, 1.97250569845378994544595329183e-2),
    (2, 1, 5.91751709536136983633785987549e-2),
    (3, 0, 2.95875854768068491816892993775e-2),
    (3, 2, 8.87627564304205475450678981324e-2),
    (4, 0, 2.41365134159266685502369798665e-1),
    (4, 2, -8.84549479328286085344864962717e-1),
    (4, 3, 9.24834003261792003115737966543e-1),
    (5, 0, 3.7037037037037037037037037037e-2),
    (5, 3, 1.70828608729473871279604482173e-1),
    (5, 4, 1.25467687566822425016691814123e-1),
    (6, 0, 3.7109375e-2),
    (6, 3, 1.70252211019544039314978060272e-1),
    (6, 4, 6.02165389804559606850219397283e-2),
    (6, 5, -1.7578125e-2),
    (7, 0, 3.70920001185047927108779319836e-2),
    (7, 3, 1.70383925712239993810214054705e-1),
    (7, 4, 1.07262030446373284651809199168e-1),
    (7, 5, -1.53194377486244017527936158236e-2),
    (7, 6, 8.27378916381402288758473766002e-3),
    (8, 0, 6.24110958716075717114429577812e-1),
    (8, 3, -3.36089262944694129406857109825),
    (8, 4, -8.68219346841726006818189891453e-1),
    (8, 5, 2.75920996994467083049415600797e1),
    (8, 6, 2.01540675504778934086186788979e1),
    (8, 7, -4.34898841810699588477366255144e1),
    (9, 0, 4.77662536438264365890433908527e-1),
    (9, 3, -2.48811461997166764192642586468),
    (9, 4, -5.90290826836842996371446475743e-1),
    (9, 5, 2.12300514481811942347288949897e1),
    (9, 6, 1.52792336328824235832596922938e1),
    (9, 7, -3.32882109689848629194453265587e1),
    (9, 8, -2.03312017085086261358222928593e-2),
    (10, 0, -9.3714243008598732571704021658e-1),
    (10, 3, 5.18637242884406370830023853209),
    (10, 4, 1.09143734899672957818500254654),
    (10, 5, -8.14978701074692612513997267357),
    (10, 6, -1.85200656599969598641566180701e1),
    (10, 7, 2.27394870993505042818970056734e1),
    (10, 8, 2.49360555267965238987089396762),
    (10, 9, -3.0467644718982195003823669022),
    (11, 0, 2.27331014751653820792359768449),
    (11, 3, -1.05344954667372501984066689879e1),
    (11, 4, -2.00087205822486249909675718444),
    (11, 5, -1.79589318631187989172765950534e1),
    (11, 6, 2.79488845294199600508499808837e1),
    (11, 7, -2.85899827713502369474065508674),
    (11, 8, -8.87285693353062954433549289258),
    (11, 9, 1.23605671757943030647266201528e1),
    (11, 10, 6.43392746015763530355970484046e-1),
    (12, 0, 5.42937341165687622380535766363e-2),
    (12, 5, 4.45031289275240888144113950566),
    (12, 6, 1.89151789931450038304281599044),
    (12, 7, -5.8012039600105847814672114227),
    (12, 8, 3.1116436695781989440891606237e-1),
    (12, 9, -1.52160949662516078556178806805e-1),
    (12, 10, 2.01365400804030348374776537501e-1),
    (12, 11, 4.47106157277725905176885569043e-2),
    (13, 0, 5.61675022830479523392909219681e-2),
    (13, 6, 2.53500210216624811088794765333e-1),
    (13, 7, -2.46239037470802489917441475441e-1),
    (13, 8, -1.24191423263816360469010140626e-1),
    (13, 9, 1.5329179827876569731206322685e-1),
    (13, 10, 8.20105229563468988491666602057e-3),
    (13, 11, 7.56789766054569976138603589584e-3),
    (13, 12, -8.298e-3),
    (14, 0, 3.18346481635021405060768473261e-2),
    (14, 5, 2.83009096723667755288322961402e-2),
    (14, 6, 5.35419883074385676223797384372e-2),
    (14, 7, -5.49237485713909884646569340306e-2),
    (14, 10, -1.08347328697249322858509316994e-4),
    (14, 11, 3.82571090835658412954920192323e-4),
    (14, 12, -3.40465008687404560802977114492e-4),
    (14, 13, 1.41312443674632500278074618366e-1),
    (15, 0, -4.28896301583791923408573538692e-1),
    (15, 5, -4.69762141536116384314449447206),
    (15, 6, 7.68342119606259904184240953878),
    (15, 7, 4.06898981839711007970213554331),
    (15, 8, 3.56727187455281109270669543021e-1),
    (15, 12, -1.39902416515901462129418009734e-3),
    (15, 13, 2.9475147891527723389556272149),
    (15, 14, -9.15095847217987001081870187138),
];

/// DOP853's 5th-order error weights e₅ = b − b̂₅ (nonzero entries).
pub const DOP853_E5: &[(usize, f64)] = &[
    (0, 0.1312004499419488073250102996e-1),
    (5, -0.1225156446376204440720569753e1),
    (6, -0.4957589496572501915214079952),
    (7, 0.1664377182454986536961530415e1),
    (8, -0.3503288487499736816886487290),
    (9, 0.3341791187130174790297318841),
    (10, 0.8192320648511571246570742613e-1),
    (11, -0.2235530786388629525884427845e-1),
];

/// The 3rd-order weights b̂₃ of DOP853's second error estimate
/// e₃ = b − b̂₃ (nonzero entries of b̂₃).
pub const DOP853_BHAT3: &[(usize, f64)] = &[
    (0, 0.244094488188976377952755905512),
    (8, 0.733846688281611857341361741547),
    (11, 0.220588235294117647058823529412e-1),
];

/// DOP853's dense-output rows d₄…d₇ over the 16 stage derivatives
/// (sparse (row, stage, value)); the first three coefficients of the
/// interpolant come from yₙ, yₙ₊₁, fₙ, fₙ₊₁.
pub const DOP853_D: &[(usize, usize, f64)] = &[
    (0, 0, -0.84289382761090128651353491142e1),
    (0, 5, 0.56671495351937776962531783590),
    (0, 6, -0.30689499459498916912797304727e1),
    (0, 7, 0.23846676565120698287728149680e1),
    (0, 8, 0.21170345824450282767155149946e1),
    (0, 9, -0.87139158377797299206789907490),
    (0, 10, 0.22404374302607882758541771650e1),
    (0, 11, 0.63157877876946881815570249290),
    (0, 12, -0.88990336451333310820698117400e-1),
    (0, 13, 0.18148505520854727256656404962e2),
    (0, 14, -0.91946323924783554000451984436e1),
    (0, 15, -0.44360363875948939664310572000e1),
    (1, 0, 0.10427508642579134603413151009e2),
    (1, 5, 0.24228349177525818288430175319e3),
    (1, 6, 0.16520045171727028198505394887e3),
    (1, 7, -0.37454675472269020279518312152e3),
    (1, 8, -0.22113666853125306036270938578e2),
    (1, 9, 0.77334326684722638389603898808e1),
    (1, 10, -0.30674084731089398182061213626e2),
    (1, 11, -0.93321305264302278729567221706e1),
    (1, 12, 0.15697238121770843886131091075e2),
    (1, 13, -0.31139403219565177677282850411e2),
    (1, 14, -0.93529243588444783865713862664e1),
    (1, 15, 0.35816841486394083752465898540e2),
    (2, 0, 0.19985053242002433820987653617e2),
    (2, 5, -0.38703730874935176555105901742e3),
    (2, 6, -0.18917813819516756882830838328e3),
    (2, 7, 0.52780815920542364900561016686e3),
    (2, 8, -0.11573902539959630126141871134e2),
    (2, 9, 0.68812326946963000169666922661e1),
    (2, 10, -0.10006050966910838403183860980e1),
    (2, 11, 0.77771377980534432092869265740),
    (2, 12, -0.27782057523535084065932004339e1),
    (2, 13, -0.60196695231264120758267380846e2),
    (2, 14, 0.84320405506677161018159903784e2),
    (2, 15, 0.11992291136182789328035130030e2),
    (3, 0, -0.25693933462703749003312586129e2),
    (3, 5, -0.15418974869023643374053993627e3),
    (3, 6, -0.23152937917604549567536039109e3),
    (3, 7, 0.35763911791061412378285349910e3),
    (3, 8, 0.93405324183624310003907691704e2),
    (3, 9, -0.37458323136451633156875139351e2),
    (3, 10, 0.10409964950896230045147246184e3),
    (3, 11, 0.29840293426660503123344363579e2),
    (3, 12, -0.43533456590011143754432175058e2),
    (3, 13, 0.96324553959188282948394950600e2),
    (3, 14, -0.39177261675615439165231486172e2),
    (3, 15, -0.14972683625798562581422125276e3),
];

/// Dormand–Prince 8(5,3) as a 13-stage tableau: the 12 stages of DOP853,
/// b = row 12 of its A, and the FSAL stage f(tₙ₊₁, yₙ₊₁) as stage 13 with
/// b₁₃ = 0. b is checked against all 200 order conditions up to order 8;
/// the embedded b̂₅ = b − e₅ against order 5. That check (≈ 80 µs) runs
/// once per process; later calls clone the validated tableau.
pub fn dop853() -> Tableau {
    static T: std::sync::OnceLock<Tableau> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let b_hat = diff(&DOP853_B, &DOP853_E5_FULL);
        Tableau::new(
            "dop853",
            8,
            rows(&DOP853_A13),
            DOP853_B.to_vec(),
            DOP853_C[..13].to_vec(),
        )
        .and_then(|t| t.with_embedded(b_hat.to_vec(), 5))
        .expect("published DOP853 coefficients satisfy their order conditions")
    })
    .clone()
}

/// DOP853 as a 13-stage tableau: its 12 stages and the FSAL row 12 = b.
pub(crate) const DOP853_A13: [[f64; 13]; 13] = sparse_block::<13>(DOP853_A);
/// DOP853's weights b (row 12 of its A; b₁₃ = 0).
pub(crate) const DOP853_B: [f64; 13] = DOP853_A13[12];
/// DOP853's e₅ over all 13 stages (zeros included).
pub(crate) const DOP853_E5_FULL: [f64; 13] = spread(DOP853_E5);
/// DOP853's e₃ = b − b̂₃ over the 12 stages (zero at the FSAL stage).
pub(crate) const DOP853_E3_FULL: [f64; 13] = {
    let mut e = diff(&DOP853_B, &spread::<13>(DOP853_BHAT3));
    e[12] = 0.0;
    e
};

/// A sparse (j, vⱼ) list as a full vector, at compile time.
const fn spread<const S: usize>(entries: &[(usize, f64)]) -> [f64; S] {
    let mut v = [0.0; S];
    let mut k = 0;
    while k < entries.len() {
        let (j, x) = entries[k];
        v[j] = x;
        k += 1;
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::order_conditions::satisfied_order;

    #[test]
    fn tableaus_validate() {
        assert_eq!(bs3().order(), 3);
        assert_eq!(dopri5().order(), 5);
        assert_eq!(dop853().order(), 8);
    }

    #[test]
    fn dop853_third_order_weights_have_order_three() {
        let t = dop853();
        let mut b3 = vec![0.0; t.stages()];
        for &(j, v) in DOP853_BHAT3 {
            b3[j] = v;
        }
        assert_eq!(satisfied_order(t.a_flat(), &b3, 3, 1e-12), 3);
        // And not order 4: it is a genuine low-order comparison formula.
        assert!(satisfied_order(t.a_flat(), &b3, 4, 1e-12) < 4);
    }

    #[test]
    fn extra_dense_stages_are_consistent() {
        // c = A·1 for the three dense-output stages as well.
        for i in 13..16 {
            let row: f64 = DOP853_A.iter().filter(|e| e.0 == i).map(|e| e.2).sum();
            assert!((row - DOP853_C[i]).abs() < 1e-13, "stage {i}");
        }
    }

    #[test]
    fn polynomial_extensions_interpolate_the_endpoint() {
        // At θ = 1 the interpolant must equal yₙ₊₁: Σₘ Pᵢₘ = bᵢ.
        let t = dopri5();
        for (i, row) in DOPRI5_DENSE.iter().enumerate() {
            assert!((row.iter().sum::<f64>() - t.b()[i]).abs() < 1e-14);
        }
        let t = bs3();
        for (i, row) in BS3_DENSE.iter().enumerate() {
            assert!((row.iter().sum::<f64>() - t.b()[i]).abs() < 1e-14);
        }
    }
}
