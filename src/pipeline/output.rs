//! Writing results: the run directory (atomic, marked, replaced as a whole on a rerun), time
//! tables (time first, one column per name) as CSV with a `<name>.meta.json` beside them, and
//! OpenSim `.sto`.
//!
//! A run is written into a temporary sibling of `--out` and moved into place at the end
//! ([`RunDir`]), so a failed run leaves the previous results untouched and a rerun never leaves
//! stale files (a PNG of another criterion) beside the new ones. The run directory carries a
//! [`RUN_MARKER`] file that lists what the run wrote; only a directory holding such a marker,
//! an empty directory or a missing one is accepted as `--out`: any other non-empty directory is
//! refused, so a user's files are never deleted (`--out .` is safe).

use super::PipelineError;
use crate::motion::{write_csv, write_sto};
use nalgebra::DMatrix;
use std::path::{Path, PathBuf};

/// Name of the file that marks a run directory (and lists the entries the run wrote).
pub const RUN_MARKER: &str = ".recruit-run";

const MARKER_HEADER: &str =
    "# recruit run directory: the next run into this folder replaces the entries listed below";

fn io(path: &Path, source: std::io::Error) -> PipelineError {
    PipelineError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// A run directory being written: results go into [`RunDir::path`] (a temporary sibling of the
/// output folder) and [`RunDir::finish`] moves them into place. Dropping it unfinished (an
/// error) removes the temporary folder and leaves the output folder as it was.
#[derive(Debug)]
pub struct RunDir {
    /// The output folder as given (for messages and file names).
    given: PathBuf,
    /// The same, absolute.
    out: PathBuf,
    tmp: PathBuf,
    /// Where the previous run's entries are moved before they are removed.
    aside: PathBuf,
    /// Entries of the previous run (from its marker), `None` when `out` does not exist.
    previous: Option<Vec<String>>,
    command: String,
    done: bool,
}

/// Entries of a directory, without the marker.
fn entries(dir: &Path) -> Result<Vec<String>, PipelineError> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).map_err(|e| io(dir, e))? {
        let e = e.map_err(|e| io(dir, e))?;
        let n = e.file_name().to_string_lossy().into_owned();
        if n != RUN_MARKER {
            v.push(n);
        }
    }
    v.sort();
    Ok(v)
}

/// The entries a marker lists.
fn read_marker(path: &Path) -> Result<Vec<String>, PipelineError> {
    let text = std::fs::read_to_string(path).map_err(|e| io(path, e))?;
    Ok(text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        // A marker is ours, but never follow a name out of the directory.
        .filter(|l| !l.contains('/') && !l.contains('\\') && *l != "." && *l != "..")
        .map(str::to_string)
        .collect())
}

impl RunDir {
    /// Checks that `out` can take the run of `command` (e.g. `"recruit solve"`) and creates the
    /// temporary folder. Call it before any computation: an `--out` that cannot be created, or
    /// that holds files of someone else, fails here.
    ///
    /// `out` is accepted when it does not exist (its parents are created), is an empty
    /// directory, or is a directory that an earlier run marked with [`RUN_MARKER`].
    pub fn prepare(out: &Path, command: &str) -> Result<Self, PipelineError> {
        let previous = if out.exists() {
            if !out.is_dir() {
                return Err(PipelineError::Input(format!(
                    "--out {}: is a file, not a folder",
                    out.display()
                )));
            }
            let marker = out.join(RUN_MARKER);
            if marker.is_file() {
                Some(read_marker(&marker)?)
            } else {
                let found = entries(out)?;
                if !found.is_empty() {
                    let shown: Vec<&str> = found.iter().take(5).map(String::as_str).collect();
                    return Err(PipelineError::Input(format!(
                        "--out {}: the folder is not empty and is not a recruit run folder (it has no {RUN_MARKER} marker; holds {}{}); recruit never deletes files it did not write: give an empty or new folder",
                        out.display(),
                        shown.join(", "),
                        if found.len() > 5 { ", …" } else { "" }
                    )));
                }
                Some(Vec::new())
            }
        } else {
            None
        };
        // The temporary folder is a sibling, on the same file system, so the final moves are
        // renames. `--out .` has the current folder's parent as parent.
        let abs = if out.is_absolute() {
            out.to_path_buf()
        } else {
            std::env::current_dir().map_err(|e| io(out, e))?.join(out)
        };
        let abs = normalise(&abs);
        let parent = abs.parent().map(Path::to_path_buf).ok_or_else(|| {
            PipelineError::Input(format!(
                "--out {}: cannot write a run into the root folder",
                out.display()
            ))
        })?;
        std::fs::create_dir_all(&parent).map_err(|e| io(&parent, e))?;
        let name = abs
            .file_name()
            .map_or("out".into(), |n| n.to_string_lossy().into_owned());
        let tmp = parent.join(format!(".{name}.recruit-tmp-{}", std::process::id()));
        let aside = parent.join(format!(".{name}.recruit-old-{}", std::process::id()));
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).map_err(|e| io(&tmp, e))?;
        }
        std::fs::create_dir(&tmp).map_err(|e| io(&tmp, e))?;
        Ok(RunDir {
            given: out.to_path_buf(),
            out: abs,
            tmp,
            aside,
            previous,
            command: command.to_string(),
            done: false,
        })
    }

    /// Where the run writes its files (the temporary folder).
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// The output folder the run ends up in (as given).
    #[allow(clippy::misnamed_getters)] // `out` is the destination; `tmp` is where files go first
    pub fn out(&self) -> &Path {
        &self.given
    }

    /// A file written under [`RunDir::path`] as it is named once the run is in place.
    pub fn final_path(&self, written: &Path) -> PathBuf {
        written
            .strip_prefix(&self.tmp)
            .map_or_else(|_| written.to_path_buf(), |rel| self.given.join(rel))
    }

    /// What a failed run says about the output folder.
    pub fn untouched_note(&self) -> String {
        match &self.previous {
            Some(p) if !p.is_empty() => format!(
                "nothing was written: the previous results in {} are untouched",
                self.given.display()
            ),
            _ => format!("nothing was written to {}", self.given.display()),
        }
    }

    /// Writes the marker and moves the run into place, replacing the previous run's entries
    /// (and only those). Returns the output folder.
    pub fn finish(mut self) -> Result<PathBuf, PipelineError> {
        let written = entries(&self.tmp)?;
        let mut marker = format!("{MARKER_HEADER}\n# written by {}\n", self.command);
        for n in &written {
            marker.push_str(n);
            marker.push('\n');
        }
        let mpath = self.tmp.join(RUN_MARKER);
        std::fs::write(&mpath, marker).map_err(|e| io(&mpath, e))?;
        match self.previous.take() {
            None => std::fs::rename(&self.tmp, &self.out).map_err(|e| io(&self.out, e))?,
            Some(old) => {
                // Move the previous run aside (into a sibling removed at the end), then the
                // new entries in: the folder itself stays (it may be the current folder).
                let aside = self.aside.clone();
                if aside.exists() {
                    std::fs::remove_dir_all(&aside).map_err(|e| io(&aside, e))?;
                }
                std::fs::create_dir(&aside).map_err(|e| io(&aside, e))?;
                for n in old.iter().map(String::as_str).chain([RUN_MARKER]) {
                    let from = self.out.join(n);
                    if from.symlink_metadata().is_ok() {
                        std::fs::rename(&from, aside.join(n)).map_err(|e| io(&from, e))?;
                    }
                }
                for n in written.iter().map(String::as_str).chain([RUN_MARKER]) {
                    let to = self.out.join(n);
                    if to.symlink_metadata().is_ok() {
                        // A file of the user's with the name of one of ours: keep it aside.
                        let keep = self.out.join(format!("{n}.recruit-replaced"));
                        std::fs::rename(&to, &keep).map_err(|e| io(&to, e))?;
                    }
                    std::fs::rename(self.tmp.join(n), &to).map_err(|e| io(&to, e))?;
                }
                std::fs::remove_dir_all(&aside).map_err(|e| io(&aside, e))?;
                std::fs::remove_dir(&self.tmp).map_err(|e| io(&self.tmp, e))?;
            }
        }
        self.done = true;
        Ok(self.given.clone())
    }
}

impl Drop for RunDir {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}

/// `a/./b/../c` → `a/c` without touching the file system (the folder may not exist yet).
fn normalise(p: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

fn columns(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.ncols())
        .map(|c| m.column(c).iter().copied().collect())
        .collect()
}

/// What `<name>.meta.json` says about a CSV table.
#[derive(serde::Serialize)]
struct TableMeta<'a> {
    file: String,
    description: &'a [&'a str],
    #[serde(skip_serializing_if = "Option::is_none")]
    time: Option<&'static str>,
    columns: &'a [String],
    read_with: String,
}

/// Writes `time` and the columns of `values` (frames × names) as a plain CSV (one header line,
/// no comments: `pandas.read_csv(path)` reads it without options) and its units, conventions
/// and provenance (`comments`) as `<stem>.meta.json` beside it.
pub fn write_matrix_csv(
    path: &Path,
    comments: &[&str],
    time: &[f64],
    names: &[String],
    values: &DMatrix<f64>,
) -> Result<(), PipelineError> {
    let cols = columns(values);
    write_csv(path, &[], time, names, &cols)?;
    if !comments.is_empty() {
        write_meta(path, comments, names, true)?;
    }
    Ok(())
}

/// Writes `<stem>.meta.json` for the CSV `path`: `comments` (units, conventions), the column
/// names after `time` (or all columns when the table has no `time` column: `time_first` false).
pub fn write_meta(
    path: &Path,
    comments: &[&str],
    names: &[String],
    time_first: bool,
) -> Result<(), PipelineError> {
    let file = path
        .file_name()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned());
    let meta = TableMeta {
        read_with: format!("pandas.read_csv(\"{file}\")"),
        file,
        description: comments,
        time: time_first.then_some("s (column time, first)"),
        columns: names,
    };
    let mpath = path.with_extension("meta.json");
    let json =
        serde_json::to_string_pretty(&meta).map_err(|e| PipelineError::Input(e.to_string()))?;
    std::fs::write(&mpath, json).map_err(|e| io(&mpath, e))
}

/// Writes the same as an OpenSim `.sto` (SI units, `inDegrees=no`).
pub fn write_matrix_sto(
    path: &Path,
    name: &str,
    time: &[f64],
    names: &[String],
    values: &DMatrix<f64>,
) -> Result<(), PipelineError> {
    let cols = columns(values);
    write_sto(path, name, time, names, &cols, false)?;
    Ok(())
}

/// Renders `figure` as `<dir>/<stem>.png` and `<dir>/<stem>.svg`.
pub fn save_figure(
    figure: &crate::report::Figure,
    dir: &Path,
    stem: &str,
    size: (u32, u32),
) -> Result<(), PipelineError> {
    // PNG and SVG in parallel; the PNG's error first.
    let (png, svg) = rayon::join(
        || crate::report::render_png(figure, dir.join(format!("{stem}.png")), size),
        || crate::report::render_svg(figure, dir.join(format!("{stem}.svg")), size),
    );
    png?;
    svg?;
    Ok(())
}

/// Renders several figures in parallel (one thread per figure); returns the PNG paths.
pub fn save_figures(
    figures: &[(String, crate::report::Figure, (u32, u32))],
    dir: &Path,
) -> Result<Vec<PathBuf>, PipelineError> {
    use rayon::prelude::*;
    figures
        .par_iter()
        .map(|(stem, fig, size)| {
            save_figure(fig, dir, stem, *size)?;
            Ok(dir.join(format!("{stem}.png")))
        })
        .collect()
}

/// Writes each `(name, text)` as the file `dir/name`, appending the paths written to `files`.
pub(crate) fn write_texts(
    dir: &Path,
    texts: [(&str, String); 2],
    files: &mut Vec<PathBuf>,
) -> Result<(), PipelineError> {
    for (name, text) in texts {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|source| PipelineError::Io {
            path: p.display().to_string(),
            source,
        })?;
        files.push(p);
    }
    Ok(())
}

/// Creates an output folder.
pub fn create_dir(dir: &Path) -> Result<(), PipelineError> {
    std::fs::create_dir_all(dir).map_err(|source| PipelineError::Io {
        path: dir.display().to_string(),
        source,
    })
}
