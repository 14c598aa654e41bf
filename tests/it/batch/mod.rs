//! Many trials (issue 13): setup overrides, and `recruit batch` — resume after a rerun or a
//! kill, failures that stay per trial, shards and their merge.

mod overrides;
mod runs;

use crate::common::cli::repo;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `to` as a path relative to the folder `from` (both absolute), so manifests in scratch
/// folders name the repository's setups relatively, as users write them.
pub fn relative(from: &Path, to: &Path) -> PathBuf {
    let from: Vec<_> = from.components().collect();
    let to_c: Vec<_> = to.components().collect();
    let common = from.iter().zip(&to_c).take_while(|(a, b)| a == b).count();
    let mut p = PathBuf::new();
    for _ in common..from.len() {
        p.push("..");
    }
    for c in &to_c[common..] {
        p.push(c.as_os_str());
    }
    p
}

/// Writes a manifest `name` in `dir`: header, then rows whose `{setupN}` placeholders become
/// the relative path to `problems/setupN.toml`.
pub fn manifest(dir: &Path, name: &str, header: &str, rows: &[String]) -> PathBuf {
    let mut text = format!("{header}\n");
    for r in rows {
        let mut r = r.clone();
        for n in 1..=5 {
            let rel = relative(dir, &repo(&format!("problems/setup{n}.toml")));
            r = r.replace(&format!("{{setup{n}}}"), &rel.to_string_lossy());
        }
        text.push_str(&r);
        text.push('\n');
    }
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The seed's five setups × two criteria, plots off (the test is about the batch, not the
/// figures).
pub fn seed_rows() -> Vec<String> {
    let mut rows = Vec::new();
    for n in 1..=5 {
        for c in ["minmax-strict", "quadratic"] {
            rows.push(format!("setup{n}-{c},{{setup{n}}},{c},false"));
        }
    }
    rows
}

/// Header of [`seed_rows`].
pub const SEED_HEADER: &str = "id,setup,recruitment.criterion,output.plots";

/// Runs `recruit batch` with `args`.
pub fn batch(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_recruit"))
        .arg("batch")
        .args(args)
        .output()
        .expect("recruit runs")
}

/// `batch_summary.csv` of `out` as rows of cells.
pub fn summary(out: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(out.join("batch_summary.csv")).expect("summary written");
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(text.as_bytes());
    r.records()
        .map(|x| x.unwrap().iter().map(str::to_string).collect())
        .collect()
}

/// Columns of the summary that hold wall times.
pub fn is_timing(column: &str) -> bool {
    column.starts_with("time_")
}

/// The summary without its timing columns (and, with `status`, without the status column).
pub fn deterministic(rows: &[Vec<String>], status: bool) -> Vec<Vec<String>> {
    let header = rows[0].clone();
    rows.iter()
        .map(|r| {
            r.iter()
                .zip(&header)
                .filter(|(_, h)| !is_timing(h) && (status || *h != "status"))
                .map(|(c, _)| c.clone())
                .collect()
        })
        .collect()
}

/// Every file under the trial directories of `out` (relative path → bytes), without the
/// timing files, temporary folders and the summary.
pub fn trial_files(out: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let mut m = std::collections::BTreeMap::new();
    for e in std::fs::read_dir(out).unwrap().flatten() {
        let p = e.path();
        if !p.is_dir() {
            continue;
        }
        assert!(
            !e.file_name().to_string_lossy().starts_with('.'),
            "leftover temporary folder {}",
            p.display()
        );
        for f in std::fs::read_dir(&p).unwrap().flatten() {
            if f.file_name() == "timing.json" {
                continue;
            }
            m.insert(
                p.strip_prefix(out).unwrap().join(f.file_name()),
                std::fs::read(f.path()).unwrap(),
            );
        }
    }
    m
}
