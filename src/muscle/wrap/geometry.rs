//! Small line and point constructions the wrap algorithms share, with the conventions of
//! OpenSim's `WrapMath` (parameters in units of the given direction's length, normalisation to
//! zero for a zero vector), so that results agree with OpenSim to rounding.

use crate::spatial::Vec3;

/// `v/|v|` and `|v|`; the zero vector for `|v| = 0`.
#[inline]
pub(crate) fn normalize_or_zero(v: Vec3) -> (Vec3, f64) {
    let n = v.norm();
    if n > 0.0 {
        (v / n, n)
    } else {
        (Vec3::zeros(), 0.0)
    }
}

/// Closest point to `p` on the line through `a` with direction `d` (any length), and its
/// parameter `t` with `closest = a + t·d`.
#[inline]
pub(crate) fn closest_point_on_line(p: &Vec3, a: &Vec3, d: &Vec3) -> (Vec3, f64) {
    let (u, mag) = normalize_or_zero(p - a);
    let (dir, mag2) = normalize_or_zero(*d);
    let t = u.dot(&dir) * mag;
    (a + dir * t, if mag2 > 0.0 { t / mag2 } else { 0.0 })
}

/// Squared distance from `p` to the line through `a` with direction `d`.
#[inline]
pub(crate) fn distance_squared_to_line(p: &Vec3, a: &Vec3, d: &Vec3) -> f64 {
    (p - closest_point_on_line(p, a, d).0).norm_squared()
}

/// The mutually closest points of the lines `p1 p2` and `p3 p4`: `(on 12, s, on 34, t)` with
/// `s`, `t` the fractions along `p1→p2` and `p3→p4`. `None` for (nearly) parallel lines
/// (`|d₁ × d₂|² ≤ 1e-5` with unit directions, OpenSim's tolerance).
#[inline]
pub(crate) fn closest_points_of_lines(
    p1: &Vec3,
    p2: &Vec3,
    p3: &Vec3,
    p4: &Vec3,
) -> Option<(Vec3, f64, Vec3, f64)> {
    let (d1, mag1) = normalize_or_zero(p2 - p1);
    let (d2, mag2) = normalize_or_zero(p4 - p3);
    let c = d1.cross(&d2);
    let denom = c.norm_squared();
    if denom.abs() <= 1e-5 {
        return None;
    }
    let w = p3 - p1;
    // Determinants of the rows [w; dᵢ; c] (Cramer's rule for the closest-approach equations).
    let det = |d: &Vec3| w.dot(&d.cross(&c));
    let t = det(&d1) / denom;
    let s = det(&d2) / denom;
    Some((p1 + d1 * s, s / mag1, p3 + d2 * t, t / mag2))
}

/// Intersection of the segment `a b` with the plane `n·x + d = 0`, if it lies within the
/// segment (with OpenSim's 1e-5 tolerance on the fraction and on `n·(b − a)`).
#[inline]
pub(crate) fn segment_plane_intersection(a: &Vec3, b: &Vec3, n: &Vec3, d: f64) -> Option<Vec3> {
    let v = b - a;
    let dot = v.dot(n);
    if dot.abs() < 1e-5 {
        return None;
    }
    let t = (-d - n.dot(a)) / dot;
    if !(-1e-5..=1.0 + 1e-5).contains(&t) {
        return None;
    }
    Some(a + v * t)
}

/// OpenSim's `DSIGN`: +1 for `x ≥ 0`, else −1.
#[inline]
pub(crate) fn sign(x: f64) -> i8 {
    if x >= 0.0 { 1 } else { -1 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_points_of_skew_lines() {
        let (a, s, b, t) = closest_points_of_lines(
            &Vec3::new(-1.0, 0.0, 0.0),
            &Vec3::new(1.0, 0.0, 0.0),
            &Vec3::new(0.5, -1.0, 2.0),
            &Vec3::new(0.5, 3.0, 2.0),
        )
        .unwrap();
        assert!((a - Vec3::new(0.5, 0.0, 0.0)).norm() < 1e-15);
        assert!((b - Vec3::new(0.5, 0.0, 2.0)).norm() < 1e-15);
        assert!((s - 0.75).abs() < 1e-15 && (t - 0.25).abs() < 1e-15);
    }
}
