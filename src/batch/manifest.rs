//! The batch manifest: a CSV file with one row per trial, columns `id` and `setup` (a setup
//! file, relative to the manifest) first, then any setup key in dotted form whose cells
//! override that key for the row (an empty cell overrides nothing). Paths in cells are
//! relative to the manifest. Lines starting with `#` are comments.
//!
//! ```text
//! id,setup,recruitment.criterion,window.side
//! s01-right,problems/setup5.toml,minmax-strict,right
//! s01-left,problems/setup5.toml,linear,left
//! ```

use super::BatchError;
use crate::setup::Override;
use std::path::{Path, PathBuf};

/// One trial of a manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct ManifestRow {
    /// Position among the manifest's rows, from 0 (what `--shard` counts).
    pub index: usize,
    /// Line in the manifest file, from 1.
    pub line: usize,
    /// The trial's id (unique in the manifest; names its output directory).
    pub id: String,
    /// The `setup` cell as written.
    pub setup_cell: String,
    /// The setup file, relative to the manifest resolved.
    pub setup: PathBuf,
    /// The row's overrides (non-empty cells after `setup`), in column order.
    pub overrides: Vec<Override>,
}

/// A read manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct Manifest {
    /// The manifest file.
    pub path: PathBuf,
    /// Override keys (columns after `id` and `setup`).
    pub keys: Vec<String>,
    /// Rows in file order.
    pub rows: Vec<ManifestRow>,
}

/// Which rows one process of a job array runs: every `count`-th row starting at `index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0..count`.
    pub index: usize,
    /// Number of shards, ≥ 1.
    pub count: usize,
}

impl Default for Shard {
    /// The whole manifest (`0/1`).
    fn default() -> Self {
        Shard { index: 0, count: 1 }
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    /// `K/N` with `0 ≤ K < N` (e.g. `$SLURM_ARRAY_TASK_ID/8`).
    fn from_str(s: &str) -> Result<Self, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("'{s}': expected K/N, e.g. 0/4 (shard K of N, from 0)"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| format!("'{s}': K = '{k}' is not a whole number ≥ 0"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("'{s}': N = '{n}' is not a whole number ≥ 1"))?;
        if n == 0 || k >= n {
            return Err(format!(
                "'{s}': need 0 ≤ K < N (shards are numbered 0 to N-1, as Slurm's --array=0-(N-1))"
            ));
        }
        Ok(Shard { index: k, count: n })
    }
}

impl Manifest {
    /// The rows of `shard`, in file order.
    pub fn shard(&self, shard: Shard) -> Vec<&ManifestRow> {
        self.rows
            .iter()
            .filter(|r| r.index % shard.count == shard.index)
            .collect()
    }
}

/// Whether `id` can name a directory on every platform: letters, digits, `-`, `_`, `.`, not
/// starting with `.`.
fn check_id(id: &str) -> Result<(), String> {
    if id.is_empty() {
        return Err("the id is empty: every row needs an id".into());
    }
    if id.starts_with('.') {
        return Err(format!(
            "id '{id}' starts with '.': ids name folders, which would be hidden"
        ));
    }
    if let Some(c) = id
        .chars()
        .find(|c| !(c.is_alphanumeric() || matches!(c, '-' | '_' | '.')))
    {
        return Err(format!(
            "id '{id}' holds {c:?}: ids name folders, use letters, digits, '-', '_' and '.'"
        ));
    }
    Ok(())
}

/// Reads a manifest. Errors (a missing `id`/`setup` header, a duplicate or unusable id, a
/// row with another number of cells) name the file and line; problems of one row's setup or
/// overrides are not checked here but when the trial runs, so that they fail that trial alone.
pub fn read_manifest(path: &Path) -> Result<Manifest, BatchError> {
    let err = |line: usize, message: String| BatchError::Manifest {
        path: path.display().to_string(),
        line,
        message,
    };
    let text = crate::io::read_input_text(path).map_err(|source| BatchError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut records = reader.records();
    let header = match records.next() {
        Some(Ok(h)) => h,
        Some(Err(e)) => {
            return Err(err(
                e.position().map_or(1, |p| p.line() as usize),
                e.to_string(),
            ));
        }
        None => {
            return Err(err(
                1,
                "empty manifest: expected a header id,setup,<setup keys…>".into(),
            ));
        }
    };
    let hline = header.position().map_or(1, |p| p.line() as usize);
    let names: Vec<String> = header.iter().map(str::to_string).collect();
    if names.len() < 2 || names[0] != "id" || names[1] != "setup" {
        return Err(err(
            hline,
            format!(
                "the header is '{}': it must start with id,setup, then the setup keys to override in dotted form (e.g. recruitment.criterion)",
                names.join(",")
            ),
        ));
    }
    let keys: Vec<String> = names[2..].to_vec();
    for (i, k) in keys.iter().enumerate() {
        if k.is_empty() {
            return Err(err(hline, format!("column {} has no name", i + 3)));
        }
        if keys[..i].contains(k) || k == "id" || k == "setup" {
            return Err(err(hline, format!("column '{k}' appears twice")));
        }
    }
    let mut rows: Vec<ManifestRow> = Vec::new();
    let mut lines: std::collections::BTreeMap<String, usize> = Default::default();
    for rec in records {
        let rec =
            rec.map_err(|e| err(e.position().map_or(0, |p| p.line() as usize), e.to_string()))?;
        let line = rec.position().map_or(0, |p| p.line() as usize);
        if rec.iter().all(str::is_empty) {
            continue;
        }
        if rec.len() != names.len() {
            return Err(err(
                line,
                format!(
                    "{} cells where the header has {} ({})",
                    rec.len(),
                    names.len(),
                    names.join(",")
                ),
            ));
        }
        let id = rec[0].to_string();
        check_id(&id).map_err(|m| err(line, m))?;
        if let Some(other) = lines.insert(id.clone(), line) {
            return Err(err(
                line,
                format!("id '{id}' is also the id of line {other}: ids must be unique"),
            ));
        }
        let setup_cell = rec[1].to_string();
        let overrides = keys
            .iter()
            .zip(rec.iter().skip(2))
            .filter(|(_, v)| !v.is_empty())
            .map(|(k, v)| Override {
                key: k.clone(),
                value: v.to_string(),
                origin: format!("{}:{line} (row '{id}', column {k})", path.display()),
                base_dir: Some(dir.clone()),
            })
            .collect();
        rows.push(ManifestRow {
            index: rows.len(),
            line,
            setup: dir.join(&setup_cell),
            setup_cell,
            id,
            overrides,
        });
    }
    Ok(Manifest {
        path: path.to_path_buf(),
        keys,
        rows,
    })
}
