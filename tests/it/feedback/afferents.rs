//! Each afferent's state-space realisation, driven by sinusoids and integrated, has the gain and
//! phase of the proper transfer function it realises (0.1 %, 0.1°, 0.1–100 Hz) and of the seed's
//! printed form below a tenth of the lowest added pole (1 %, 1°).

use nalgebra::{DMatrix, DVector};
use recruit::feedback::{ChenPoppele, HoukSimon, IaPowerLaw, LinearAfferent, PoppeleBouwman};
use recruit::replay::integrator::{Dopri5, Dopri5Settings, Span, StepView};

/// Gain and phase (rad) of the simulated steady state at `omega`: the cascade is integrated
/// from rest under `u = sin ωt` (rtol 1e-10), and the output after `t_s` is fitted by least
/// squares to `a·sin ωt + b·cos ωt + Σ c_p·e^{−p(t − t_s)}` over the poles not yet decayed at
/// `t_s` (the exact form of the response of a linear system with distinct slow poles).
fn simulated_gain_phase(aff: &LinearAfferent, omega: f64) -> (f64, f64) {
    let cascade = &aff.realisation;
    let n = cascade.order();
    let period = 2.0 * std::f64::consts::PI / omega;
    let t_s = 0.2f64.max(period);
    let window = (10.0 * period).max(40.0);
    let per_period = 16usize;
    let count = ((window / period).ceil() as usize) * per_period;
    let times: Vec<f64> = (0..count)
        .map(|j| t_s + (j as f64 + 0.5) * period / per_period as f64)
        .collect();
    let t_end = times[count - 1] + 1e-3 * period;
    let mut settings = Dopri5Settings::with_tolerances(1e-10, 1e-12);
    settings.max_steps = 10_000_000;
    let mut integ = Dopri5::new(n, settings).unwrap();
    let mut x = vec![0.0; n];
    let mut states = vec![f64::NAN; count * n];
    {
        let mut sampler =
            recruit::replay::integrator::GridSampler::new(&times, n, &mut states).unwrap();
        let mut hook = |v: &StepView<'_>| sampler.on_step(v);
        let mut sys = |t: f64, x: &[f64], dx: &mut [f64]| {
            cascade.derivative(x, (omega * t).sin(), dx);
        };
        integ
            .integrate(
                &mut sys,
                Span::new(0.0, t_end),
                &mut x,
                &mut [],
                Some(&mut hook),
            )
            .unwrap();
    }
    let mut poles: Vec<f64> = cascade
        .sections
        .iter()
        .map(|s| s.pole)
        .filter(|p| p * t_s < 36.0)
        .collect();
    poles.dedup();
    let cols = 2 + poles.len();
    let mut a = DMatrix::zeros(count, cols);
    let mut b = DVector::zeros(count);
    for (j, &t) in times.iter().enumerate() {
        let u = (omega * t).sin();
        b[j] = cascade.output(&states[j * n..(j + 1) * n], u);
        a[(j, 0)] = u;
        a[(j, 1)] = (omega * t).cos();
        for (c, p) in poles.iter().enumerate() {
            a[(j, 2 + c)] = (-p * (t - t_s)).exp();
        }
    }
    let coef = a.svd(true, true).solve(&b, 1e-13).unwrap();
    let (sa, sb) = (coef[0], coef[1]);
    (sa.hypot(sb), sb.atan2(sa))
}

fn phase_difference_deg(a: f64, b: f64) -> f64 {
    let d = (a - b).to_degrees();
    (d + 180.0).rem_euclid(360.0) - 180.0
}

fn frequencies_hz() -> Vec<f64> {
    // 0.1 to 100 Hz, four per decade.
    (0..=12).map(|k| 0.1 * 10f64.powf(k as f64 / 4.0)).collect()
}

fn check(aff: &LinearAfferent, name: &str) {
    let realised = aff.realisation.transfer_function();
    assert!(realised.is_proper(), "{name}: realised TF must be proper");
    let seed_limit = aff.rolloff.map_or(f64::INFINITY, |r| r.pole / 10.0);
    let mut seed_checked = 0;
    for f in frequencies_hz() {
        let omega = 2.0 * std::f64::consts::PI * f;
        let (g, ph) = simulated_gain_phase(aff, omega);
        let (g_ref, ph_ref) = realised.gain_phase(omega);
        let gain_err = (g / g_ref - 1.0).abs();
        let phase_err = phase_difference_deg(ph, ph_ref).abs();
        assert!(
            gain_err < 1e-3 && phase_err < 0.1,
            "{name} at {f:.3} Hz: simulated gain {g:.6e} vs realised {g_ref:.6e} ({gain_err:.2e}), \
             phase {:.4}° vs {:.4}° ({phase_err:.2e}°)",
            ph.to_degrees(),
            ph_ref.to_degrees()
        );
        if omega <= seed_limit {
            let (gs, phs) = aff.printed.gain_phase(omega);
            let gain_err = (g / gs - 1.0).abs();
            let phase_err = phase_difference_deg(ph, phs).abs();
            assert!(
                gain_err < 1e-2 && phase_err < 1.0,
                "{name} at {f:.3} Hz: simulated gain {g:.6e} vs printed {gs:.6e} ({gain_err:.2e}), \
                 phase {:.3}° vs {:.3}°",
                ph.to_degrees(),
                phs.to_degrees()
            );
            seed_checked += 1;
        }
    }
    assert!(
        seed_checked >= 5,
        "{name}: only {seed_checked} frequencies below the limit"
    );
}

#[test]
fn chen_poppele_ia_realisation_matches_its_transfer_functions() {
    check(
        &ChenPoppele::default().build().unwrap(),
        "Ia (Chen & Poppele)",
    );
    let small = ChenPoppele {
        small_signal: true,
        ..ChenPoppele::default()
    };
    check(&small.build().unwrap(), "Ia small-signal");
}

#[test]
fn poppele_bouwman_ii_realisation_matches_its_transfer_functions() {
    check(
        &PoppeleBouwman::default().build().unwrap(),
        "II (Poppele & Bouwman)",
    );
}

#[test]
fn houk_simon_ib_realisation_matches_its_transfer_function() {
    let ib = HoukSimon::default().build().unwrap();
    assert!(ib.rolloff.is_none(), "eq. 3.10 is proper as printed");
    let realised = ib.realisation.transfer_function();
    for omega in [0.0, 1.0, 30.0, 600.0] {
        assert!((realised.response(omega) - ib.printed.response(omega)).norm() < 1e-12 * 200.0);
    }
    check(&ib, "Ib (Houk & Simon)");
}

#[test]
fn default_gains_match_the_power_law_sensitivities() {
    // Chen & Poppele's plateau gain (0.04 ≪ ω ≪ 0.4 rad/s) ≈ 2 imp/s per mm, the power law's.
    let ia = ChenPoppele::default().build().unwrap();
    let (g, _) = ia.printed.gain_phase(0.126);
    assert!(
        (g / 2000.0 - 1.0).abs() < 0.15,
        "Ia plateau gain {g} imp/s per m"
    );
    // Poppele & Bouwman's DC gain = Prochazka's 13.5 imp/s per mm.
    let ii = PoppeleBouwman::default().build().unwrap();
    assert!((ii.printed.dc_gain() - 13_500.0).abs() < 1e-9);
    // Houk & Simon: DC 0.2432·K.
    let ib = HoukSimon::default().build().unwrap();
    assert!((ib.printed.dc_gain() / 200.0 - 0.24324).abs() < 1e-4);
}

/// The power law answers a ramp-and-hold stretch (6 mm at 60 mm/s, then hold) with a burst
/// dominated by velocity and a hold rate that grows with length.
#[test]
fn ia_power_law_ramp_and_hold() {
    let ia = IaPowerLaw::default();
    let ramp_v = 0.060; // m/s
    let ramp_end = 0.1; // s
    let stretch = |t: f64, amplitude: f64| {
        let v = amplitude / ramp_end;
        if t < 0.0 {
            (0.0, 0.0)
        } else if t < ramp_end {
            (v * t, v)
        } else {
            (amplitude, 0.0)
        }
    };
    let rate = |t: f64, a: f64| {
        let (d, v) = stretch(t, a);
        ia.rate(d, v, 0.0)
    };
    // Before: the mean rate.
    assert!((rate(-0.01, 0.006) - 50.0).abs() < 1e-12);
    // The burst: 50 + 2·d + 4.3·60^0.6 = 50 + 2·d + 50.16 → 100.16 at the ramp's start, 112.16
    // at its end (d = 6 mm).
    let v_term = 4.3 * 60f64.powf(0.6);
    assert!((v_term - 50.16).abs() < 0.01, "{v_term}");
    assert!((rate(1e-9, 0.006) - 100.16).abs() < 0.01);
    let peak = rate(ramp_end - 1e-9, 0.006);
    assert!((peak - 112.16).abs() < 0.01, "{peak}");
    // The hold: 50 + 2·6 = 62 imp/s, and 74 imp/s for a 12 mm stretch at the same velocity.
    let hold6 = rate(0.5, 0.006);
    assert!((hold6 - 62.0).abs() < 1e-9, "{hold6}");
    let hold12 = rate(0.5, 0.012);
    assert!((hold12 - 74.0).abs() < 1e-9, "{hold12}");
    // Velocity-dominated: the drop at the end of the ramp (the velocity term) is four times
    // the length term's rise over the ramp.
    let drop = peak - hold6;
    let length_rise = hold6 - 50.0;
    assert!(
        drop > 4.0 * length_rise,
        "drop {drop}, length rise {length_rise}"
    );
    // Sublinear in velocity: doubling the velocity raises the velocity term by 2^0.6 = 1.516.
    let fast = ia.rate(0.0, 2.0 * ramp_v, 0.0) - 50.0;
    let slow = ia.rate(0.0, ramp_v, 0.0) - 50.0;
    assert!((fast / slow - 2f64.powf(0.6)).abs() < 1e-12);
    // Shortening silences it: 50 − 4.3·(200 mm/s)^0.6 = 50 − 103.5 < 0 → clipped to 0.
    assert_eq!(ia.rate(0.0, -0.2, 0.0), 0.0);
}
