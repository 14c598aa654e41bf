//! The recruitment problem of one trial: unknowns, coordinates, the structural pattern of `C`,
//! and the per-frame data.

use nalgebra::{DMatrix, DVector};

use super::error::{RecruitError, Result};

/// What an unknown stands for (affects only reporting: `max_activity` is over muscles).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnknownKind {
    /// A muscle force (strength = its maximum force).
    Muscle,
    /// A recruited actuator (reserve, residual, contact): strength = its optimal force.
    Actuator,
}

/// One unknown `x_i` of the recruitment: a muscle force or an actuator value.
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    /// Name, used in error messages.
    pub name: String,
    /// Muscle or actuator.
    pub kind: UnknownKind,
    /// Strength `N_i > 0` (N or N·m): the activity is `a_i = x_i / N_i`.
    pub strength: f64,
    /// Lower activity bound (may be `-inf`; muscles 0 or OpenSim's `min_control`).
    pub lower: f64,
    /// Upper activity bound (may be `+inf`; muscles 1), enforced when
    /// [`RecruitSettings::upper_bound`](super::RecruitSettings::upper_bound) is on.
    pub upper: f64,
}

impl Unknown {
    /// A muscle of strength `strength` with `0 ≤ a ≤ 1`.
    pub fn muscle(name: impl Into<String>, strength: f64) -> Self {
        Unknown {
            name: name.into(),
            kind: UnknownKind::Muscle,
            strength,
            lower: 0.0,
            upper: 1.0,
        }
    }

    /// A signed, unbounded actuator of optimal force `strength`.
    pub fn actuator(name: impl Into<String>, strength: f64) -> Self {
        Unknown {
            name: name.into(),
            kind: UnknownKind::Actuator,
            strength,
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
        }
    }

    /// The same unknown with other activity bounds.
    pub fn with_bounds(mut self, lower: f64, upper: f64) -> Self {
        self.lower = lower;
        self.upper = upper;
        self
    }

    /// True when the activity may be negative (the objective then uses `|a|`).
    pub fn is_signed(&self) -> bool {
        self.lower < 0.0
    }
}

/// The data of one frame: `C · x = τ`.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Time (s), used in error messages and results.
    pub time: f64,
    /// `ncoord × nunknown`: moment arms (m) for muscles, generalized-force directions for
    /// actuators. Entries outside the problem's pattern must be 0.
    pub c: DMatrix<f64>,
    /// Inverse-dynamics generalized forces (N·m or N), length `ncoord`.
    pub tau: DVector<f64>,
}

/// The structure of a recruitment problem for one trial: immutable once built.
#[derive(Debug, Clone, PartialEq)]
pub struct RecruitProblem {
    coordinate_names: Vec<String>,
    unknowns: Vec<Unknown>,
    /// For each unknown, its structural rows (coordinates), sorted.
    columns: Vec<Vec<usize>>,
    excluded: Vec<bool>,
    /// `forbidden[j·ncoord + c]`: 0 where a frame may have a nonzero `C[(c, j)]` (c in unknown
    /// j's pattern, or excluded), 1 where it must be zero; laid out as `C` is, so that
    /// [`check_frame`](Self::check_frame) checks a whole frame in one pass of arithmetic.
    forbidden: Vec<f64>,
}

/// The [`RecruitProblem::forbidden`] mask of `columns` and `excluded`.
fn forbidden_mask(columns: &[Vec<usize>], excluded: &[bool]) -> Vec<f64> {
    let m = excluded.len();
    let mut forbidden = Vec::with_capacity(m * columns.len());
    for col in columns {
        let start = forbidden.len();
        forbidden.extend(excluded.iter().map(|&e| if e { 0.0 } else { 1.0 }));
        for &c in col {
            forbidden[start + c] = 0.0;
        }
    }
    forbidden
}

impl RecruitProblem {
    /// A problem with the structural nonzeros `pattern` = `(coordinate, unknown)` pairs. Entries
    /// in the pattern are kept in the conic program even when a frame's value is 0, so the
    /// sparsity is fixed for the whole trial.
    pub fn new(
        coordinate_names: Vec<String>,
        unknowns: Vec<Unknown>,
        pattern: &[(usize, usize)],
    ) -> Result<Self> {
        let ncoord = coordinate_names.len();
        let n = unknowns.len();
        for (i, u) in unknowns.iter().enumerate() {
            let bad = |reason: String| RecruitError::InvalidUnknown {
                index: i,
                name: u.name.clone(),
                reason,
            };
            if !(u.strength.is_finite() && u.strength > 0.0) {
                return Err(bad(format!(
                    "strength {} must be finite and > 0",
                    u.strength
                )));
            }
            if u.lower.is_nan()
                || u.upper.is_nan()
                || u.lower == f64::INFINITY
                || u.upper == f64::NEG_INFINITY
            {
                return Err(bad(format!(
                    "bounds [{}, {}] must not be NaN; lower < +inf and upper > -inf",
                    u.lower, u.upper
                )));
            }
            if u.lower > u.upper {
                return Err(bad(format!(
                    "lower bound {} exceeds upper bound {}",
                    u.lower, u.upper
                )));
            }
        }
        let mut columns = vec![Vec::new(); n];
        for &(c, j) in pattern {
            if c >= ncoord || j >= n {
                return Err(RecruitError::PatternOutOfRange {
                    coordinate: c,
                    unknown: j,
                    ncoord,
                    nunknown: n,
                });
            }
            columns[j].push(c);
        }
        for col in &mut columns {
            col.sort_unstable();
            col.dedup();
        }
        let excluded = vec![false; ncoord];
        Ok(RecruitProblem {
            coordinate_names,
            unknowns,
            forbidden: forbidden_mask(&columns, &excluded),
            columns,
            excluded,
        })
    }

    /// A problem whose pattern is the union of the nonzeros of `C` over `frames`.
    pub fn from_frames(
        coordinate_names: Vec<String>,
        unknowns: Vec<Unknown>,
        frames: &[Frame],
    ) -> Result<Self> {
        let (m, n) = (coordinate_names.len(), unknowns.len());
        let mut pattern = Vec::new();
        let mut seen = vec![false; m * n];
        for (k, f) in frames.iter().enumerate() {
            check_frame_shape(k, f, m, n)?;
            for j in 0..n {
                for c in 0..m {
                    if f.c[(c, j)] != 0.0 && !seen[j * m + c] {
                        seen[j * m + c] = true;
                        pattern.push((c, j));
                    }
                }
            }
        }
        Self::new(coordinate_names, unknowns, &pattern)
    }

    /// Leaves coordinate `index` out of the equilibrium (e.g. a coordinate nothing actuates and
    /// whose τ is not to be balanced). Out-of-range indices are an error.
    pub fn exclude_coordinate(&mut self, index: usize) -> Result<()> {
        let m = self.coordinate_names.len();
        match self.excluded.get_mut(index) {
            Some(e) => {
                *e = true;
                self.forbidden = forbidden_mask(&self.columns, &self.excluded);
                Ok(())
            }
            None => Err(RecruitError::DimensionMismatch {
                what: format!("exclude_coordinate({index}): coordinate index must be below"),
                expected: m,
                got: index,
            }),
        }
    }

    /// Number of coordinates (rows of `C`).
    pub fn ncoord(&self) -> usize {
        self.coordinate_names.len()
    }

    /// Number of unknowns (columns of `C`).
    pub fn nunknown(&self) -> usize {
        self.unknowns.len()
    }

    /// The unknowns.
    pub fn unknowns(&self) -> &[Unknown] {
        &self.unknowns
    }

    /// The coordinate names.
    pub fn coordinate_names(&self) -> &[String] {
        &self.coordinate_names
    }

    /// The structural rows of unknown `j`, sorted (all coordinates, excluded ones included).
    pub fn column_pattern(&self, j: usize) -> &[usize] {
        &self.columns[j]
    }

    /// True when coordinate `c` is excluded from the equilibrium.
    pub fn is_excluded(&self, c: usize) -> bool {
        self.excluded[c]
    }

    /// Checks that every coordinate not excluded is actuated by some unknown.
    pub(crate) fn check_actuated(&self) -> Result<()> {
        let mut hit = vec![false; self.ncoord()];
        for col in &self.columns {
            for &c in col {
                hit[c] = true;
            }
        }
        for (c, h) in hit.iter().enumerate() {
            if !h && !self.excluded[c] {
                return Err(RecruitError::UnactuatedCoordinate {
                    index: c,
                    name: self.coordinate_names[c].clone(),
                });
            }
        }
        Ok(())
    }

    /// Checks a frame's shape, finiteness and pattern.
    #[allow(clippy::eq_op)] // `v − v`: 0 for a finite v, NaN otherwise (the one-pass test)
    pub(crate) fn check_frame(&self, k: usize, f: &Frame) -> Result<()> {
        let (m, n) = (self.ncoord(), self.nunknown());
        check_frame_shape(k, f, m, n)?;
        let nf = |what: String| RecruitError::NonFinite {
            frame: k,
            time: f.time,
            what,
        };
        // One pass of arithmetic over the frame, in four lanes that the compiler vectorises:
        // `(v − v) + v·forbidden` is 0 exactly when v is finite and zero or allowed (NaN for a
        // non-finite v), so the lanes' sums of its magnitude stay 0 exactly when the frame is
        // good. On failure the loops below find the first offending entry for the message.
        let mut ok = f.time.is_finite();
        for &t in f.tau.iter() {
            ok &= t.is_finite();
        }
        let (cs, fs) = (f.c.as_slice(), &self.forbidden[..]);
        let mut lanes = [0.0_f64; 4];
        let (c4, f4) = (cs.chunks_exact(4), fs.chunks_exact(4));
        let tail = c4.remainder().iter().zip(f4.remainder());
        for (c, b) in c4.zip(f4) {
            for l in 0..4 {
                lanes[l] += ((c[l] - c[l]) + c[l] * b[l]).abs();
            }
        }
        for (&v, &b) in tail {
            lanes[0] += ((v - v) + v * b).abs();
        }
        ok &= lanes.iter().all(|&s| s == 0.0);
        if ok {
            return Ok(());
        }
        if !f.time.is_finite() {
            return Err(nf("time".into()));
        }
        for c in 0..m {
            if !f.tau[c].is_finite() {
                return Err(nf(format!(
                    "generalized force of coordinate '{}' ({}): check the motion and loads at this time",
                    self.coordinate_names[c], f.tau[c]
                )));
            }
        }
        // Column-major: column j of C is `cs[j m .. (j + 1) m]`. A zero entry is finite and
        // allowed anywhere; the pattern is sorted, so it is walked along with the rows.
        let cs = f.c.as_slice();
        for j in 0..n {
            let col = &self.columns[j];
            let mut next = 0;
            for (c, &v) in cs[j * m..(j + 1) * m].iter().enumerate() {
                if v == 0.0 {
                    continue;
                }
                if !v.is_finite() {
                    return Err(nf(format!(
                        "moment arm × strength of '{}' about coordinate '{}' ({v}): check its path \
                         points and strength in the model",
                        self.unknowns[j].name, self.coordinate_names[c]
                    )));
                }
                if self.excluded[c] {
                    continue;
                }
                while next < col.len() && col[next] < c {
                    next += 1;
                }
                if col.get(next) != Some(&c) {
                    return Err(RecruitError::OutsidePattern {
                        frame: k,
                        time: f.time,
                        coordinate: c,
                        unknown: j,
                        value: v,
                    });
                }
            }
        }
        Ok(())
    }
}

fn check_frame_shape(k: usize, f: &Frame, m: usize, n: usize) -> Result<()> {
    let dm = |what: &str, expected, got| RecruitError::DimensionMismatch {
        what: format!("frame {k} (t = {} s): {what}", f.time),
        expected,
        got,
    };
    if f.c.nrows() != m {
        return Err(dm("rows of C (coordinates)", m, f.c.nrows()));
    }
    if f.c.ncols() != n {
        return Err(dm("columns of C (unknowns)", n, f.c.ncols()));
    }
    if f.tau.len() != m {
        return Err(dm("length of tau", m, f.tau.len()));
    }
    Ok(())
}
