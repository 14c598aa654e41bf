//! Straight-line muscle paths through ordered points: musculotendon length, lengthening speed
//! and moment arms `r = −∂L/∂q`, computed analytically from the point Jacobians.
//!
//! A path is the polyline through its *active* points: fixed points always, conditional points
//! while their coordinate lies in its range (inclusive, as OpenSim), moving points with their
//! location given by functions of coordinates. With unit vectors `eₖ` along each segment,
//! `∂L/∂qⱼ = Σₖ eₖ · (∂xₖ₊₁/∂qⱼ − ∂xₖ/∂qⱼ)`; a moving point adds `R_body ∂loc/∂qⱼ` to its own
//! Jacobian. The speed is `L̇ = Σⱼ ∂L/∂qⱼ uⱼ = −r · u`.
//!
//! A muscle with path wraps ([`crate::muscle::wrap`]) has OpenSim's wrapped length, and its
//! moment arms are `−∂L/∂q` of that length by central differences (step
//! [`WRAP_DIFFERENCE_STEP`], over the coordinates that move its points or its surfaces): OpenSim's
//! tangent points are not exactly those of the shortest path, so the analytic formula for a
//! geodesic would not be the derivative of this length.
//!
//! With coordinate couplers, [`muscle_geometry`] reports moment arms about the independent
//! coordinates: `r_i + f'(q_i) r_d` in the independent coordinate's row and 0 in the dependent
//! one's (the patella's motion is part of the knee's moment arm).
//!
//! A coordinate that moves every body of a path (its points' and its wrap surfaces') moves the
//! whole path rigidly, so the length does not depend on it: [`muscle_geometry`] reports an
//! exact 0 there (unless a moving or conditional point depends on that coordinate), where the
//! formula would leave rounding (~1e-17 m) and the differences ~1e-10 m. Exact zeros keep the
//! structure of `C` sparse, so recruitment splits a full-body model into its legs (a muscle
//! from the pelvis to the femur does not act on the pelvis coordinates).

use crate::dynamics::{ExternalLoad, Workspace, body_poses};
use crate::model::{Model, Muscle, PathPoint, PathPointKind};
use crate::muscle::wrap::{WrappedPath, wrapped_path};
use crate::spatial::Vec3;
use nalgebra::DMatrix;

/// Scratch for path evaluation (sized for a model; no allocation per call).
#[derive(Clone, Debug)]
pub struct PathWorkspace {
    /// Active point positions in ground.
    points: Vec<Vec3>,
    /// Bodies of the active points.
    bodies: Vec<usize>,
    /// Path-point index of each active point.
    indices: Vec<usize>,
    /// Point Jacobians, `jacobians[k * nv + j] = ∂x_k/∂q_j`.
    jacobians: Vec<Vec3>,
    nv: usize,
    /// Wrapped-path scratch.
    pub(crate) wrapped: WrappedPath,
    /// Per muscle with wraps: the coordinates its length depends on (sorted) and whose moment
    /// arms are computed; empty otherwise.
    wrap_support: Vec<Vec<usize>>,
    /// Per muscle with wraps: coordinates its length depends on whose moment arms were not
    /// asked for ([`PathWorkspace::for_coordinates`]; reported as NaN).
    skipped: Vec<Vec<usize>>,
    /// Per muscle: coordinates that move its whole path rigidly (its moment arm there is 0).
    rigid: Vec<Vec<usize>>,
    /// Whether any muscle of the model wraps.
    any_wraps: bool,
    /// Poses at perturbed positions (boxed: only wrapping models use it).
    fd: Option<Box<Workspace>>,
    /// Per coordinate: the bodies it moves (ascending), whose poses a perturbation changes.
    moved: Vec<Vec<usize>>,
    q_fd: Vec<f64>,
    l_plus: Vec<f64>,
}

/// Central-difference step of wrapping muscles' moment arms, rad or m (OpenSim's reference
/// `moment_arm_dLdq.csv` uses the same step).
pub const WRAP_DIFFERENCE_STEP: f64 = 1e-6;

impl PathWorkspace {
    /// Allocates scratch for every muscle of `model`.
    pub fn new(model: &Model) -> Self {
        let max_points = model
            .muscles
            .iter()
            .flat_map(|m| {
                std::iter::once(m.path.len())
                    .chain(m.alternative_paths.iter().map(|(_, p)| p.len()))
            })
            .max()
            .unwrap_or(0);
        let nv = model.nv();
        let max_wraps = model.path_wraps.iter().map(Vec::len).max().unwrap_or(0);
        let rigid: Vec<Vec<usize>> = model
            .muscles
            .iter()
            .zip(&model.path_wraps)
            .map(|(m, w)| rigid_coordinates(model, m, w))
            .collect();
        let wrap_support: Vec<Vec<usize>> = model
            .muscles
            .iter()
            .zip(&model.path_wraps)
            .zip(&rigid)
            .map(|((m, w), rigid)| {
                if w.is_empty() {
                    return Vec::new();
                }
                let mut s: Vec<usize> = m
                    .path
                    .iter()
                    .map(|p| p.body)
                    .chain(w.iter().map(|pw| model.wrap_objects[pw.object].body))
                    .flat_map(|b| model.support(b).iter().copied())
                    .filter(|c| !rigid.contains(c))
                    .collect();
                s.sort_unstable();
                s.dedup();
                s
            })
            .collect();
        let any_wraps = wrap_support.iter().any(|s| !s.is_empty());
        Self {
            points: Vec::with_capacity(max_points),
            bodies: Vec::with_capacity(max_points),
            indices: Vec::with_capacity(max_points),
            jacobians: vec![Vec3::zeros(); max_points * nv],
            nv,
            wrapped: WrappedPath::with_capacity(max_points, max_wraps),
            skipped: vec![Vec::new(); wrap_support.len()],
            wrap_support,
            rigid,
            any_wraps,
            fd: any_wraps.then(|| Box::new(Workspace::new(model))),
            moved: (0..nv)
                .map(|c| {
                    (1..model.bodies.len())
                        .filter(|&b| model.support(b).contains(&c))
                        .collect()
                })
                .collect(),
            q_fd: vec![0.0; nv],
            l_plus: vec![0.0; model.muscles.len()],
        }
    }

    /// As [`PathWorkspace::new`], for callers that need moment arms about `wanted` coordinates
    /// only (recruitment: the balanced ones): a wrapping muscle's central differences, two
    /// wrapped paths per coordinate, skip the others (on Rajagopal the locked subtalar joint,
    /// which the gastrocnemii's two-wrap paths depend on), and [`muscle_geometry`] reports its
    /// moment arms there as NaN and leaves them out of its speed, as a locked coordinate does not
    /// move. A dependent coordinate whose independent one is wanted is kept: its moment arm joins
    /// the independent one's. Straight muscles' moment arms are analytic and always complete.
    pub fn for_coordinates(model: &Model, wanted: &[usize]) -> Self {
        let mut pw = Self::new(model);
        let keep = |c: usize| {
            wanted.contains(&c)
                || model
                    .couplers
                    .iter()
                    .any(|k| k.dependent == c && wanted.contains(&k.independent))
        };
        for (support, skipped) in pw.wrap_support.iter_mut().zip(&mut pw.skipped) {
            skipped.extend(support.iter().copied().filter(|&c| !keep(c)));
            support.retain(|&c| keep(c));
        }
        pw
    }
}

/// Coordinates in the support of every body of a muscle's path (points, alternative paths' points
/// and wrap surfaces) that no moving or conditional point depends on: changing one moves the
/// whole path rigidly (see the module docs). Sorted.
fn rigid_coordinates(
    model: &Model,
    muscle: &Muscle,
    wraps: &[crate::model::PathWrap],
) -> Vec<usize> {
    let bodies = muscle
        .path
        .iter()
        .chain(muscle.alternative_paths.iter().flat_map(|(_, p)| p.iter()))
        .map(|p| p.body)
        .chain(wraps.iter().map(|w| model.wrap_objects[w.object].body));
    let mut common: Option<Vec<usize>> = None;
    for b in bodies {
        let s = model.support(b);
        common = Some(match common {
            None => s.to_vec(),
            Some(c) => c.into_iter().filter(|x| s.contains(x)).collect(),
        });
    }
    let mut common = common.unwrap_or_default();
    for p in muscle
        .path
        .iter()
        .chain(muscle.alternative_paths.iter().flat_map(|(_, p)| p.iter()))
    {
        match &p.kind {
            PathPointKind::Conditional { coordinate, .. } => common.retain(|c| c != coordinate),
            PathPointKind::Moving { components } => {
                for (coord, _) in components.iter().flatten() {
                    common.retain(|c| c != coord);
                }
            }
            _ => {}
        }
    }
    common
}

/// Geometry of one path at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathState {
    /// Musculotendon length, m.
    pub length: f64,
    /// Lengthening speed, m/s (positive when lengthening).
    pub speed: f64,
}

/// Whether a path point is present at positions `q`.
pub fn is_active(point: &PathPoint, q: &[f64]) -> bool {
    match &point.kind {
        PathPointKind::Conditional { coordinate, range } => {
            let v = q[*coordinate];
            v >= range.0 && v <= range.1
        }
        _ => true,
    }
}

/// Location of a path point in its body frame at positions `q`.
pub fn point_location(point: &PathPoint, q: &[f64]) -> Vec3 {
    match &point.kind {
        PathPointKind::Moving { components } => {
            let mut loc = point.location;
            for (k, c) in components.iter().enumerate() {
                if let Some((coord, f)) = c {
                    loc[k] = f.evaluate(q[*coord]).value;
                }
            }
            loc
        }
        _ => point.location,
    }
}

fn collect_points(
    model: &Model,
    ws: &Workspace,
    path: &[PathPoint],
    q: &[f64],
    pw: &mut PathWorkspace,
) {
    pw.points.clear();
    pw.bodies.clear();
    pw.indices.clear();
    for (i, p) in path.iter().enumerate() {
        if !is_active(p, q) {
            continue;
        }
        let x = ws.origin[p.body] + ws.rotation[p.body] * point_location(p, q);
        pw.points.push(x);
        pw.bodies.push(p.body);
        pw.indices.push(i);
    }
    let _ = model;
}

/// Length of `path` at the positions of the last forward kinematics in `ws` (which must have
/// been run at `q`), m.
pub fn path_length(
    model: &Model,
    ws: &Workspace,
    path: &[PathPoint],
    q: &[f64],
    pw: &mut PathWorkspace,
) -> f64 {
    collect_points(model, ws, path, q, pw);
    pw.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Length, speed and moment arms of one muscle path. Needs forward kinematics of `ws` at `q`
/// (position stage). `moment_arms` (length nv) receives `r = −∂L/∂q` (m for rotational
/// coordinates; dimensionless for translational ones).
pub fn path_geometry(
    model: &Model,
    ws: &Workspace,
    path: &[PathPoint],
    q: &[f64],
    u: &[f64],
    pw: &mut PathWorkspace,
    moment_arms: &mut [f64],
) -> PathState {
    collect_points(model, ws, path, q, pw);
    let nv = pw.nv;
    let n = pw.points.len();
    for k in 0..n {
        let body = pw.bodies[k];
        let x = pw.points[k];
        let jac = &mut pw.jacobians[k * nv..(k + 1) * nv];
        jac.iter_mut().for_each(|c| *c = Vec3::zeros());
        for &c in model.support(body) {
            jac[c] = ws.column[c].point_velocity(&x);
        }
        if let PathPointKind::Moving { components } = &path[pw.indices[k]].kind {
            for (axis, comp) in components.iter().enumerate() {
                if let Some((coord, f)) = comp {
                    let d = f.evaluate(q[*coord]).first;
                    jac[*coord] += ws.rotation[body].column(axis) * d;
                }
            }
        }
    }
    moment_arms.iter_mut().for_each(|r| *r = 0.0);
    let mut length = 0.0;
    for k in 0..n.saturating_sub(1) {
        let d = pw.points[k + 1] - pw.points[k];
        let l = d.norm();
        length += l;
        if l == 0.0 {
            continue;
        }
        let e = d / l;
        for (j, r) in moment_arms.iter_mut().enumerate() {
            let dx = pw.jacobians[(k + 1) * nv + j] - pw.jacobians[k * nv + j];
            *r -= e.dot(&dx);
        }
    }
    let speed = -moment_arms.iter().zip(u).map(|(r, v)| r * v).sum::<f64>();
    PathState { length, speed }
}

/// Lengths, speeds and moment arms of every muscle of a model at one state.
#[derive(Clone, Debug)]
pub struct MuscleGeometry {
    /// Per muscle, m.
    pub lengths: Vec<f64>,
    /// Per muscle, m/s.
    pub speeds: Vec<f64>,
    /// `moment_arms[(coordinate, muscle)] = r = −∂L/∂q` (nv × muscles).
    pub moment_arms: DMatrix<f64>,
    scratch: Vec<f64>,
}

impl MuscleGeometry {
    /// Allocates results for `model`.
    pub fn new(model: &Model) -> Self {
        let nm = model.muscles.len();
        Self {
            lengths: vec![0.0; nm],
            speeds: vec![0.0; nm],
            moment_arms: DMatrix::zeros(model.nv(), nm),
            scratch: vec![0.0; model.nv()],
        }
    }
}

/// Length of muscle `m`'s path (wrapped if it has path wraps) at the positions of the last
/// forward kinematics in `ws` (run at `q`), m.
pub fn muscle_length(
    model: &Model,
    ws: &Workspace,
    m: usize,
    q: &[f64],
    pw: &mut PathWorkspace,
) -> f64 {
    if model.path_wraps[m].is_empty() {
        path_length(model, ws, &model.muscles[m].path, q, pw)
    } else {
        wrapped_path(model, ws, m, q, &mut pw.wrapped)
    }
}

/// Geometry of every muscle at the posture `(q, u)` from scratch: forward kinematics with zero
/// accelerations (`zeros`: nv zeros, the caller's, so that nothing allocates) into `ws`, then
/// [`muscle_geometry`] into `out`.
pub fn posture_geometry(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    u: &[f64],
    zeros: &[f64],
    pw: &mut PathWorkspace,
    out: &mut MuscleGeometry,
) {
    crate::dynamics::forward_kinematics(model, ws, q, u, zeros);
    muscle_geometry(model, ws, q, u, pw, out);
}

/// Geometry of every muscle. Runs nothing itself on `ws`, which must hold forward kinematics at
/// `q`; muscles with path wraps use `pw`'s own workspace for their central differences.
/// Moment arms are about the independent coordinates (see the module docs).
pub fn muscle_geometry(
    model: &Model,
    ws: &Workspace,
    q: &[f64],
    u: &[f64],
    pw: &mut PathWorkspace,
    out: &mut MuscleGeometry,
) {
    for (m, muscle) in model.muscles.iter().enumerate() {
        if !model.path_wraps[m].is_empty() {
            out.lengths[m] = wrapped_path(model, ws, m, q, &mut pw.wrapped);
            out.moment_arms.column_mut(m).fill(0.0);
            out.speeds[m] = 0.0;
            continue;
        }
        let s = path_geometry(model, ws, &muscle.path, q, u, pw, &mut out.scratch);
        for &c in &pw.rigid[m] {
            out.scratch[c] = 0.0;
        }
        out.lengths[m] = s.length;
        out.speeds[m] = -out.scratch.iter().zip(u).map(|(r, v)| r * v).sum::<f64>();
        out.moment_arms.column_mut(m).copy_from_slice(&out.scratch);
    }
    if pw.any_wraps {
        wrap_moment_arms(model, ws, q, pw, out);
        for (m, support) in pw.wrap_support.iter().enumerate() {
            if !model.path_wraps[m].is_empty() {
                out.speeds[m] = -support
                    .iter()
                    .map(|&c| out.moment_arms[(c, m)] * u[c])
                    .sum::<f64>();
            }
            for &c in &pw.skipped[m] {
                out.moment_arms[(c, m)] = f64::NAN;
            }
        }
    }
    for k in &model.couplers {
        let slope = k.slope(q);
        for m in 0..model.muscles.len() {
            let rd = out.moment_arms[(k.dependent, m)];
            out.moment_arms[(k.independent, m)] += slope * rd;
            out.moment_arms[(k.dependent, m)] = 0.0;
        }
    }
}

/// `r = −∂L/∂q` of every wrapping muscle by central differences, into `out.moment_arms`.
/// A perturbation of coordinate `c` recomputes the poses of the bodies `c` moves only, from
/// those of `ws` (forward kinematics at `q`): the same bits as forward kinematics at the
/// perturbed posture, at a fraction of its cost.
fn wrap_moment_arms(
    model: &Model,
    ws: &Workspace,
    q: &[f64],
    pw: &mut PathWorkspace,
    out: &mut MuscleGeometry,
) {
    let h = WRAP_DIFFERENCE_STEP;
    let mut fd = pw
        .fd
        .take()
        .expect("a wrapping model has a difference workspace");
    fd.copy_poses(ws, 0..model.bodies.len());
    pw.q_fd.copy_from_slice(q);
    for c in 0..model.nv() {
        if !pw.wrap_support.iter().any(|s| s.binary_search(&c).is_ok()) {
            continue;
        }
        let moved = &pw.moved[c];
        for sign in [1.0, -1.0] {
            pw.q_fd[c] = q[c] + sign * h;
            body_poses(model, &mut fd, &pw.q_fd, moved);
            for m in 0..model.muscles.len() {
                if pw.wrap_support[m].binary_search(&c).is_err() {
                    continue;
                }
                let l = wrapped_path(model, &fd, m, &pw.q_fd, &mut pw.wrapped);
                if sign > 0.0 {
                    pw.l_plus[m] = l;
                } else {
                    out.moment_arms[(c, m)] = -(pw.l_plus[m] - l) / (2.0 * h);
                }
            }
        }
        pw.q_fd[c] = q[c];
        fd.copy_poses(ws, moved.iter().copied());
    }
    pw.fd = Some(fd);
}

/// The forces a muscle under `tension` (N) exerts on the bodies it spans, as external loads in
/// ground: along each segment the tension pulls both end points towards each other. Needs
/// forward kinematics at `q`. Loads are appended to `out`.
///
/// Applied through [`crate::dynamics::rnea`] these reproduce `−r·tension` on every coordinate
/// for fixed and conditional points (for a wrapped path, up to the difference between OpenSim's
/// tangent points and exact ones: the README's Rajagopal section measures it); a moving point's own motion with its coordinate is not a
/// body motion, so its share of the generalized force is returned separately by
/// [`moving_point_generalized_force`].
pub fn path_loads(
    model: &Model,
    ws: &Workspace,
    muscle: &Muscle,
    q: &[f64],
    tension: f64,
    pw: &mut PathWorkspace,
    out: &mut Vec<ExternalLoad>,
) {
    if let Some(m) = model.muscles.iter().position(|x| std::ptr::eq(x, muscle))
        && !model.path_wraps[m].is_empty()
    {
        // Along the wrapped path: each straight part pulls its two ends together; a tangent
        // point is on its surface's body, which so takes the contact reaction.
        wrapped_path(model, ws, m, q, &mut pw.wrapped);
        let nodes = &pw.wrapped.nodes;
        for k in 0..nodes.len().saturating_sub(1) {
            if pw.wrapped.is_arc(k) {
                continue;
            }
            let (a, b) = (&nodes[k], &nodes[k + 1]);
            push_segment_pull((a.body, a.position), (b.body, b.position), tension, out);
        }
        return;
    }
    collect_points(model, ws, &muscle.path, q, pw);
    for k in 0..pw.points.len().saturating_sub(1) {
        push_segment_pull(
            (pw.bodies[k], pw.points[k]),
            (pw.bodies[k + 1], pw.points[k + 1]),
            tension,
            out,
        );
    }
}

/// The loads of a straight path segment from point `pa` on body `a` to `pb` on body `b` under
/// `tension`: each end pulled towards the other. Nothing for a segment of zero length or
/// within one body (its pulls cancel).
fn push_segment_pull(
    (a, pa): (usize, Vec3),
    (b, pb): (usize, Vec3),
    tension: f64,
    out: &mut Vec<ExternalLoad>,
) {
    let d = pb - pa;
    let l = d.norm();
    if l == 0.0 || a == b {
        return;
    }
    let f = d / l * tension;
    out.push(ExternalLoad {
        body: a,
        force: f,
        point: pa,
        torque: Vec3::zeros(),
    });
    out.push(ExternalLoad {
        body: b,
        force: -f,
        point: pb,
        torque: Vec3::zeros(),
    });
}

/// Generalized force of a muscle's tension through the motion of its moving path points
/// relative to their bodies (zero for fixed and conditional points), added into `tau`.
pub fn moving_point_generalized_force(
    model: &Model,
    ws: &Workspace,
    muscle: &Muscle,
    q: &[f64],
    tension: f64,
    pw: &mut PathWorkspace,
    tau: &mut [f64],
) {
    // Most muscles have no moving point: nothing to add, and no path to collect again (the
    // joint reactions call this for every tensed muscle of every frame).
    if !muscle
        .path
        .iter()
        .any(|p| matches!(p.kind, PathPointKind::Moving { .. }))
    {
        return;
    }
    collect_points(model, ws, &muscle.path, q, pw);
    let n = pw.points.len();
    for k in 0..n {
        let PathPointKind::Moving { components } = &muscle.path[pw.indices[k]].kind else {
            continue;
        };
        // Net pull on point k: towards its neighbours.
        let mut pull = Vec3::zeros();
        if k > 0 {
            let d = pw.points[k - 1] - pw.points[k];
            if d.norm() > 0.0 {
                pull += d.normalize() * tension;
            }
        }
        if k + 1 < n {
            let d = pw.points[k + 1] - pw.points[k];
            if d.norm() > 0.0 {
                pull += d.normalize() * tension;
            }
        }
        let body = pw.bodies[k];
        for (axis, comp) in components.iter().enumerate() {
            if let Some((coord, f)) = comp {
                let d = f.evaluate(q[*coord]).first;
                tau[*coord] += pull.dot(&(ws.rotation[body].column(axis) * d));
            }
        }
    }
    let _ = model;
}
