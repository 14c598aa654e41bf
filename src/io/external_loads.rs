//! OpenSim `ExternalLoads` files (`.xml` with `ExternalForce`s and a `datafile` `.mot`),
//! evaluated as per-frame [`ExternalLoad`]s in ground.
//!
//! OpenSim's `ExternalForce` fits each data column with `GCVSpline(3, ...)` and zero error
//! variance, i.e. the *interpolating natural cubic spline* (no smoothing; linear beyond the
//! ends), and evaluates it at the frame time; [`Interpolation::NaturalCubic`] (the default)
//! does the same. `inDegrees` of the data file is ignored, as OpenSim does: the columns are
//! forces (N), points (m) and torques (N·m). Forces and torques may be expressed in any body and
//! points in any body (then the body's pose from the workspace is used); the
//! `lowpass_cutoff_frequency_for_load_kinematics` of OpenSim's tools is not applied.

use super::osim::{OsimError, parse_document, read_text};
use crate::dynamics::{ExternalLoad, Workspace};
use crate::model::Model;
use crate::motion::{Table, read_sto};
use crate::spatial::Vec3;
use std::path::Path;

/// How data are interpolated between samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Interpolation {
    /// Interpolating natural cubic spline, as OpenSim's `GCVSpline` with zero error variance
    /// (default: reproduces OpenSim).
    #[default]
    NaturalCubic,
    /// Straight lines between samples (clamped to the end values outside).
    Linear,
}

/// One interpolated column.
#[derive(Clone, Debug)]
struct Column {
    y: Vec<f64>,
    /// Second derivatives at the samples (natural cubic), empty for linear.
    m: Vec<f64>,
}

/// One `ExternalForce` of the file, resolved against a model.
#[derive(Clone, Debug, PartialEq)]
pub struct ExternalForceSpec {
    /// Name (`right`, `left`, ...).
    pub name: String,
    /// Body index the load acts on.
    pub body: usize,
    /// Body the force and torque are expressed in (0 = ground).
    pub force_expressed_in: usize,
    /// Body the point is expressed in (0 = ground).
    pub point_expressed_in: usize,
    /// Data column indices of the force x, y, z (if a force is applied).
    pub force_columns: Option<[usize; 3]>,
    /// Data column indices of the point (if given; otherwise the body origin).
    pub point_columns: Option<[usize; 3]>,
    /// Data column indices of the torque (if applied).
    pub torque_columns: Option<[usize; 3]>,
}

/// External loads with their data, ready to evaluate at any time.
#[derive(Clone, Debug)]
pub struct ExternalLoads {
    /// The forces, in file order.
    pub forces: Vec<ExternalForceSpec>,
    /// The data table as read (file units, not converted).
    pub data: Table,
    interpolation: Interpolation,
    columns: Vec<Column>,
    /// What the reader accepted but the user should know (columns not in x, y, z order).
    pub warnings: Vec<String>,
}

/// Reads an `ExternalLoads` `.xml` and its data file (path relative to the `.xml`) for `model`:
/// [`read_external_loads_file`] then [`ExternalLoadsFile::resolve`].
pub fn read_external_loads(
    path: impl AsRef<Path>,
    model: &Model,
) -> Result<ExternalLoads, OsimError> {
    read_external_loads_file(path)?.resolve(model)
}

/// An `ExternalLoads` file and its data, read and interpolated but not yet resolved against a
/// model: what can be read before (or while) the model is.
#[derive(Clone, Debug)]
pub struct ExternalLoadsFile {
    file: String,
    text: String,
    data: Table,
    columns: Vec<Column>,
}

/// The `<ExternalLoads>` element of a parsed file.
fn loads_element<'a, 'i>(
    ctx: &super::osim::Ctx<'a, 'i>,
    doc: &'a roxmltree::Document<'i>,
) -> Result<roxmltree::Node<'a, 'i>, OsimError> {
    let root = doc.root_element();
    if root.tag_name().name() == "ExternalLoads" {
        Ok(root)
    } else {
        root.children()
            .find(|c| c.is_element() && c.tag_name().name() == "ExternalLoads")
            .ok_or_else(|| ctx.invalid(root, "missing <ExternalLoads>"))
    }
}

/// Reads an `ExternalLoads` `.xml` and its data file (path relative to the `.xml`), and fits
/// the data's interpolation ([`Interpolation::NaturalCubic`]); needs no model.
pub fn read_external_loads_file(path: impl AsRef<Path>) -> Result<ExternalLoadsFile, OsimError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text = read_text(path)?;
    let doc = parse_document(&text, &file)?;
    let ctx = super::osim::xml_ctx(&file, &doc);
    let loads = loads_element(&ctx, &doc)?;
    let (dnode, datafile) = ctx.required_text(loads, "datafile")?;
    let data_path = path.parent().unwrap_or(Path::new(".")).join(datafile);
    if !data_path.is_file() {
        return Err(ctx.invalid(
            dnode,
            format!("data file '{}' not found", data_path.display()),
        ));
    }
    let data = read_sto(&data_path).map_err(|e| OsimError::Data(Box::new(e)))?;
    let columns = interpolate(&data, Interpolation::NaturalCubic);
    drop(doc);
    Ok(ExternalLoadsFile {
        file,
        text,
        data,
        columns,
    })
}

impl ExternalLoadsFile {
    /// Resolves the file's forces against `model` (bodies, data columns).
    pub fn resolve(self, model: &Model) -> Result<ExternalLoads, OsimError> {
        let file = &self.file;
        let doc = parse_document(&self.text, file)?;
        let ctx = super::osim::xml_ctx(file, &doc);
        let loads = loads_element(&ctx, &doc)?;
        let data = &self.data;
        let body_of = |n: roxmltree::Node, tag: &str, default: &str| -> Result<usize, OsimError> {
            let name = match ctx.text(n, tag) {
                Some((_, t)) if !t.is_empty() => t,
                _ => default,
            };
            model.body_index(name).ok_or_else(|| {
                let known: Vec<&str> = model.bodies.iter().map(|b| b.name.as_str()).collect();
                ctx.invalid(
                    n,
                    format!(
                        "<{tag}> '{name}' is not a body of model '{}' (bodies: {})",
                        model.name,
                        known.join(", ")
                    ),
                )
            })
        };
        let mut order_warnings = Vec::new();
        let mut columns_of = |n: roxmltree::Node,
                              tag: &str|
         -> Result<Option<[usize; 3]>, OsimError> {
            let id = match ctx.text(n, tag) {
                Some((_, t)) if !t.is_empty() => t,
                _ => return Ok(None),
            };
            let (cols, in_order) = xyz_columns(&data.names, id)
                .map_err(|m| ctx.invalid(n, format!("<{tag}> '{id}' {m} in {}", data.source)))?;
            if !in_order {
                order_warnings.push(format!(
                "{}: the columns of <{tag}> '{id}' are not in x, y, z order ({}); recruit matches them by suffix (OpenSim's tools take them by position)",
                data.source,
                cols.map(|i| data.names[i].as_str()).join(", ")
            ));
            }
            Ok(Some(cols))
        };
        let objects = loads
            .children()
            .find(|c| c.is_element() && c.tag_name().name() == "objects")
            .unwrap_or(loads);
        let mut forces = Vec::new();
        for f in objects
            .children()
            .filter(|c| c.is_element() && c.tag_name().name() == "ExternalForce")
        {
            let name = ctx.name(f)?.to_string();
            if ctx.bool_or(f, "isDisabled", false)? || !ctx.bool_or(f, "appliesForce", true)? {
                continue;
            }
            let (bnode, bname) = ctx.required_text(f, "applied_to_body")?;
            let body = model.body_index(bname).ok_or_else(|| {
                let known: Vec<&str> = model.bodies.iter().map(|b| b.name.as_str()).collect();
                ctx.invalid(
                    bnode,
                    format!(
                        "applied_to_body '{bname}' is not a body of model '{}' (bodies: {})",
                        model.name,
                        known.join(", ")
                    ),
                )
            })?;
            let spec = ExternalForceSpec {
                name,
                body,
                force_expressed_in: body_of(f, "force_expressed_in_body", "ground")?,
                point_expressed_in: body_of(f, "point_expressed_in_body", "ground")?,
                force_columns: columns_of(f, "force_identifier")?,
                point_columns: columns_of(f, "point_identifier")?,
                torque_columns: columns_of(f, "torque_identifier")?,
            };
            if spec.force_columns.is_none() && spec.torque_columns.is_none() {
                return Err(ctx.invalid(
                    f,
                    "no force_identifier or torque_identifier: the force applies nothing",
                ));
            }
            if spec.force_columns.is_none() && spec.point_columns.is_some() {
                return Err(ctx.invalid(f, "a point is given but no force"));
            }
            forces.push(spec);
        }
        drop(doc);
        Ok(ExternalLoads {
            forces,
            data: self.data,
            interpolation: Interpolation::NaturalCubic,
            columns: self.columns,
            warnings: order_warnings,
        })
    }
}

/// The columns of `labels` that start with `id`, in x, y, z order by their suffix (what follows
/// `id`, an optional `_` dropped, case ignored: `ground_force_v` + `x`, `ground_torque_` + `x`),
/// and whether the file had them in that order. Anything but exactly one column for each of x,
/// y and z is an error naming the columns.
///
/// OpenSim's `Storage::getDataForIdentifier` takes the first three matching columns by
/// position; matching by suffix gives the same columns for files in x, y, z order and the
/// right ones for any other order.
fn xyz_columns(labels: &[String], id: &str) -> Result<([usize; 3], bool), String> {
    let hits: Vec<usize> = (0..labels.len())
        .filter(|&i| labels[i].starts_with(id))
        .collect();
    let shown = || {
        hits.iter()
            .map(|&i| labels[i].as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut cols = [usize::MAX; 3];
    for &i in &hits {
        let suffix = labels[i][id.len()..].trim_start_matches('_');
        let axis = match suffix.to_ascii_lowercase().as_str() {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => {
                return Err(format!(
                    "matches column '{}', whose suffix '{suffix}' is not x, y or z (matching columns: {}); the identifier must match exactly three columns ending in x, y, z",
                    labels[i],
                    shown()
                ));
            }
        };
        if cols[axis] != usize::MAX {
            return Err(format!(
                "matches columns '{}' and '{}', both ending in '{suffix}'; the identifier must match exactly three columns ending in x, y, z",
                labels[cols[axis]], labels[i]
            ));
        }
        cols[axis] = i;
    }
    if cols.contains(&usize::MAX) {
        return Err(format!(
            "matches {} column(s) ({}); it must match exactly three, ending in x, y, z",
            hits.len(),
            shown()
        ));
    }
    Ok((cols, cols[0] < cols[1] && cols[1] < cols[2]))
}

impl ExternalLoads {
    /// Builds from resolved forces and their data.
    pub fn new(forces: Vec<ExternalForceSpec>, data: Table, interpolation: Interpolation) -> Self {
        let mut out = Self {
            forces,
            data,
            interpolation,
            columns: Vec::new(),
            warnings: Vec::new(),
        };
        out.set_interpolation(interpolation);
        out
    }

    /// Changes the interpolation of the data.
    pub fn set_interpolation(&mut self, interpolation: Interpolation) {
        self.interpolation = interpolation;
        self.columns = interpolate(&self.data, interpolation);
    }

    /// The interpolation in use.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// Number of loads [`evaluate`](Self::evaluate) writes.
    pub fn len(&self) -> usize {
        self.forces.len()
    }

    /// True if there are no forces.
    pub fn is_empty(&self) -> bool {
        self.forces.is_empty()
    }

    fn value(&self, column: usize, t: f64) -> f64 {
        let c = &self.columns[column];
        let x = &self.data.time;
        let n = x.len();
        if n == 1 {
            return c.y[0];
        }
        match self.interpolation {
            Interpolation::Linear => {
                if t <= x[0] {
                    return c.y[0];
                }
                if t >= x[n - 1] {
                    return c.y[n - 1];
                }
                let k = x.partition_point(|&v| v <= t) - 1;
                let s = (t - x[k]) / (x[k + 1] - x[k]);
                c.y[k] + s * (c.y[k + 1] - c.y[k])
            }
            Interpolation::NaturalCubic => natural_eval(x, &c.y, &c.m, t),
        }
    }

    fn vec(&self, cols: [usize; 3], t: f64) -> Vec3 {
        Vec3::new(
            self.value(cols[0], t),
            self.value(cols[1], t),
            self.value(cols[2], t),
        )
    }

    /// The loads at time `t` (s) into `out` (length [`len`](Self::len)), all in ground.
    /// `ws` must hold the position stage (`forward_kinematics`) at the same configuration when
    /// a force, torque or point is expressed in a body or no point is given (the load then acts
    /// at the body origin); otherwise it is not read.
    pub fn evaluate(&self, t: f64, ws: &Workspace, out: &mut [ExternalLoad]) {
        for (f, o) in self.forces.iter().zip(out.iter_mut()) {
            let to_ground = |b: usize, v: Vec3| if b == 0 { v } else { ws.rotation[b] * v };
            let force = f.force_columns.map_or(Vec3::zeros(), |c| {
                to_ground(f.force_expressed_in, self.vec(c, t))
            });
            let torque = f.torque_columns.map_or(Vec3::zeros(), |c| {
                to_ground(f.force_expressed_in, self.vec(c, t))
            });
            let point = match f.point_columns {
                Some(c) => {
                    let p = self.vec(c, t);
                    if f.point_expressed_in == 0 {
                        p
                    } else {
                        ws.origin[f.point_expressed_in] + ws.rotation[f.point_expressed_in] * p
                    }
                }
                None => ws.origin[f.body],
            };
            *o = ExternalLoad {
                body: f.body,
                force,
                point,
                torque,
            };
        }
    }

    /// True if [`evaluate`](Self::evaluate) needs no kinematics (everything given in ground).
    pub fn all_in_ground(&self) -> bool {
        self.forces.iter().all(|f| {
            f.force_expressed_in == 0 && (f.point_columns.is_some() && f.point_expressed_in == 0)
        })
    }
}

/// The interpolation of every data column.
fn interpolate(data: &Table, interpolation: Interpolation) -> Vec<Column> {
    let t = &data.time;
    data.data
        .iter()
        .map(|y| Column {
            y: y.clone(),
            m: match interpolation {
                Interpolation::NaturalCubic => natural_second_derivatives(t, y),
                Interpolation::Linear => Vec::new(),
            },
        })
        .collect()
}

/// Second derivatives of the interpolating natural cubic spline through `(x, y)`.
fn natural_second_derivatives(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    // Tridiagonal system for m[1..n-1] (Thomas algorithm), m[0] = m[n-1] = 0.
    let mut diag = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    for i in 1..n - 1 {
        let h0 = x[i] - x[i - 1];
        let h1 = x[i + 1] - x[i];
        diag[i] = 2.0 * (h0 + h1);
        rhs[i] = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
    }
    for i in 2..n - 1 {
        let h0 = x[i] - x[i - 1];
        let w = h0 / diag[i - 1];
        diag[i] -= w * h0;
        rhs[i] -= w * rhs[i - 1];
    }
    m[n - 2] = rhs[n - 2] / diag[n - 2];
    for i in (1..n - 2).rev() {
        let h1 = x[i + 1] - x[i];
        m[i] = (rhs[i] - h1 * m[i + 1]) / diag[i];
    }
    m
}

fn natural_eval(x: &[f64], y: &[f64], m: &[f64], t: f64) -> f64 {
    let n = x.len();
    if t <= x[0] {
        let h = x[1] - x[0];
        let slope = (y[1] - y[0]) / h - h * (2.0 * m[0] + m[1]) / 6.0;
        return y[0] + (t - x[0]) * slope;
    }
    if t >= x[n - 1] {
        let h = x[n - 1] - x[n - 2];
        let slope = (y[n - 1] - y[n - 2]) / h + h * (m[n - 2] + 2.0 * m[n - 1]) / 6.0;
        return y[n - 1] + (t - x[n - 1]) * slope;
    }
    let k = x.partition_point(|&v| v <= t) - 1;
    let h = x[k + 1] - x[k];
    let a = (x[k + 1] - t) / h;
    let b = (t - x[k]) / h;
    a * y[k] + b * y[k + 1] + ((a * a * a - a) * m[k] + (b * b * b - b) * m[k + 1]) * h * h / 6.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn natural_spline_interpolates_and_has_zero_end_curvature() {
        let x = [0.0, 0.3, 0.7, 1.0, 1.6, 2.0];
        let y: Vec<f64> = x.iter().map(|&t: &f64| (2.0 * t).sin()).collect();
        let m = natural_second_derivatives(&x, &y);
        assert_eq!((m[0], m[5]), (0.0, 0.0));
        for (&t, &v) in x.iter().zip(&y) {
            assert!((natural_eval(&x, &y, &m, t) - v).abs() < 1e-14);
        }
        // C¹ across a knot, and close to the function in between.
        let h = 1e-7;
        let d = |t: f64| {
            (natural_eval(&x, &y, &m, t + h) - natural_eval(&x, &y, &m, t - h)) / (2.0 * h)
        };
        assert!((d(0.7 - 1e-4) - d(0.7 + 1e-4)).abs() < 1e-3);
        assert!((natural_eval(&x, &y, &m, 0.85) - (1.7f64).sin()).abs() < 1e-2);
        // A straight line is reproduced exactly, also beyond the ends.
        let yl: Vec<f64> = x.iter().map(|&t| 3.0 * t - 1.0).collect();
        let ml = natural_second_derivatives(&x, &yl);
        for t in [-0.5, 0.5, 1.9, 2.5] {
            assert!((natural_eval(&x, &yl, &ml, t) - (3.0 * t - 1.0)).abs() < 1e-12);
        }
    }
}
