//! Error metrics of a recorded replay against its reference: RMS and largest joint-angle
//! error per free coordinate, and the first times the error exceeds 1° and 5°.

use super::engine::{ErrorMetrics, ONE_DEGREE};
use nalgebra::DMatrix;

/// The first times the largest error over the free coordinates exceeds 1° and 5°, from a
/// record (`times`; `q`, `q_ref`: times × free), linear between records; for replays that do
/// not locate the crossings as events (the muscle-driven replay).
pub(crate) fn crossings_from_records(
    times: &[f64],
    q: &DMatrix<f64>,
    q_ref: &DMatrix<f64>,
) -> [Option<f64>; 2] {
    let err = |r: usize| {
        (0..q.ncols())
            .map(|k| (q[(r, k)] - q_ref[(r, k)]).abs())
            .fold(0.0f64, f64::max)
    };
    let mut crossings = [None, None];
    for (c, level) in [ONE_DEGREE, 5.0 * ONE_DEGREE].into_iter().enumerate() {
        let mut prev: Option<f64> = None;
        for (r, &t) in times.iter().enumerate() {
            let e = err(r);
            if e > level {
                crossings[c] = Some(match prev {
                    None => t,
                    Some(p) => {
                        let w = ((level - p) / (e - p)).clamp(0.0, 1.0);
                        times[r - 1] + w * (t - times[r - 1])
                    }
                });
                break;
            }
            prev = Some(e);
        }
    }
    crossings
}

/// Error metrics of a recorded replay (`q`, `q_ref`: times × free). `crossings` are the
/// 1° and 5° times (`None`: not crossed).
pub(crate) fn error_metrics(
    q: &DMatrix<f64>,
    q_ref: &DMatrix<f64>,
    crossings: &mut [Option<f64>; 2],
) -> ErrorMetrics {
    let (nr, nf) = (q.nrows(), q.ncols());
    let mut rms = vec![0.0; nf];
    let mut max = vec![0.0f64; nf];
    for r in 0..nr {
        for k in 0..nf {
            let e = (q[(r, k)] - q_ref[(r, k)]).abs();
            rms[k] += e * e;
            max[k] = max[k].max(e);
        }
    }
    let total: f64 = rms.iter().sum();
    let rms_all = if nr * nf > 0 {
        (total / (nr * nf) as f64).sqrt()
    } else {
        0.0
    };
    rms.iter_mut()
        .for_each(|v| *v = (*v / nr.max(1) as f64).sqrt());
    let max_all = max.iter().copied().fold(0.0, f64::max);
    ErrorMetrics {
        rms: rms_all,
        max: max_all,
        rms_per_coordinate: rms,
        max_per_coordinate: max,
        time_to_1deg: crossings[0],
        time_to_5deg: crossings[1],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn crossings_from_records_interpolate_the_largest_error() {
        // Two free coordinates; the second's error grows 1° per 10 ms from t = 0.
        let times: Vec<f64> = (0..=10).map(|k| k as f64 * 0.01).collect();
        let q_ref = DMatrix::zeros(11, 2);
        let q = DMatrix::from_fn(11, 2, |r, k| {
            if k == 1 {
                -(r as f64) * ONE_DEGREE
            } else {
                0.5 * ONE_DEGREE
            }
        });
        let [one, five] = crossings_from_records(&times, &q, &q_ref);
        // The error is exactly 1° at t = 0.01 (not above it) and 2° at 0.02: linear between the
        // two records it reaches the level at 0.01; likewise 5° at 0.05.
        assert!((one.unwrap() - 0.01).abs() < 1e-12, "{one:?}");
        assert!((five.unwrap() - 0.05).abs() < 1e-12, "{five:?}");
        // Never above 5° over the first four records; above 0.5° from the first.
        let short =
            crossings_from_records(&times[..5], &q.rows(0, 5).into(), &q_ref.rows(0, 5).into());
        assert!(short[1].is_none());
        let offset = DMatrix::from_element(3, 1, 2.0 * ONE_DEGREE);
        let at_start = crossings_from_records(&times[..3], &offset, &DMatrix::zeros(3, 1));
        assert_eq!(at_start[0], Some(0.0));
    }
}
