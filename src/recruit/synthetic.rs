//! Deterministic synthetic gait-like recruitment problems for tests and benchmarks.
//!
//! The layout follows the Gait10dof18musc model: coordinates `pelvis_tilt`, `pelvis_tx`,
//! `pelvis_ty`, hip/knee/ankle of each leg and `lumbar`; per leg nine muscle archetypes
//! (hamstrings, biceps femoris short head, gluteus maximus, iliopsoas, rectus femoris, vasti,
//! gastrocnemius, soleus, tibialis anterior) spanning one or two joints with moment arms of
//! 0.01–0.06 m that vary smoothly over the cycle; residual actuators on the pelvis and reserves
//! on the other coordinates. Muscles do not act on the pelvis coordinates (their attachments
//! move together with the pelvis), so the legs and each pelvis coordinate are separate blocks.

use nalgebra::{DMatrix, DVector};

use super::problem::{Frame, RecruitProblem, Unknown};

/// SplitMix64: a tiny deterministic generator (no dependency).
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Options of [`gait_like`].
#[derive(Debug, Clone, PartialEq)]
pub struct GaitOptions {
    /// Number of muscles (split evenly over the legs, archetypes cycled). Default 18.
    pub muscles: usize,
    /// Number of frames over one gait cycle. Default 151.
    pub frames: usize,
    /// Strength range of the muscles (N). Default 1000–5000.
    pub muscle_strength: (f64, f64),
    /// Optimal-force range of residuals and reserves (N or N·m). Default 1–2 (weak).
    pub actuator_strength: (f64, f64),
    /// Activity bound `|a| ≤ b` of the reserves (residuals stay unbounded). Default `None`.
    pub reserve_bound: Option<f64>,
    /// Scale of the joint moments: peak 150 N·m and 800 N on pelvis_ty at 1. Default 1.
    pub tau_scale: f64,
    /// Seed. Default 1.
    pub seed: u64,
}

impl Default for GaitOptions {
    fn default() -> Self {
        GaitOptions {
            muscles: 18,
            frames: 151,
            muscle_strength: (1000.0, 5000.0),
            actuator_strength: (1.0, 2.0),
            reserve_bound: None,
            tau_scale: 1.0,
            seed: 1,
        }
    }
}

/// Coordinate names of the synthetic model.
pub const COORDINATES: [&str; 10] = [
    "pelvis_tilt",
    "pelvis_tx",
    "pelvis_ty",
    "hip_r",
    "knee_r",
    "ankle_r",
    "hip_l",
    "knee_l",
    "ankle_l",
    "lumbar",
];

/// (name, [(joint 0 = hip / 1 = knee / 2 = ankle, sign)]).
const ARCHETYPES: [(&str, &[(usize, f64)]); 9] = [
    ("hamstrings", &[(0, -1.0), (1, -1.0)]),
    ("bifemsh", &[(1, -1.0)]),
    ("glut_max", &[(0, -1.0)]),
    ("iliopsoas", &[(0, 1.0)]),
    ("rect_fem", &[(0, 1.0), (1, 1.0)]),
    ("vasti", &[(1, 1.0)]),
    ("gastroc", &[(1, -1.0), (2, -1.0)]),
    ("soleus", &[(2, -1.0)]),
    ("tib_ant", &[(2, 1.0)]),
];

/// A synthetic problem with its frames (pattern from the archetypes, fixed for the trial).
pub fn gait_like(opt: &GaitOptions) -> (RecruitProblem, Vec<Frame>) {
    let mut rng = Rng::new(opt.seed);
    let names: Vec<String> = COORDINATES.iter().map(|s| s.to_string()).collect();
    let mut unknowns = Vec::new();
    // (unknown, coordinate, sign, r0, r1, phase)
    let mut arms: Vec<(usize, usize, f64, f64, f64, f64)> = Vec::new();
    for i in 0..opt.muscles {
        let leg = i % 2;
        let (arch, joints) = ARCHETYPES[(i / 2) % ARCHETYPES.len()];
        let strength = rng.uniform(opt.muscle_strength.0, opt.muscle_strength.1);
        let side = if leg == 0 { "r" } else { "l" };
        unknowns.push(Unknown::muscle(format!("{arch}_{side}_{i}"), strength));
        for &(jt, sign) in joints {
            let coord = 3 + 3 * leg + jt;
            let r0 = rng.uniform(0.015, 0.05);
            let r1 = rng.uniform(0.0, 0.01);
            arms.push((
                i,
                coord,
                sign,
                r0,
                r1,
                rng.uniform(0.0, std::f64::consts::TAU),
            ));
        }
    }
    for (c, name) in COORDINATES.iter().enumerate() {
        let s = rng.uniform(opt.actuator_strength.0, opt.actuator_strength.1);
        let residual = c < 3;
        let mut u = Unknown::actuator(
            format!("{}_{name}", if residual { "residual" } else { "reserve" }),
            s,
        );
        if let (false, Some(b)) = (residual, opt.reserve_bound) {
            u = u.with_bounds(-b, b);
        }
        arms.push((unknowns.len(), c, 1.0, 1.0, 0.0, 0.0));
        unknowns.push(u);
    }
    let amplitude = [
        40.0, 250.0, 800.0, 100.0, 80.0, 150.0, 100.0, 80.0, 150.0, 30.0,
    ];
    let phase: Vec<(f64, f64)> = (0..COORDINATES.len())
        .map(|_| {
            (
                rng.uniform(0.0, std::f64::consts::TAU),
                rng.uniform(0.0, std::f64::consts::TAU),
            )
        })
        .collect();
    let n = unknowns.len();
    let m = COORDINATES.len();
    let pattern: Vec<(usize, usize)> = arms.iter().map(|a| (a.1, a.0)).collect();
    let frames = (0..opt.frames)
        .map(|k| {
            let ph = std::f64::consts::TAU * k as f64 / opt.frames.max(1) as f64;
            let mut c = DMatrix::zeros(m, n);
            for &(j, coord, sign, r0, r1, p) in &arms {
                c[(coord, j)] = if j >= opt.muscles {
                    1.0
                } else {
                    (sign * (r0 + r1 * (ph + p).sin())).clamp(-0.06, 0.06)
                };
            }
            let tau = DVector::from_iterator(
                m,
                (0..m).map(|i| {
                    let (p1, p2) = phase[i];
                    let v = 0.7 * (ph + p1).sin() + 0.3 * (2.0 * ph + p2).sin();
                    if i == 2 {
                        // Vertical pelvis force: mostly one sign, like body weight support.
                        opt.tau_scale * amplitude[i] * (0.6 + 0.4 * v)
                    } else {
                        opt.tau_scale * amplitude[i] * v
                    }
                }),
            );
            Frame {
                time: k as f64 * 0.01,
                c,
                tau,
            }
        })
        .collect();
    let problem = RecruitProblem::new(names, unknowns, &pattern)
        .expect("synthetic problem is valid by construction");
    (problem, frames)
}

/// One frame of `m` coordinates and `n` muscles with a dense random moment-arm matrix
/// (|C| ≤ 0.05 m), strengths 300–3000 N and τ = C·f0 for f0 within 30 % of strength, so the
/// frame is feasible with slack: the coupled case of the recruitment tests.
pub fn random_coupled(rng: &mut Rng, m: usize, n: usize) -> (RecruitProblem, Frame) {
    let unknowns: Vec<Unknown> = (0..n)
        .map(|i| Unknown::muscle(format!("m{i}"), rng.uniform(300.0, 3000.0)))
        .collect();
    let c = DMatrix::from_fn(m, n, |_, _| rng.uniform(-0.05, 0.05));
    let x0 = DVector::from_iterator(
        n,
        unknowns.iter().map(|u| u.strength * rng.uniform(0.0, 0.3)),
    );
    let tau = &c * x0;
    let f = Frame { time: 0.0, c, tau };
    let names = (0..m).map(|i| format!("q{i}")).collect();
    let p = RecruitProblem::from_frames(names, unknowns, std::slice::from_ref(&f))
        .expect("synthetic problem is valid by construction");
    (p, f)
}

/// One frame of `m` coordinates, `n` muscles (every fourth with the lower bound 0.02) and
/// `act` signed actuators (5–50 N, on coordinate `i mod m`); moment arms |C| ≤ 0.05 m with about
/// a third structurally zero, τ = C·f0 for muscle activities 0.02–0.9 scaled by 0.5–1.6 (so
/// some frames overload): the bounded case of the min/max tests.
pub fn random_bounded(rng: &mut Rng, m: usize, n: usize, act: usize) -> (RecruitProblem, Frame) {
    let mut unknowns: Vec<Unknown> = (0..n)
        .map(|i| {
            let u = Unknown::muscle(format!("m{i}"), rng.uniform(200.0, 3000.0));
            if i % 4 == 3 {
                u.with_bounds(0.02, 1.0)
            } else {
                u
            }
        })
        .collect();
    for i in 0..act {
        unknowns.push(Unknown::actuator(format!("act{i}"), rng.uniform(5.0, 50.0)));
    }
    let nu = unknowns.len();
    let mut c = DMatrix::zeros(m, nu);
    for j in 0..n {
        for i in 0..m {
            // Sparse-ish: about a third of the entries structurally zero.
            if rng.uniform(0.0, 1.0) < 0.67 {
                c[(i, j)] = rng.uniform(-0.05, 0.05);
            }
        }
    }
    for i in 0..act {
        c[(i % m, n + i)] = 1.0;
    }
    let x0 = DVector::from_iterator(
        nu,
        (0..nu).map(|j| {
            if j < n {
                unknowns[j].strength * rng.uniform(0.02, 0.9)
            } else {
                0.0
            }
        }),
    );
    let tau = &c * x0 * rng.uniform(0.5, 1.6);
    let f = Frame { time: 0.0, c, tau };
    let names = (0..m).map(|i| format!("q{i}")).collect();
    let p = RecruitProblem::from_frames(names, unknowns, std::slice::from_ref(&f))
        .expect("synthetic problem is valid by construction");
    (p, f)
}

/// A degenerate min/max block over three coordinates: four identical muscles (one tied group),
/// a muscle held at 0.3 by `lo = hi`, another muscle and a reserve, with three moments: a
/// feasible one, one the held muscle balances alone (β = 0), and an overload. Returns the
/// unknowns, `C` and the moments.
pub fn degenerate_block() -> (Vec<Unknown>, DMatrix<f64>, [DVector<f64>; 3]) {
    let g = [0.03, -0.02, 0.01];
    let mut unknowns: Vec<Unknown> = (0..4)
        .map(|i| Unknown::muscle(format!("twin{i}"), 1000.0))
        .collect();
    unknowns.push(Unknown::muscle("held", 500.0).with_bounds(0.3, 0.3));
    unknowns.push(Unknown::muscle("other", 800.0));
    unknowns.push(Unknown::actuator("reserve", 10.0));
    let mut c = DMatrix::zeros(3, unknowns.len());
    for j in 0..4 {
        for (i, gi) in g.iter().enumerate() {
            c[(i, j)] = *gi;
        }
    }
    c[(2, 4)] = 0.02;
    c[(1, 5)] = 0.04;
    c[(2, 6)] = 1.0;
    let taus = [
        DVector::from_vec(vec![60.0, -30.0, 20.0]),
        DVector::from_vec(vec![0.0, 0.0, 3.0]),
        DVector::from_vec(vec![400.0, -10.0, 50.0]),
    ];
    (unknowns, c, taus)
}
