//! Muscle paths that wrap over surfaces, as OpenSim 4.6's `GeometryPath::applyWrapObjects`
//! defines them: the straight path through the active points, with each of the muscle's path
//! wraps inserting two tangent points (on the wrap surface's body) into the path segment it
//! wraps best, and the surface arc between them counted by its own length.
//!
//! For each wrap in order, within its path-point range, every segment of the current path
//! (including tangent points of other wraps, but not the arc between two of them) is tried: the
//! first that passes through the surface must wrap; otherwise the one whose length grows least.
//! With several wraps this is repeated (at most 8 passes) until the length changes by less than
//! 0.5 mm, and if on the first pass the first wrap does not wrap while the second has an end
//! point inside its surface, the first two are swapped. Surfaces: `cylinder.rs`, `sphere.rs`.
//!
//! **Stale tangent points (OpenSim 4.6 behaviour, reproduced).** OpenSim caches a point's
//! ground position (`Point::getLocationInGround`) once per state, the first time it is asked,
//! and setting a tangent point's new location on a later pass does not invalidate that cache. So
//! with several wraps, the straight-line lengths (the path length after each pass, the final
//! length and the "least lengthening" comparison) use each tangent point's position from the
//! first time it was part of a measured path, while the surface arcs and the wrapping of the
//! next segment use the current ones. recruit does the same ([`WrappedPath::length`]); with one
//! wrap per path there is one pass and nothing is stale. `nodes[k].position` is the current
//! (geometric) position, used for the forces along the path.

mod cylinder;
mod geometry;
mod sphere;

use crate::dynamics::Workspace;
use crate::model::{Model, PathPoint, WrapGeometry, WrapObject};
use crate::spatial::Vec3;

/// Outcome of wrapping one segment (OpenSim's `WrapAction`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum WrapStatus {
    /// The segment does not touch the surface.
    NoWrap,
    /// An end point lies inside the surface.
    InsideRadius,
    /// The segment may wrap; the best of several candidate segments is kept.
    Wrapped,
    /// The segment passes through the surface: it must wrap.
    Mandatory,
}

/// Tangent points (in the surface frame) and the length of the surface path between them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct WrapResult {
    pub r1: Vec3,
    pub r2: Vec3,
    pub length: f64,
}

/// Wraps the segment `p1 p2` (given in the surface's frame) over `object`; `single` when the
/// path has only this one wrap (OpenSim then skips the cylinder's tangency refinement).
pub(crate) fn wrap_segment(
    object: &WrapObject,
    p1: &Vec3,
    p2: &Vec3,
    single: bool,
) -> (WrapStatus, Option<WrapResult>) {
    match object.geometry {
        WrapGeometry::Cylinder { radius, length } => {
            cylinder::wrap_cylinder(radius, length, object.quadrant, p1, p2, single)
        }
        WrapGeometry::Sphere { radius } => sphere::wrap_sphere(radius, object.quadrant, p1, p2),
    }
}

/// One node of a wrapped path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathNode {
    /// Position in ground, m.
    pub position: Vec3,
    /// Body it moves with (a tangent point moves with its surface's body).
    pub body: usize,
    /// What it is.
    pub kind: NodeKind,
}

/// A path point or a tangent point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeKind {
    /// Path point `index` of the muscle's path.
    Point {
        /// Index into the muscle's `path`.
        index: usize,
    },
    /// First (`second = false`) or second tangent point of the muscle's path wrap `wrap`.
    Tangent {
        /// Index into the muscle's path wraps.
        wrap: usize,
        /// Whether this is the second (the arc ends here).
        second: bool,
    },
}

/// Scratch of one wrapped-path evaluation: the nodes and the arc length of each wrap.
#[derive(Clone, Debug, Default)]
pub struct WrappedPath {
    /// The path from origin to insertion.
    pub nodes: Vec<PathNode>,
    /// Per path wrap, the surface arc length (0 when it does not wrap), m.
    pub arcs: Vec<f64>,
    status: Vec<WrapStatus>,
    order: Vec<usize>,
    /// Per path wrap, the ground positions of its two tangent points as first measured in
    /// this evaluation (OpenSim's stale position cache, see the module docs).
    frozen: Vec<[Option<Vec3>; 2]>,
}

impl WrappedPath {
    /// Scratch for paths of up to `points` points and `wraps` wraps.
    pub fn with_capacity(points: usize, wraps: usize) -> Self {
        Self {
            nodes: Vec::with_capacity(points + 2 * wraps),
            arcs: Vec::with_capacity(wraps),
            status: Vec::with_capacity(wraps),
            order: Vec::with_capacity(wraps),
            frozen: Vec::with_capacity(wraps),
        }
    }

    /// Ground position of node `k` as OpenSim measures it: a path point's own position, a
    /// tangent point's position from the first time it was measured in this evaluation.
    fn measured(&mut self, k: usize) -> Vec3 {
        let node = self.nodes[k];
        match node.kind {
            NodeKind::Tangent { wrap, second } => {
                *self.frozen[wrap][usize::from(second)].get_or_insert(node.position)
            }
            NodeKind::Point { .. } => node.position,
        }
    }

    /// Length of the path in its current state as OpenSim 4.6 computes it (straight parts
    /// between measured positions, see the module docs, plus the surface arcs), m.
    pub fn length(&mut self) -> f64 {
        let mut length = 0.0;
        for k in 0..self.nodes.len().saturating_sub(1) {
            length += match (self.nodes[k].kind, self.nodes[k + 1].kind) {
                (
                    NodeKind::Tangent { wrap: a, .. },
                    NodeKind::Tangent {
                        wrap: b,
                        second: true,
                    },
                ) if a == b => self.arcs[b],
                _ => (self.measured(k + 1) - self.measured(k)).norm(),
            };
        }
        length
    }

    /// Whether nodes `k` and `k + 1` are the two ends of one surface arc.
    pub fn is_arc(&self, k: usize) -> bool {
        matches!(
            (self.nodes[k].kind, self.nodes[k + 1].kind),
            (NodeKind::Tangent { wrap: a, .. }, NodeKind::Tangent { wrap: b, .. }) if a == b
        )
    }

    fn remove_wrap(&mut self, wrap: usize) {
        self.nodes
            .retain(|n| !matches!(n.kind, NodeKind::Tangent { wrap: w, .. } if w == wrap));
        self.arcs[wrap] = 0.0;
    }
}

/// Ground position of a point given in a wrap object's frame.
fn surface_to_ground(ws: &Workspace, object: &WrapObject, x: &Vec3) -> Vec3 {
    let in_body = object.pose.inverse_apply_point(x);
    ws.origin[object.body] + ws.rotation[object.body] * in_body
}

/// A ground point in a wrap object's frame.
fn ground_to_surface(ws: &Workspace, object: &WrapObject, x: &Vec3) -> Vec3 {
    let in_body = ws.rotation[object.body].transpose() * (x - ws.origin[object.body]);
    object.pose.apply_point(&in_body)
}

/// Builds the wrapped path of muscle `muscle` at the positions of the last forward kinematics
/// in `ws` (run at `q`), into `out`; returns its length, m.
pub fn wrapped_path(
    model: &Model,
    ws: &Workspace,
    muscle: usize,
    q: &[f64],
    out: &mut WrappedPath,
) -> f64 {
    let path: &[PathPoint] = &model.muscles[muscle].path;
    let wraps = &model.path_wraps[muscle];
    out.nodes.clear();
    for (index, p) in path.iter().enumerate() {
        if !super::path::is_active(p, q) {
            continue;
        }
        out.nodes.push(PathNode {
            position: ws.origin[p.body] + ws.rotation[p.body] * super::path::point_location(p, q),
            body: p.body,
            kind: NodeKind::Point { index },
        });
    }
    let n = wraps.len();
    out.arcs.clear();
    out.arcs.resize(n, 0.0);
    out.frozen.clear();
    out.frozen.resize(n, [None, None]);
    if n == 0 {
        return out.length();
    }
    out.order.clear();
    out.order.extend(0..n);
    out.status.clear();
    out.status.resize(n, WrapStatus::NoWrap);
    let passes = if n < 2 { 1 } else { 8 };
    let mut last = f64::INFINITY;
    for pass in 0..passes {
        for i in 0..n {
            out.status[i] = WrapStatus::NoWrap;
            let w = out.order[i];
            let pw = &wraps[w];
            let object = &model.wrap_objects[pw.object];
            out.remove_wrap(w);
            if !object.active {
                continue;
            }
            // The range's first and last active path points, located in the current path.
            let first = pw.range.0.unwrap_or(0);
            let last_point = pw.range.1.unwrap_or(path.len() - 1);
            let active = |j: &usize| super::path::is_active(&path[*j], q);
            let (Some(a), Some(b)) = (
                (first..=last_point).find(active),
                (first..=last_point).rev().find(active),
            ) else {
                return out.length();
            };
            let find = |j: usize| {
                out.nodes
                    .iter()
                    .position(|nd| nd.kind == NodeKind::Point { index: j })
            };
            let (Some(start), Some(end)) = (find(a), find(b)) else {
                return out.length();
            };
            let mut best: Option<(usize, WrapResult)> = None;
            let mut least = f64::INFINITY;
            for k in start..end {
                if out.is_arc(k) {
                    continue;
                }
                let x1 = out.nodes[k].position;
                let x2 = out.nodes[k + 1].position;
                let p1 = ground_to_surface(ws, object, &x1);
                let p2 = ground_to_surface(ws, object, &x2);
                let (status, result) = wrap_segment(object, &p1, &p2, n == 1);
                out.status[i] = status;
                match (status, result) {
                    (WrapStatus::Mandatory, Some(r)) => {
                        best = Some((k + 1, r));
                        break;
                    }
                    (WrapStatus::Wrapped, Some(r)) => {
                        let g1 = surface_to_ground(ws, object, &r.r1);
                        let g2 = surface_to_ground(ws, object, &r.r2);
                        let (m1, m2) = (out.measured(k), out.measured(k + 1));
                        let change =
                            (g1 - m1).norm() + r.length + (m2 - g2).norm() - (m2 - m1).norm();
                        if change < least {
                            least = change;
                            best = Some((k + 1, r));
                        }
                    }
                    _ => {}
                }
            }
            if let Some((at, r)) = best {
                let node = |x: &Vec3, second| PathNode {
                    position: surface_to_ground(ws, object, x),
                    body: object.body,
                    kind: NodeKind::Tangent { wrap: w, second },
                };
                out.nodes.insert(at, node(&r.r1, false));
                out.nodes.insert(at + 1, node(&r.r2, true));
                out.arcs[w] = r.length;
            }
        }
        let length = out.length();
        if (length - last).abs() < 0.0005 {
            break;
        }
        last = length;
        if pass == 0
            && n > 1
            && out.status[0] == WrapStatus::NoWrap
            && out.status[1] == WrapStatus::InsideRadius
        {
            out.order.swap(0, 1);
            out.remove_wrap(0);
        }
    }
    out.length()
}
