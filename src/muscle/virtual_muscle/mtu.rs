//! The musculotendon unit as a state-space system: given the MTU length and speed and the
//! neural input, the states (fibre length, each pool's activation states) evolve and the
//! tendon force comes out.
//!
//! **Compliant tendon** (the ODE form): the state holds the fibre length `L` (L0). At each
//! instant the tendon length follows from the geometry, `L_T = (L_MT − L0·L·cos α)/L0T`, the
//! tendon force is `F_SE(L_T)`, and the fibre velocity `V` is the unique root of the force
//! balance along the fibre, `Σ_p w_p·Af_p·FL_p(L)·FV_p(V, L) + F_PE1(L, V) + F_PE2(L) =
//! F_SE/cos α` (unique because FV is non-decreasing in V and PE1's viscosity η·V is strictly
//! increasing); `L̇ = V`. So `F_SE = (F_CE + F_PE)·cos α` holds at every instant by
//! construction. The tendon is stiff (F_SE goes from ≈ 0 to F0 over about 4 % of L0T), so the
//! system is stiff: integrate it with [`crate::replay::integrator::Rodas4`].
//!
//! **Rigid tendon**: `L_T = L0T`; the fibre length and speed follow from the MTU length and
//! speed, and only the activation states are integrated.

use super::activation::{self, ActivationOptions, Branch};
use super::elements::{self, Pennation, SeriesElastic};
use super::error::VirtualMuscleError;
use super::fibre::FibreParameters;
use super::parameters::MtuParameters;
use super::pools::Composition;

/// Compliant or rigid tendon.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Tendon {
    /// The seed's elastic tendon (eq. 4.12), fibre length a state. The default.
    #[default]
    Compliant,
    /// A rigid tendon of length L0T.
    Rigid,
}

/// Where a pool's states sit in the state vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PoolLayout {
    /// Index of `f_int` (`f_eff` follows it).
    pub f_int: usize,
    /// Index of `L_eff`, if integrated.
    pub l_eff: Option<usize>,
    /// Index of sag `S`, if integrated.
    pub sag: Option<usize>,
    /// Index of yield `Y`, if integrated.
    pub yield_: Option<usize>,
}

/// A Virtual Muscle: morphometry, fibre composition, options. Immutable; build with
/// [`VirtualMuscle::new`]. The state vector is `[L (compliant only), then per pool f_int,
/// f_eff, L_eff?, S?, Y?]` ([`VirtualMuscle::layout`]).
#[derive(Clone, Debug, PartialEq)]
pub struct VirtualMuscle {
    mtu: MtuParameters,
    composition: Composition,
    options: ActivationOptions,
    tendon: Tendon,
    series: SeriesElastic,
    pennation: Pennation,
    passive: FibreParameters,
    layout: Vec<PoolLayout>,
    n: usize,
    /// `sin α0` and `cos α0`, for the pennation at every evaluation.
    sin_cos_a0: (f64, f64),
}

/// Everything one evaluation of the muscle computes (normalised units).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MuscleOutputs {
    /// Tendon force, F0.
    pub tendon_force: f64,
    /// Fibre length, L0.
    pub fibre_length: f64,
    /// Fibre velocity, L0/s.
    pub fibre_velocity: f64,
    /// Tendon length, L0T.
    pub tendon_length: f64,
    /// cos α.
    pub cos_alpha: f64,
    /// Active fibre force `Σ w_p Af_p FL_p FV_p`, F0.
    pub active: f64,
    /// Passive fibre force `F_PE1 + F_PE2` (with PE1's viscous term), F0.
    pub passive: f64,
    /// PCSA-weighted activation `Σ w_p Af_p`.
    pub activation: f64,
}

impl VirtualMuscle {
    /// Validates and builds the muscle.
    pub fn new(
        mtu: MtuParameters,
        composition: Composition,
        options: ActivationOptions,
        tendon: Tendon,
    ) -> Result<Self, VirtualMuscleError> {
        mtu.validate(tendon == Tendon::Compliant)?;
        let passive = composition.passive();
        let mut n = usize::from(tendon == Tendon::Compliant);
        let mut layout = Vec::with_capacity(composition.pools().len());
        for pool in composition.pools() {
            let f_int = n;
            n += 2;
            let mut take = |on: bool| {
                on.then(|| {
                    n += 1;
                    n - 1
                })
            };
            let l_eff = take(options.effective_length);
            let sag = take(options.sag && pool.parameters.sag.is_some());
            let yield_ = take(options.yield_ && pool.parameters.yield_.is_some());
            layout.push(PoolLayout {
                f_int,
                l_eff,
                sag,
                yield_,
            });
        }
        let sin_cos_a0 = (mtu.pennation_angle.sin(), mtu.pennation_angle.cos());
        Ok(Self {
            mtu,
            composition,
            options,
            tendon,
            series: SeriesElastic::default(),
            pennation: Pennation::default(),
            passive,
            layout,
            n,
            sin_cos_a0,
        })
    }

    /// The same muscle with another tendon curve (e.g. stiffened, see
    /// [`SeriesElastic::stiffening`]).
    pub fn with_series_elastic(mut self, series: SeriesElastic) -> Self {
        self.series = series;
        self
    }

    /// The same muscle with the passive elements of a static strength model: `None` removes
    /// PE1 (with its viscosity) and PE2, `Some(pe)` makes PE1 `pe` (its c1, k1, L_r1, η and
    /// L_max) and removes PE2, so that the muscle's passive force is the one recruitment
    /// subtracted ([`crate::muscle::strength::strength`]'s `passive`, before its clamp at 0).
    /// A muscle-driven replay whose feedforward should reproduce recruited forces uses it: a
    /// passive force the recruitment did not know would otherwise need a negative activation.
    pub fn with_passive(mut self, pe: Option<crate::muscle::strength::PassiveElastic>) -> Self {
        match pe {
            None => {
                self.passive.c1 = 0.0;
                self.passive.eta = 0.0;
            }
            Some(pe) => {
                self.passive.c1 = pe.c1;
                self.passive.k1 = pe.k1;
                self.passive.lr1 = pe.lr1;
                self.passive.eta = pe.eta;
                self.mtu.l_max = pe.l_max;
            }
        }
        self.passive.pe2 = None;
        self
    }

    /// The same muscle with another pennation model.
    pub fn with_pennation(mut self, pennation: Pennation) -> Self {
        self.pennation = pennation;
        self
    }

    /// Morphometry.
    pub fn mtu(&self) -> &MtuParameters {
        &self.mtu
    }
    /// Fibre pools.
    pub fn composition(&self) -> &Composition {
        &self.composition
    }
    /// Activation options.
    pub fn options(&self) -> ActivationOptions {
        self.options
    }
    /// Tendon kind.
    pub fn tendon(&self) -> Tendon {
        self.tendon
    }
    /// The tendon curve.
    pub fn series_elastic(&self) -> &SeriesElastic {
        &self.series
    }
    /// The pennation model.
    pub fn pennation(&self) -> Pennation {
        self.pennation
    }
    /// Number of states.
    pub fn state_dimension(&self) -> usize {
        self.n
    }
    /// Where each pool's states are.
    pub fn layout(&self) -> &[PoolLayout] {
        &self.layout
    }

    /// The activation factor of pool `k` in state `y` at fibre length `l`.
    #[inline]
    fn pool_af(&self, k: usize, y: &[f64], l: f64) -> f64 {
        let lay = &self.layout[k];
        let p = &self.composition.pools()[k].parameters;
        let l_eff = lay.l_eff.map_or(l, |i| y[i]);
        let s = lay.sag.map_or(1.0, |i| y[i]);
        let yy = lay.yield_.map_or(1.0, |i| y[i]);
        activation::af(p, y[lay.f_int + 1], l_eff, yy, s)
    }

    /// `cos α` at fibre length `l` ([`Pennation::cos`] with `sin α0`, `cos α0` precomputed).
    #[inline]
    fn cos_alpha(&self, l: f64) -> f64 {
        let (s, c) = self.sin_cos_a0;
        self.pennation.cos_from(s, c, l)
    }

    /// The parts of the fibre force that do not depend on the fibre velocity, at fibre length
    /// `l` and activations `afs`: each pool's `w·Af·FL(L)` and PE1's elastic part and PE2.
    /// Computed once per evaluation, so that the velocity solve costs no transcendental
    /// function per iteration.
    #[inline]
    fn length_terms(&self, afs: &[f64; MAX_POOLS], l: f64) -> LengthTerms {
        self.terms_from(&self.length_parts(l), afs, l)
    }

    /// What depends on the fibre length `l` alone: `cos α`, each pool's FL, PE1's elastic
    /// part and PE2.
    #[inline]
    fn length_parts(&self, l: f64) -> LengthParts {
        let mut fl = [0.0; MAX_POOLS];
        for (k, pool) in self.composition.pools().iter().enumerate() {
            fl[k] = elements::force_length(&pool.parameters, l);
        }
        LengthParts {
            cos: self.cos_alpha(l).max(1e-3),
            fl,
            pe1_elastic: elements::pe1_elastic(&self.passive, l, self.mtu.l_max),
            pe2: elements::pe2(&self.passive, l),
        }
    }

    /// [`LengthParts`] with the memo's copy when `l` is the memo's.
    #[inline]
    fn length_parts_memo(&self, l: f64, memo: &mut EvaluationMemo) -> LengthParts {
        memoized(&mut memo.length, l.to_bits(), || self.length_parts(l))
    }

    /// [`LengthTerms`] from the length parts and the activations.
    #[inline]
    fn terms_from(&self, parts: &LengthParts, afs: &[f64; MAX_POOLS], l: f64) -> LengthTerms {
        let mut weight = [0.0; MAX_POOLS];
        for (k, pool) in self.composition.pools().iter().enumerate() {
            weight[k] = pool.fraction * afs[k] * parts.fl[k];
        }
        LengthTerms {
            l,
            weight,
            pe1_elastic: parts.pe1_elastic,
            pe2: parts.pe2,
        }
    }

    /// [`Self::pool_af`] with the memo's value when its inputs are the memo's.
    #[inline]
    fn pool_af_memo(&self, k: usize, y: &[f64], l: f64, memo: &mut EvaluationMemo) -> f64 {
        let lay = &self.layout[k];
        let key = [
            y[lay.f_int + 1].to_bits(),
            lay.l_eff.map_or(l, |i| y[i]).to_bits(),
            lay.sag.map_or(1.0, |i| y[i]).to_bits(),
            lay.yield_.map_or(1.0, |i| y[i]).to_bits(),
        ];
        memoized(&mut memo.af[k], key, || self.pool_af(k, y, l))
    }

    /// Fibre force `Σ w Af FL FV(V) + PE1(L, V) + PE2(L)` and its slope in V, from the
    /// velocity-independent [`LengthTerms`]: `(active, passive, slope)`.
    #[inline]
    fn fibre_force(&self, terms: &LengthTerms, v: f64) -> (f64, f64, f64) {
        let mut active = 0.0;
        let mut slope = self.passive.eta;
        for (k, pool) in self.composition.pools().iter().enumerate() {
            let w = terms.weight[k];
            let (fv, dfv) = elements::force_velocity_with_slope(&pool.parameters, v, terms.l);
            active += w * fv;
            slope += w * dfv;
        }
        let passive = (terms.pe1_elastic + self.passive.eta * v) + terms.pe2;
        (active, passive, slope)
    }

    /// Evaluates the muscle at MTU length `l_mt` (m) and speed `v_mt` (m/s), neural input
    /// `f_env` (f0.5), state `y`; writes `ẏ` into `dydt` if given. `v_guess` (L0/s) seeds the
    /// velocity solve of the compliant tendon.
    pub fn evaluate(
        &self,
        l_mt: f64,
        v_mt: f64,
        f_env: f64,
        y: &[f64],
        dydt: Option<&mut [f64]>,
        v_guess: f64,
    ) -> MuscleOutputs {
        self.evaluate_on((l_mt, v_mt, f_env), y, dydt, v_guess, None)
    }

    /// [`Self::evaluate`] at `(l_mt, v_mt, f_env)` with each pool's branch of eq. 4.18 given
    /// (`None`: from the state, [`Branch::of`]), for an integrator that holds the branches
    /// over a step and stops where one switches.
    pub fn evaluate_on(
        &self,
        (l_mt, v_mt, f_env): (f64, f64, f64),
        y: &[f64],
        dydt: Option<&mut [f64]>,
        v_guess: f64,
        branches: Option<&[Branch; MAX_POOLS]>,
    ) -> MuscleOutputs {
        self.evaluate_memo((l_mt, v_mt, f_env), y, dydt, v_guess, branches, None)
    }

    /// [`Self::evaluate_on`] reusing the parts of the previous evaluation in `memo` (of this
    /// muscle) whose inputs are bit-for-bit unchanged, so the result is that of a fresh
    /// evaluation: the length parts (FL, PE1, PE2, cos α) when the fibre length is the same,
    /// the tendon force when also the MTU length is, each pool's Af when its activation states
    /// are. A finite-difference Jacobian perturbs one state (or t) at a time, so each of its
    /// evaluations recomputes only what that state reaches. `None`: no memo (an explicit
    /// method's stages change every state, and keeping the memo would only cost).
    pub(crate) fn evaluate_memo(
        &self,
        (l_mt, v_mt, f_env): (f64, f64, f64),
        y: &[f64],
        dydt: Option<&mut [f64]>,
        v_guess: f64,
        branches: Option<&[Branch; MAX_POOLS]>,
        mut memo: Option<&mut EvaluationMemo>,
    ) -> MuscleOutputs {
        let l0 = self.mtu.optimal_fiber_length;
        let a0 = self.mtu.pennation_angle;
        let mut slack = false;
        let mut parts = None;
        let (l, cos, l_t, v_known) = match self.tendon {
            Tendon::Compliant => {
                let l = y[0].max(1e-6);
                let lp = match memo.as_deref_mut() {
                    Some(memo) => self.length_parts_memo(l, memo),
                    None => self.length_parts(l),
                };
                parts = Some(lp);
                let cos = lp.cos;
                let l_t = (l_mt - l0 * l * cos) / self.mtu.tendon_length_at_f0;
                (l, cos, l_t, None)
            }
            Tendon::Rigid => {
                let (x, is_slack) = self.rigid_fibre_projection(l_mt);
                slack = is_slack;
                let l = self.pennation.fibre_length(a0, x);
                let v = self.pennation.fibre_speed(a0, x, v_mt / l0);
                (l, self.cos_alpha(l).max(1e-3), 1.0, Some(v))
            }
        };
        let mut afs = [0.0; MAX_POOLS];
        let mut activation = 0.0;
        for (k, pool) in self.composition.pools().iter().enumerate() {
            afs[k] = match memo.as_deref_mut() {
                Some(memo) => self.pool_af_memo(k, y, l, memo),
                None => self.pool_af(k, y, l),
            };
            activation += pool.fraction * afs[k];
        }
        let (v, active, passive, tendon_force) = match v_known {
            Some(v) if slack => (v, 0.0, 0.0, 0.0),
            Some(v) => {
                let (a, p, _) = self.fibre_force(&self.length_terms(&afs, l), v);
                (v, a, p, (a + p) * cos)
            }
            None => {
                let f_t = match memo {
                    Some(memo) => memoized(&mut memo.tendon, [l_mt.to_bits(), l.to_bits()], || {
                        self.series.force(l_t)
                    }),
                    None => self.series.force(l_t),
                };
                let target = f_t / cos;
                let parts = parts.unwrap_or_else(|| self.length_parts(l));
                let terms = self.terms_from(&parts, &afs, l);
                let v = self
                    .closed_form_velocity(&terms, target)
                    .unwrap_or_else(|| self.solve_velocity(&terms, target, v_guess));
                let (a, p, _) = self.fibre_force(&terms, v);
                (v, a, p, f_t)
            }
        };
        if let Some(dydt) = dydt {
            if self.tendon == Tendon::Compliant {
                dydt[0] = v;
            }
            for (k, pool) in self.composition.pools().iter().enumerate() {
                let lay = &self.layout[k];
                let p = &pool.parameters;
                let (fi, fe) = (y[lay.f_int], y[lay.f_int + 1]);
                let branch = branches.map(|b| b[k]);
                let (di, de) = activation::frequency_rates(p, branch, (f_env, fi, fe), l, afs[k]);
                dydt[lay.f_int] = di;
                dydt[lay.f_int + 1] = de;
                if let Some(i) = lay.l_eff {
                    dydt[i] = activation::effective_length_rate(p, l, y[i], afs[k]);
                }
                if let Some(i) = lay.sag {
                    dydt[i] = activation::sag_rate(p, fe, y[i]);
                }
                if let Some(i) = lay.yield_ {
                    dydt[i] = activation::yield_rate(p, v, y[i]);
                }
            }
        }
        MuscleOutputs {
            tendon_force,
            fibre_length: l,
            fibre_velocity: v,
            tendon_length: l_t,
            cos_alpha: cos,
            active,
            passive,
            activation,
        }
    }

    /// The fibre's projection on the line of action with a rigid tendon, `x = (L_MT − L0T)/L0`
    /// (floored at 1e-6 for the activation stages, which divide by the length), and whether the
    /// MTU is slack (`x ≤ 0`: a path no longer than its tendon). A slack MTU's tendon, active
    /// and passive forces are 0, as in the static strength ([`crate::muscle::strength`]).
    fn rigid_fibre_projection(&self, l_mt: f64) -> (f64, bool) {
        let x = (l_mt - self.mtu.tendon_length_at_f0) / self.mtu.optimal_fiber_length;
        (x.max(1e-6), x <= 0.0)
    }

    /// The rigid-tendon inverse of the force: at MTU length `l_mt` (m) and speed `v_mt` (m/s),
    /// the activation `Af` at which the tendon force is `force` (N),
    /// `Af = (force/(F0·cos α) − F_PE)/(FL·FV)` with the passive elements at the same fibre
    /// length and speed. Only for a rigid tendon and one fibre pool (a muscle-driven replay's
    /// feedforward inverts its activation stages along this `Af`); `None` otherwise.
    pub fn rigid_activation(&self, l_mt: f64, v_mt: f64, force: f64) -> Option<RigidInverse> {
        if self.tendon != Tendon::Rigid || self.composition.pools().len() != 1 {
            return None;
        }
        let l0 = self.mtu.optimal_fiber_length;
        let a0 = self.mtu.pennation_angle;
        let (x, slack) = self.rigid_fibre_projection(l_mt);
        let l = self.pennation.fibre_length(a0, x);
        let v = self.pennation.fibre_speed(a0, x, v_mt / l0);
        if slack {
            // A slack MTU transmits nothing: no activation makes a positive force.
            return Some(RigidInverse {
                activation: 0.0,
                fibre_length: l,
                fibre_velocity: v,
                slack: true,
            });
        }
        let cos = self.cos_alpha(l).max(1e-3);
        let p = &self.composition.pools()[0].parameters;
        let unit = elements::force_length(p, l) * elements::force_velocity(p, v, l);
        let passive =
            elements::pe1(&self.passive, l, v, self.mtu.l_max) + elements::pe2(&self.passive, l);
        let af = (force / (self.mtu.max_isometric_force * cos) - passive) / unit;
        Some(RigidInverse {
            activation: af,
            fibre_length: l,
            fibre_velocity: v,
            slack: false,
        })
    }

    /// The fibre velocity of a one-pool muscle in closed form: on each branch of FV (eq. 4.15)
    /// the force balance `w·FV(V) + η·V + r = 0` (`r` = the elastic parts minus the target) is
    /// rational with a linear denominator, so multiplying by it leaves a quadratic in V. The
    /// branch is the sign of the isometric residual `g(0) = w + r` (the fibre force rises with
    /// V); on the shortening branch the quadratic's roots have opposite signs and V is the
    /// negative one, on the lengthening branch the positive one, each from the cancellation-free
    /// form of the quadratic formula. Where FV is clipped at 0 (beyond V_max, or beyond
    /// `b_V/a` when the lengthening curve reaches 0) the balance is linear, `V = −r/η`.
    /// `None` (use [`Self::solve_velocity`]) for several pools, `η ≤ 0`, or a curve whose
    /// denominator could vanish on its branch.
    #[inline]
    fn closed_form_velocity(&self, terms: &LengthTerms, target: f64) -> Option<f64> {
        let [pool] = self.composition.pools() else {
            return None;
        };
        let cv = &pool.parameters.curves;
        let eta = self.passive.eta;
        let w = terms.weight[0];
        let l = terms.l;
        if !(eta > 0.0 && w >= 0.0 && cv.v_max < 0.0 && cv.bv > 0.0) {
            return None;
        }
        // g(V) = w·FV(V) + η·V + r, as `fibre_force` sums it.
        let r = terms.pe1_elastic + terms.pe2 - target;
        let g0 = (w + terms.pe1_elastic) + terms.pe2 - target;
        if g0 == 0.0 {
            return Some(0.0);
        }
        let v = if g0 > 0.0 {
            // Shortening, V in (V_max, 0): w(V_max − V) + (ηV + r)(V_max + cV) = 0.
            let c = cv.cv0 + cv.cv1 * l;
            if c.is_nan() || c <= -1.0 {
                return None;
            }
            if eta * cv.v_max + r >= 0.0 {
                // Even at V_max the passive force exceeds the target: FV = 0 there.
                -r / eta
            } else {
                let a2 = eta * c;
                let a1 = eta * cv.v_max + r * c - w;
                let a0 = cv.v_max * (w + r);
                negative_root(a2, a1, a0)
            }
        } else {
            // Lengthening, V > 0: w(b_V − aV) + (ηV + r)(b_V + V) = 0.
            let a = cv.av0 + cv.av1 * l + cv.av2 * l * l;
            if a > 0.0 && eta * (cv.bv / a) + r <= 0.0 {
                // FV reaches 0 at b_V/a before the balance: FV = 0 there.
                -r / eta
            } else {
                let a1 = eta * cv.bv + r - w * a;
                let a0 = cv.bv * (w + r);
                -negative_root(eta, -a1, a0)
            }
        };
        v.is_finite().then_some(v)
    }

    /// The fibre velocity V (L0/s) at which the fibre force equals `target` (F0): safeguarded
    /// Newton on a bracket (the fibre force is strictly increasing in V).
    fn solve_velocity(&self, terms: &LengthTerms, target: f64, guess: f64) -> f64 {
        let g = |v: f64| {
            let (a, p, s) = self.fibre_force(terms, v);
            (a + p - target, s)
        };
        let mut v = if guess.is_finite() { guess } else { 0.0 };
        let (mut gv, mut sv) = g(v);
        if gv == 0.0 {
            return v;
        }
        // Bracket [lo, hi] with g(lo) < 0 < g(hi).
        let (mut lo, mut hi);
        let mut step = 1.0;
        if gv > 0.0 {
            hi = v;
            lo = v - step;
            while g(lo).0 > 0.0 {
                step *= 4.0;
                lo = v - step;
            }
        } else {
            lo = v;
            hi = v + step;
            while g(hi).0 < 0.0 {
                step *= 4.0;
                hi = v + step;
            }
        }
        for _ in 0..100 {
            let mut next = v - gv / sv;
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            v = next;
            (gv, sv) = g(v);
            if gv > 0.0 {
                hi = v;
            } else {
                lo = v;
            }
            if gv.abs() <= 1e-14 * (1.0 + target.abs()) || hi - lo <= 1e-15 * (1.0 + v.abs()) {
                break;
            }
        }
        v
    }

    /// A consistent initial state at MTU length `l_mt` (m), speed `v_mt` (m/s) and input
    /// `f_env`: activation states at their steady state for `f_env` (`f_int = f_eff = f_env`,
    /// `L_eff = L`, `S`, `Y` at their targets) and, for the compliant tendon, the fibre length
    /// at which the fibre force balances the tendon with the tendon not stretching
    /// (`V_fibre` from the whole MTU speed). Writes `y` (length [`Self::state_dimension`]).
    pub fn initial_state(
        &self,
        t0: f64,
        l_mt: f64,
        v_mt: f64,
        f_env: f64,
        y: &mut [f64],
    ) -> Result<(), VirtualMuscleError> {
        let l0 = self.mtu.optimal_fiber_length;
        let a0 = self.mtu.pennation_angle;
        let l0t = self.mtu.tendon_length_at_f0;
        let fill = |y: &mut [f64], l: f64, v: f64| {
            for (k, pool) in self.composition.pools().iter().enumerate() {
                let lay = &self.layout[k];
                let p = &pool.parameters;
                y[lay.f_int] = f_env;
                y[lay.f_int + 1] = f_env;
                if let Some(i) = lay.l_eff {
                    y[i] = l;
                }
                if let Some(i) = lay.sag {
                    y[i] = activation::sag_target(p, f_env);
                }
                if let Some(i) = lay.yield_ {
                    y[i] = activation::yield_target(p, v);
                }
            }
        };
        let err = |reason| VirtualMuscleError::InitialState {
            muscle: self.mtu.name.clone(),
            t: t0,
            length: l_mt,
            l0t,
            l0,
            reason,
        };
        match self.tendon {
            Tendon::Rigid => {
                let (x, _) = self.rigid_fibre_projection(l_mt);
                let l = self.pennation.fibre_length(a0, x);
                let v = self.pennation.fibre_speed(a0, x, v_mt / l0);
                fill(y, l, v);
                Ok(())
            }
            Tendon::Compliant => {
                // h(L) = F_SE(L_T(L)) − (fibre force at V(L))·cos α, decreasing in L.
                let h = |l: f64, y: &mut [f64]| {
                    let cos = self.cos_alpha(l).max(1e-3);
                    let x = l * cos;
                    let v = self.pennation.fibre_speed(a0, x, v_mt / l0);
                    y[0] = l;
                    fill(y, l, v);
                    let mut afs = [0.0; MAX_POOLS];
                    for k in 0..self.composition.pools().len() {
                        afs[k] = self.pool_af(k, y, l);
                    }
                    let (a, p, _) = self.fibre_force(&self.length_terms(&afs, l), v);
                    let l_t = (l_mt - l0 * x) / l0t;
                    self.series.force(l_t) - (a + p) * cos
                };
                let mut lo = (a0.sin() * 1.001).max(0.05);
                let xs = (l_mt - 0.9 * l0t) / l0;
                if xs <= 0.0 {
                    return Err(err("the musculotendon unit is shorter than 0.9 L0T"));
                }
                let mut hi = self.pennation.fibre_length(a0, xs).max(lo * 1.01);
                if h(lo, y) <= 0.0 {
                    // Even the shortest fibre leaves the tendon slack against the fibre force.
                    return Err(err(
                        "the fibre force exceeds the tendon force at the shortest fibre length",
                    ));
                }
                let mut tries = 0;
                while h(hi, y) > 0.0 {
                    hi *= 1.5;
                    tries += 1;
                    if tries > 60 {
                        return Err(err("no fibre length makes the tendon slack enough"));
                    }
                }
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if h(mid, y) > 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                    if hi - lo < 1e-15 {
                        break;
                    }
                }
                h(0.5 * (lo + hi), y);
                Ok(())
            }
        }
    }
}

/// The negative root of `a2·x² + a1·x + a0` with `a2 ≥ 0 > a0` (the roots have opposite
/// signs; with `a2 = 0` the linear root if negative), without cancellation; NaN when there is
/// none (`a2 = 0 < a1`).
#[inline]
fn negative_root(a2: f64, a1: f64, a0: f64) -> f64 {
    let s = (a1 * a1 - 4.0 * a2 * a0).sqrt();
    if a1 > 0.0 {
        // (−a1 − s)/(2 a2), both terms of one sign.
        if a2 > 0.0 {
            -0.5 * (a1 + s) / a2
        } else {
            f64::NAN
        }
    } else {
        // The same root as 2 a0/(s − a1) (Vieta), s − a1 > 0.
        2.0 * a0 / (s - a1)
    }
}

/// What [`VirtualMuscle::rigid_activation`] returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidInverse {
    /// The activation `Af` the force needs (outside `[0, 1)` when no activation can give it).
    pub activation: f64,
    /// Fibre length, L0.
    pub fibre_length: f64,
    /// Fibre velocity, L0/s (lengthening positive).
    pub fibre_velocity: f64,
    /// The MTU is slack (no longer than its tendon): it transmits no force whatever its
    /// activation, and `activation` is 0.
    pub slack: bool,
}

/// The value kept in `slot` when it was computed from `key`, else `compute()`, kept with
/// `key` (the keys are input bits, so a kept value is the one a fresh computation gives).
#[inline]
fn memoized<K: PartialEq + Copy, V: Copy>(
    slot: &mut Option<(K, V)>,
    key: K,
    compute: impl FnOnce() -> V,
) -> V {
    match *slot {
        Some((k, v)) if k == key => v,
        _ => {
            let v = compute();
            *slot = Some((key, v));
            v
        }
    }
}

/// What depends on the fibre length alone ([`VirtualMuscle::length_parts`]).
#[derive(Clone, Copy, Debug)]
struct LengthParts {
    /// `cos α`, floored at 1e-3.
    cos: f64,
    /// Each pool's FL.
    fl: [f64; MAX_POOLS],
    /// PE1 without its viscous term, F0.
    pe1_elastic: f64,
    /// PE2, F0.
    pe2: f64,
}

/// The parts of a muscle's last evaluation, each with the bits of the inputs it was computed
/// from ([`VirtualMuscle::evaluate_memo`]). Belongs to one muscle.
#[derive(Clone, Debug, Default)]
pub(crate) struct EvaluationMemo {
    /// Fibre length → its [`LengthParts`].
    length: Option<(u64, LengthParts)>,
    /// (MTU length, fibre length) → tendon force.
    tendon: Option<([u64; 2], f64)>,
    /// Each pool's (f_eff, L_eff, S, Y) → Af.
    af: [Option<([u64; 4], f64)>; MAX_POOLS],
}

/// The velocity-independent parts of the fibre force at one fibre length
/// ([`VirtualMuscle::length_terms`]).
struct LengthTerms {
    /// Fibre length, L0.
    l: f64,
    /// Each pool's `w·Af·FL(L)`, F0.
    weight: [f64; MAX_POOLS],
    /// PE1 without its viscous term, F0.
    pe1_elastic: f64,
    /// PE2, F0.
    pe2: f64,
}

/// Most fibre pools a muscle may have (a fixed bound so that evaluations do not allocate).
pub const MAX_POOLS: usize = 8;
