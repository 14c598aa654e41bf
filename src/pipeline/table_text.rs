//! The text of a run's tables, built quickly: each matrix's numbers are formatted once
//! ([`Cells`]) and the CSV and `.sto` files that show them (a muscle force appears in
//! `muscle_forces.csv`, `muscle_forces.sto` and `forces.sto`) are assembled from the formatted
//! cells and written with one call each. The bytes are those of [`crate::motion::write_csv`]
//! and [`crate::motion::write_sto`].

use super::PipelineError;
use crate::motion::{MotionError, push_f64};
use nalgebra::DMatrix;
use std::path::Path;

/// The numbers of a frames × columns table, formatted as the table writers format them
/// (shortest round trip, `NaN` for missing values), row by row.
#[derive(Clone, Debug, Default)]
pub(crate) struct Cells {
    text: String,
    /// End of each cell in `text`, row-major.
    ends: Vec<usize>,
    rows: usize,
    cols: usize,
}

impl Cells {
    /// Formats `rows × cols` values `value(row, col)`.
    fn new(rows: usize, cols: usize, value: impl Fn(usize, usize) -> f64) -> Self {
        let mut text = String::with_capacity(rows * cols * 20);
        let mut ends = Vec::with_capacity(rows * cols);
        for f in 0..rows {
            for c in 0..cols {
                push_f64(&mut text, value(f, c));
                ends.push(text.len());
            }
        }
        Self {
            text,
            ends,
            rows,
            cols,
        }
    }

    /// The cells of a matrix.
    pub(crate) fn of_matrix(m: &DMatrix<f64>) -> Self {
        Self::new(m.nrows(), m.ncols(), |f, c| m[(f, c)])
    }

    /// The cells of one column.
    pub(crate) fn of_column(v: &[f64]) -> Self {
        Self::new(v.len(), 1, |f, _| v[f])
    }

    /// Appends row `f`, each cell preceded by `sep`.
    fn push_row(&self, out: &mut Vec<u8>, f: usize, sep: u8) {
        let first = f * self.cols;
        let mut start = if first == 0 { 0 } else { self.ends[first - 1] };
        for &end in &self.ends[first..first + self.cols] {
            out.push(sep);
            out.extend_from_slice(&self.text.as_bytes()[start..end]);
            start = end;
        }
    }
}

/// The columns of `parts` side by side, checked as the table writers check them (one value
/// per time, no infinity).
fn check(
    file: &str,
    time: &[f64],
    labels: &[String],
    parts: &[&DMatrix<f64>],
) -> Result<(), MotionError> {
    let columns: Vec<&[f64]> = parts
        .iter()
        .flat_map(|m| (0..m.ncols()).map(|c| &m.as_slice()[c * m.nrows()..(c + 1) * m.nrows()]))
        .collect();
    crate::motion::check_table_shape(file, time, labels, &columns)
}

/// Rows after the labels: time, then the cells of each part.
fn push_rows(out: &mut Vec<u8>, time: &Cells, parts: &[&Cells], sep: u8) {
    // The exact size, reserved once: growing a 200 kB table by doubling copied it ~10 times.
    let cells: usize = parts.iter().map(|p| p.text.len() + p.ends.len()).sum();
    out.reserve(time.text.len() + cells + time.rows);
    for f in 0..time.rows {
        let start = if f == 0 { 0 } else { time.ends[f - 1] };
        out.extend_from_slice(&time.text.as_bytes()[start..time.ends[f]]);
        for p in parts {
            p.push_row(out, f, sep);
        }
        out.push(b'\n');
    }
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), MotionError> {
    std::fs::write(path, bytes).map_err(|source| MotionError::Io {
        file: path.display().to_string(),
        source,
    })
}

/// A table to write: its time column, labels and the matrices side by side (frames × their
/// columns), with the same matrices formatted.
pub(crate) struct TableText<'a> {
    /// Time, s.
    pub time: (&'a [f64], &'a Cells),
    /// Column labels after `time`.
    pub labels: &'a [String],
    /// The matrices, with their cells.
    pub parts: Vec<(&'a DMatrix<f64>, &'a Cells)>,
}

impl TableText<'_> {
    fn matrices(&self) -> Vec<&DMatrix<f64>> {
        self.parts.iter().map(|p| p.0).collect()
    }

    fn cells(&self) -> Vec<&Cells> {
        self.parts.iter().map(|p| p.1).collect()
    }

    /// Writes the table as [`crate::motion::write_csv`] does (no comments).
    pub(crate) fn write_csv(&self, path: &Path) -> Result<(), PipelineError> {
        let file = path.display().to_string();
        check(&file, self.time.0, self.labels, &self.matrices())?;
        let mut header = csv::Writer::from_writer(Vec::new());
        let csv_err = |e: csv::Error| MotionError::Csv {
            file: file.clone(),
            line: 0,
            message: e.to_string(),
        };
        header
            .write_record(std::iter::once("time").chain(self.labels.iter().map(String::as_str)))
            .map_err(csv_err)?;
        let mut out = header
            .into_inner()
            .map_err(|e| csv_err(csv::Error::from(e.into_error())))?;
        push_rows(&mut out, self.time.1, &self.cells(), b',');
        Ok(write(path, &out)?)
    }

    /// Writes the table as [`crate::motion::write_sto`] does, with `inDegrees=no`.
    pub(crate) fn write_sto(&self, path: &Path, name: &str) -> Result<(), PipelineError> {
        let file = path.display().to_string();
        check(&file, self.time.0, self.labels, &self.matrices())?;
        let name = if name.trim().is_empty() {
            "recruit"
        } else {
            name.trim()
        };
        let mut out = format!(
            "{name}\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader\ntime",
            self.time.0.len(),
            self.labels.len() + 1,
        )
        .into_bytes();
        for l in self.labels {
            out.push(b'\t');
            out.extend_from_slice(l.as_bytes());
        }
        out.push(b'\n');
        push_rows(&mut out, self.time.1, &self.cells(), b'\t');
        Ok(write(path, &out)?)
    }
}
