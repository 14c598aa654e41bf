//! The EMG chain on synthetic signals: a modulated burst's envelope has the amplitude and phase
//! of the filters' known responses; the delay shifts by exactly d.

use recruit::emg::{EmgProcessing, Normalisation, Pass, highpass, response};
use recruit::motion::Butterworth;
use std::f64::consts::PI;

const FS: f64 = 2000.0;
/// Not a divisor of the sampling rate: at 100 Hz (20 samples a period, one of them on each zero
/// crossing) the sampled rectified sine averages cot(π/20)/10 = 0.6314, not 2/π = 0.6366 (its
/// 20th harmonic aliases onto DC), which is 0.8 % below the continuous-time value this test
/// derives. At 110 Hz the sample phases cycle through 200 equally spaced values every 0.1 s and
/// the sampled mean is 2/π to 3e-5.
const CARRIER: f64 = 110.0;
const FM: f64 = 2.0;
const DEPTH: f64 = 0.5;

/// A 110 Hz carrier amplitude-modulated at 2 Hz: x = (1 + 0.5 sin 2π·2t) sin 2π·110t.
fn burst(n: usize) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..n).map(|k| k as f64 / FS).collect();
    let x = t
        .iter()
        .map(|t| (1.0 + DEPTH * (2.0 * PI * FM * t).sin()) * (2.0 * PI * CARRIER * t).sin())
        .collect();
    (t, x)
}

/// Mean, in-phase and quadrature parts of `y` at `f` over samples `a..b` (a whole number of
/// periods): y ≈ m + p sin ωt + q cos ωt.
fn project(t: &[f64], y: &[f64], a: usize, b: usize, f: f64) -> (f64, f64, f64) {
    let n = (b - a) as f64;
    let m = y[a..b].iter().sum::<f64>() / n;
    let (mut p, mut q) = (0.0, 0.0);
    for k in a..b {
        let w = 2.0 * PI * f * t[k];
        p += 2.0 * (y[k] - m) * w.sin() / n;
        q += 2.0 * (y[k] - m) * w.cos() / n;
    }
    (m, p, q)
}

fn magnitude_phase((re, im): (f64, f64)) -> (f64, f64) {
    ((re * re + im * im).sqrt(), im.atan2(re))
}

#[test]
fn envelope_amplitude_and_phase_follow_the_filter_response() {
    let n = 8000; // 4 s: 8 modulation periods
    let (t, x) = burst(n);
    let dt = 1.0 / FS;
    // Mean of |sin| = 2/π: the envelope of the rectified burst is (2/π)(1 + 0.5 sin ωt) before
    // the filters act on the 2 Hz modulation.
    for pass in [Pass::ZeroLag, Pass::Causal] {
        let p = EmgProcessing {
            pass,
            normalisation: Normalisation::None,
            ..Default::default()
        };
        let c = p.process("synthetic", "burst", "X", &t, &x).unwrap();
        let hp = highpass(2, 30.0, dt);
        let lp = Butterworth::lowpass(2, 6.0, dt).unwrap();
        // The high-pass acts on the carrier and its sidebands at 110 ∓ 2 Hz: the envelope keeps
        // the carrier's gain g0, its modulation is scaled by (g₊ + g₋)/(2 g0) and delayed by
        // (φ₊ − φ₋)/2; then the envelope low-pass acts on the 2 Hz modulation.
        let (g0, _) = magnitude_phase(response(&hp, CARRIER, dt));
        let (gm, phm) = magnitude_phase(response(&hp, CARRIER - FM, dt));
        let (gp, php) = magnitude_phase(response(&hp, CARRIER + FM, dt));
        let (g_lp, ph_lp) = magnitude_phase(response(&lp, FM, dt));
        let (g_dc, _) = magnitude_phase(response(&lp, 0.0, dt));
        let (carrier_gain, gain, phase, dc) = match pass {
            Pass::ZeroLag => (
                g0 * g0,
                g_lp * g_lp * (gp * gp + gm * gm) / (2.0 * g0 * g0),
                0.0,
                g_dc * g_dc,
            ),
            Pass::Causal => (
                g0,
                g_lp * (gp + gm) / (2.0 * g0),
                ph_lp + 0.5 * (php - phm),
                g_dc,
            ),
        };
        // Skip the first and last second (start-up transients), keep 2 whole periods.
        let (a, b) = (2000, 6000);
        let (m, ps, qc) = project(&t, &c.envelope, a, b, FM);
        let amp = (ps * ps + qc * qc).sqrt();
        let lag = qc.atan2(ps); // y ∝ sin(ωt + φ): φ = atan2(q, p)
        let want_mean = 2.0 / PI * carrier_gain * dc;
        let want_amp = 2.0 / PI * carrier_gain * DEPTH * gain;
        assert!(
            (m / want_mean - 1.0).abs() < 2e-3,
            "{pass:?}: mean {m} vs {want_mean}"
        );
        assert!(
            (amp / want_amp - 1.0).abs() < 3e-3,
            "{pass:?}: amplitude {amp} vs {want_amp}"
        );
        assert!(
            (lag - phase).abs() < 3e-3,
            "{pass:?}: phase {lag} vs {phase}"
        );
        if pass == Pass::Causal {
            // The causal envelope lags by a measurable amount (≈ 0.3 rad at 2 Hz).
            assert!(phase < -0.2, "{phase}");
        }
    }
}

#[test]
fn delay_shifts_by_exactly_d() {
    let (t, x) = burst(4000);
    let p = EmgProcessing::default();
    let c = p.process("synthetic", "burst", "X", &t, &x).unwrap();
    let times: Vec<f64> = (0..500).map(|k| 0.6 + k as f64 * 1e-3).collect();
    let base = c.resample("burst", "window", &times, 0.0).unwrap();
    // A whole number of samples (37 ms = 74 samples at 2 kHz): exact.
    let d = 0.037;
    let delayed = c.resample("burst", "window", &times, d).unwrap();
    let shifted: Vec<f64> = times.iter().map(|t| t - d).collect();
    let direct = c.resample("burst", "window", &shifted, 0.0).unwrap();
    assert_eq!(delayed, direct);
    // On the 1 kHz base, 37 samples later the undelayed curve equals the delayed one.
    for k in 37..500 {
        assert_eq!(delayed[k], base[k - 37], "sample {k}");
    }
}

#[test]
fn peak_normalisation_gives_peak_one_and_mvc_divides() {
    let (t, x) = burst(4000);
    let c = EmgProcessing::default()
        .process("s", "burst", "X", &t, &x)
        .unwrap();
    let peak = c.envelope.iter().copied().fold(0.0, f64::max);
    assert!((peak - 1.0).abs() < 1e-15);
    let mvc = EmgProcessing {
        normalisation: Normalisation::Mvc([("X".to_string(), 0.25)].into()),
        ..Default::default()
    }
    .process("s", "burst", "X", &t, &x)
    .unwrap();
    for (a, b) in mvc.envelope.iter().zip(&c.envelope) {
        assert!((a * 0.25 - b * c.scale).abs() < 1e-12);
    }
}
