//! A straight segment wrapped over a cylinder, as OpenSim 4.6's `WrapCylinder::wrapLine`
//! defines it (Peter Loan's SIMM algorithm), reimplemented from its description:
//!
//! 1. In the cylinder frame (axis z, centred at the origin), a point inside the radius makes
//!    the wrap `InsideRadius`. Unconstrained (`quadrant all`), only a segment that passes
//!    through the cylinder (closest approach to the axis segment within the radius, inside the
//!    segment) wraps, and then it must (`Mandatory`).
//! 2. With a quadrant (`±x`, `±y`, `±z`): if either end lies on the active side, a segment
//!    through the cylinder is mandatory, one whose ends lie on opposite sides with its closest
//!    approach off the active side wraps, others do not; if neither end is on the active side
//!    the segment wraps anyway.
//! 3. From each end the two tangent lines to the cylinder's circular cross-section give
//!    candidate tangent points; the pair is chosen by the active side (or, unconstrained, as
//!    the pair whose radial directions agree best), and whether the path goes round the far
//!    side and the long way.
//! 4. The tangent points slide along the cylinder's generators to the plane through both ends
//!    and an apex point on the surface, the wrap is dropped when both lie beyond the
//!    cylinder's length, and the surface path is the helix between them, of length
//!    `√((Rθ)² + Δz²)`.
//! 5. When a path has several wraps (`single = false`), OpenSim then slides each tangent point
//!    further, up to 100 times, until the straight part meets the helix's first 2 mm chord
//!    within 0.1°; with one wrap it does not. As in OpenSim 4.6, the chord the second point is
//!    checked against is taken from the already slid first point (README, "Rajagopal 2016").
//!
//! The result is what OpenSim computes, including its approximations: the tangent points are
//! not exactly those of the shortest path, so `−∂L/∂q` of this length is not the moment arm of
//! forces applied along the path (see the README's Rajagopal section).

use super::geometry::{
    closest_point_on_line, closest_points_of_lines, distance_squared_to_line, normalize_or_zero,
    segment_plane_intersection, sign,
};
use super::{WrapResult, WrapStatus};
use crate::model::Quadrant;
use crate::spatial::{Vec3, axis_angle};

/// The axis and its direction: OpenSim's `p0 = (0, 0, −1)`, `dn = (0, 0, 1)`.
const P0: Vec3 = Vec3::new(0.0, 0.0, -1.0);
const DN: Vec3 = Vec3::new(0.0, 0.0, 1.0);
/// Tangency tolerance of the multi-wrap refinement: 0.1°.
const TANGENCY: f64 = 0.1 * std::f64::consts::PI / 180.0;
/// Surface chord OpenSim samples the helix with, m.
const CHORD: f64 = 0.002;
/// Most refinement passes.
const MAX_ITERATIONS: usize = 100;

/// The two tangent-point candidates from `p` (outside the radius), and the foot of `p` on the
/// axis with its distance.
fn tangent_candidates(p: &Vec3, radius: f64) -> (Vec3, Vec3, Vec3, f64) {
    let (foot, _) = closest_point_on_line(p, &P0, &DN);
    let (radial, dist) = normalize_or_zero(p - foot);
    let sin_theta = radius / dist;
    let along = radius * sin_theta;
    let base = foot + radial * along;
    let across = (radius * radius - along * along).sqrt();
    let side = DN.cross(&radial);
    (base + side * across, base - side * across, foot, dist)
}

/// Wraps the segment `p1 p2` (cylinder frame) over a cylinder of `radius` and `length`.
pub(crate) fn wrap_cylinder(
    radius: f64,
    length: f64,
    quadrant: Quadrant,
    p1: &Vec3,
    p2: &Vec3,
    single: bool,
) -> (WrapStatus, Option<WrapResult>) {
    let r2 = radius * radius;
    if distance_squared_to_line(p1, &P0, &DN) < r2 || distance_squared_to_line(p2, &P0, &DN) < r2 {
        return (WrapStatus::InsideRadius, None);
    }
    let constrained = quadrant.sign != 0;
    let axis = quadrant.axis;
    let on = |x: &Vec3| sign(x[axis]) == quadrant.sign;
    let half = 0.5 * length;
    // Closest approach of the segment to the cylinder's axis segment.
    let near = closest_points_of_lines(
        p1,
        p2,
        &Vec3::new(0.0, 0.0, -half),
        &Vec3::new(0.0, 0.0, half),
    );
    let through =
        near.is_some_and(|(a, s, b, _)| (a - b).norm_squared() < r2 && s > 0.0 && s < 1.0);
    let near12 = near.map_or(Vec3::repeat(f64::NAN), |(a, ..)| a);
    let mut status = WrapStatus::Wrapped;
    if !constrained {
        if !through {
            return (WrapStatus::NoWrap, None);
        }
        status = WrapStatus::Mandatory;
    }
    let (r1a, r1b, p11, p11_dist) = tangent_candidates(p1, radius);
    let (r2a, r2b, p22, p22_dist) = tangent_candidates(p2, radius);
    let (mut t1, mut t2);
    let mut far_side = false;
    let mut long_wrap = false;
    if constrained {
        if on(p1) || on(p2) {
            if through {
                status = WrapStatus::Mandatory;
            } else if sign(p1[axis]) != sign(p2[axis]) && sign(near12[axis]) != quadrant.sign {
                status = WrapStatus::Wrapped;
            } else {
                return (WrapStatus::NoWrap, None);
            }
        }
        let angle = |a: Vec3, b: Vec3| (a.dot(&b) / (a.norm() * b.norm())).acos();
        let alpha = angle(r1a - p11, r2b - p22);
        let beta = angle(r1b - p11, r2a - p22);
        // "A" pairs r1a with r2b, "B" pairs r1b with r2a; each has its own far-side rule.
        let pick_a = |far: bool| (r1a, r2b, far);
        let pick_b = |far: bool| (r1b, r2a, far);
        let (a, b, f) = match (on(&r1a), on(&r1b)) {
            (true, true) if on(&r2a) => pick_b(alpha <= beta),
            (true, true) => pick_a(alpha > beta),
            (true, false) => pick_a(alpha > beta),
            (false, true) => pick_b(alpha <= beta),
            (false, false) if on(&r2a) => pick_b(alpha <= beta),
            (false, false) if on(&r2b) => pick_a(alpha > beta),
            (false, false) if alpha > beta => pick_a(true),
            (false, false) => pick_b(true),
        };
        t1 = a;
        t2 = b;
        far_side = f;
        let sum_musc = (t1 - p1) + (t2 - p2);
        let sum_r = (t1 - p11) + (t2 - p22);
        long_wrap = sum_r.dot(&sum_musc) < 0.0;
    } else {
        let u1a = normalize_or_zero(r1a - p11).0;
        let u1b = normalize_or_zero(r1b - p11).0;
        let u2a = normalize_or_zero(r2a - p22).0;
        let u2b = normalize_or_zero(r2b - p22).0;
        let (d1, d2, d3, d4) = (u1a.dot(&u2a), u1a.dot(&u2b), u1b.dot(&u2a), u1b.dot(&u2b));
        (t1, t2) = if d1 > d2 && d1 > d3 && d1 > d4 {
            (r1a, r2a)
        } else if d2 > d3 && d2 > d4 {
            (r1a, r2b)
        } else if d3 > d4 {
            (r1b, r2a)
        } else {
            (r1b, r2b)
        };
    }
    // The apex: on the surface, under the point of the segment that divides it in the ratio of
    // the ends' distances to the axis, on the near or the far side.
    let mpt = p1 + (p2 - p1) * (p11_dist / (p11_dist + p22_dist));
    let (axispt, _) = closest_point_on_line(&mpt, &P0, &DN);
    let l1 = normalize_or_zero(p1 - axispt).0;
    let l2 = normalize_or_zero(p2 - axispt).0;
    let normal = normalize_or_zero(l1.cross(&l2)).0;
    let apex1 = axispt + normalize_or_zero(DN.cross(&normal)).0 * radius;
    let apex2 = axispt + normalize_or_zero(normal.cross(&DN)).0 * radius;
    let closer1 = (mpt - apex1).norm_squared() < (mpt - apex2).norm_squared();
    let apex = if closer1 != far_side { apex1 } else { apex2 };
    // Slide the tangent points along their generators to the plane (p1, p2, apex).
    let u = normalize_or_zero(p1 - apex).0;
    let v = normalize_or_zero(p2 - apex).0;
    let plane = normalize_or_zero(u.cross(&v)).0;
    let d = -p1.dot(&plane);
    if let Some(x) = segment_plane_intersection(&(t1 - DN * 10.0), &(t1 + DN * 10.0), &plane, d) {
        // OpenSim passes p22 as the line's direction here; p22 lies on the axis, so this is
        // the axis itself (or, for p22 at the origin, the point p11).
        let (foot, _) = closest_point_on_line(&x, &p11, &p22);
        if (foot - p22).norm_squared() < (p11 - p22).norm_squared() {
            t1 = x;
        }
    }
    if let Some(x) = segment_plane_intersection(&(t2 - DN * 10.0), &(t2 + DN * 10.0), &plane, d) {
        let (foot, _) = closest_point_on_line(&x, &p22, &p11);
        if (foot - p11).norm_squared() < (p22 - p11).norm_squared() {
            t2 = x;
        }
    }
    let outside = |t: &Vec3| t.z < -half || t.z > half;
    if outside(&t1) && outside(&t2) {
        return (WrapStatus::NoWrap, None);
    }
    let length = spiral(radius, p1, p2, &mut t1, &mut t2, long_wrap, single);
    (
        status,
        Some(WrapResult {
            r1: t1,
            r2: t2,
            length,
        }),
    )
}

/// The helix from `t1` to `t2` the long way round when `far`: its length, after OpenSim's
/// tangency refinement of `t1`, `t2` for multi-wrap paths.
///
/// As OpenSim 4.6 does it: the angle is signed about the axis (`atan2`), the helix's sample
/// points are `t1` rotated about the axis and shifted along it, and the sample near `t2` is taken
/// after `t1` has been slid, from the slid `t1` (with the pass's angle and axial distance).
fn spiral(
    radius: f64,
    p1: &Vec3,
    p2: &Vec3,
    t1: &mut Vec3,
    t2: &mut Vec3,
    far: bool,
    single: bool,
) -> f64 {
    let sense = if far { -1.0 } else { 1.0 };
    let mut iterations = 0;
    loop {
        let (a1, _) = closest_point_on_line(t1, &P0, &DN);
        let (a2, _) = closest_point_on_line(t2, &P0, &DN);
        let axial = (a2 - a1).dot(&DN);
        let uu = *t1 - a1;
        let vv = *t2 - a2;
        let mut theta = uu.cross(&vv).dot(&DN).atan2(uu.dot(&vv));
        if far {
            theta = 2.0 * std::f64::consts::PI - theta;
        }
        let length = ((radius * theta).powi(2) + axial * axial).sqrt();
        if single {
            return length;
        }
        let segments = ((length / CHORD) as usize).max(1);
        if segments < 2 || iterations >= MAX_ITERATIONS {
            return length;
        }
        let point =
            |from: &Vec3, t: f64| axis_angle(&DN, sense * t * theta) * from + DN * (t * axial);
        let step = 1.0 / segments as f64;
        let moved1 = adjust_tangent_point(p1, t1, &point(t1, step));
        let moved2 = adjust_tangent_point(p2, t2, &point(t1, 1.0 - step));
        if !(moved1 || moved2) {
            return length;
        }
        iterations += 1;
    }
}

/// Slides tangent point `r` along the generator when the straight line `p → r` and the chord
/// `r → w` differ in their angle to the axis by more than 0.1°; returns whether it moved.
fn adjust_tangent_point(p: &Vec3, r: &mut Vec3, w: &Vec3) -> bool {
    let pr = normalize_or_zero(*r - p).0;
    let rw = normalize_or_zero(w - *r).0;
    let alpha = pr.dot(&DN).clamp(-1.0, 1.0).acos();
    let omega = rw.dot(&DN).clamp(-1.0, 1.0).acos();
    if (alpha - omega).abs() <= TANGENCY {
        return false;
    }
    let (pa, _) = closest_point_on_line(p, r, &DN);
    let (wa, _) = closest_point_on_line(w, r, &DN);
    if let Some((_, _, x, _)) = closest_points_of_lines(p, w, &pa, &wa) {
        *r += (x - *r) * 1.5;
    }
    true
}
