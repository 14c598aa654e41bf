//! Overrides: setup keys set from outside the file (`recruit solve --set window.side=left`,
//! `--model F`, a manifest column `recruitment.criterion`), applied as one more child layer on
//! top of the setup and its bases, before validation.
//!
//! An override is read exactly as the same key in a setup file: its value is parsed as a TOML
//! value and deserialized into the setup schema (unknown keys, wrong types and values that are
//! wrong on their own are refused, with the per-value checks of the file), then the merged
//! setup is validated as a whole. A value that is not valid TOML, or whose TOML reading does
//! not fit the key, is taken as a string, so `recruitment.criterion=linear` and
//! `model.file=../data/model.osim` need no quotes. Errors name the override's origin (the
//! option or the manifest cell), the key and the value.

use super::schema::SetupFile;
use super::{Setup, SetupError};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Keys whose values are paths (relative ones are taken relative to [`Override::base_dir`]).
const PATH_KEYS: [&str; 6] = [
    "model.file",
    "model.actuators",
    "motion.file",
    "loads.grf",
    "loads.external_loads",
    "output.dir",
];

/// One setup key set from outside the setup file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Override {
    /// The key in dotted form, as `[section] key` in the file: `window.side`,
    /// `recruitment.criterion`, `motion.columns.knee_angle_r.sign`.
    pub key: String,
    /// The value as written (a TOML value, or a bare string).
    pub value: String,
    /// Where the override was given, for messages: `--set`, `--model`,
    /// `trials.csv:4 column window.side`.
    pub origin: String,
    /// Folder that relative paths (`model.file`, `motion.file`, `loads.grf`,
    /// `loads.external_loads`, `model.actuators`, `output.dir`) are relative to; `None`: the
    /// current folder.
    pub base_dir: Option<PathBuf>,
}

impl Override {
    /// An override of `key` with `value` given at `origin`, paths relative to the current
    /// folder.
    pub fn new(
        key: impl Into<String>,
        value: impl Into<String>,
        origin: impl Into<String>,
    ) -> Self {
        Override {
            key: key.into(),
            value: value.into(),
            origin: origin.into(),
            base_dir: None,
        }
    }

    /// Parses `key=value` (as `--set` takes it).
    pub fn parse_assignment(text: &str, origin: &str) -> Result<Self, SetupError> {
        match text.split_once('=') {
            Some((k, v)) if !k.trim().is_empty() => Ok(Override::new(k.trim(), v, origin)),
            _ => Err(SetupError::Override {
                origin: origin.to_string(),
                key: text.to_string(),
                value: String::new(),
                message:
                    "expected KEY=VALUE with KEY a setup key in dotted form, e.g. window.side=left"
                        .into(),
            }),
        }
    }

    fn error(&self, message: impl Into<String>) -> SetupError {
        SetupError::Override {
            origin: self.origin.clone(),
            key: self.key.clone(),
            value: self.value.clone(),
            message: message.into(),
        }
    }

    /// The key's segments, checked.
    fn segments(&self) -> Result<Vec<&str>, SetupError> {
        let segs: Vec<&str> = self.key.split('.').map(str::trim).collect();
        if segs.iter().any(|s| s.is_empty()) {
            return Err(self.error("a key in dotted form has no empty parts (e.g. window.side)"));
        }
        if segs == ["base"] {
            return Err(self.error(
                "base cannot be overridden: give the setup file that names the base you want",
            ));
        }
        Ok(segs)
    }

    /// The value as TOML: the TOML reading when it parses and fits the key, else a string.
    fn toml_value(&self, segs: &[&str]) -> Result<toml::Value, SetupError> {
        let raw = self.value.trim();
        let parsed = toml::from_str::<toml::Table>(&format!("v = {raw}"))
            .ok()
            .and_then(|mut t| t.remove("v"));
        let as_string = toml::Value::String(raw.to_string());
        let candidates: Vec<toml::Value> = match parsed {
            Some(v @ toml::Value::String(_)) => vec![v],
            Some(v) => vec![v, as_string],
            None => vec![as_string],
        };
        let mut first_error = None;
        for v in candidates {
            let v = self.resolve_paths(v);
            match check_alone(segs, v.clone()) {
                Ok(()) => return Ok(v),
                Err(m) => {
                    first_error.get_or_insert(m);
                }
            }
        }
        Err(self.error(first_error.unwrap_or_default()))
    }

    /// Makes relative paths absolute against `base_dir` (for the path keys).
    fn resolve_paths(&self, v: toml::Value) -> toml::Value {
        let Some(dir) = &self.base_dir else {
            return v;
        };
        if !PATH_KEYS.contains(&self.key.as_str()) {
            return v;
        }
        let join = |s: String| {
            if Path::new(&s).is_relative() {
                dir.join(&s).to_string_lossy().into_owned()
            } else {
                s
            }
        };
        match v {
            toml::Value::String(s) => toml::Value::String(join(s)),
            toml::Value::Array(a) => toml::Value::Array(
                a.into_iter()
                    .map(|x| match x {
                        toml::Value::String(s) => toml::Value::String(join(s)),
                        other => other,
                    })
                    .collect(),
            ),
            other => other,
        }
    }
}

/// Inserts `value` at `segs` into `table`.
fn insert(table: &mut toml::Table, segs: &[&str], value: toml::Value) -> Result<(), String> {
    let (last, parents) = segs.split_last().ok_or("empty key")?;
    let mut t = table;
    for (i, s) in parents.iter().enumerate() {
        let entry = t
            .entry(s.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry.as_table_mut().ok_or_else(|| {
            format!(
                "{} is set to a value by another override, so it has no key {}",
                segs[..=i].join("."),
                segs[i + 1..].join(".")
            )
        })?;
    }
    t.insert(last.to_string(), value);
    Ok(())
}

/// A setup layer holding only `segs = value`, read as a setup file: the parser's message
/// when the key is unknown or the value does not fit it.
fn check_alone(segs: &[&str], value: toml::Value) -> Result<(), String> {
    let mut t = toml::Table::new();
    insert(&mut t, segs, value)?;
    layer(t).map(|_| ())
}

fn layer(t: toml::Table) -> Result<SetupFile, String> {
    SetupFile::deserialize(toml::Value::Table(t)).map_err(|e| e.message().to_string())
}

/// The overrides as one setup layer (a child setup holding only the overridden keys).
pub(super) fn override_layer(overrides: &[Override]) -> Result<SetupFile, SetupError> {
    let mut table = toml::Table::new();
    for o in overrides {
        let segs = o.segments()?;
        let v = o.toml_value(&segs)?;
        insert(&mut table, &segs, v).map_err(|m| o.error(m))?;
    }
    layer(table).map_err(|m| SetupError::Override {
        origin: overrides
            .iter()
            .map(|o| o.origin.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        key: overrides
            .iter()
            .map(|o| o.key.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        value: String::new(),
        message: m,
    })
}

/// A validation error about a key that an override set, restated as that override's error
/// (so the message names the option or manifest cell, not only the setup file).
pub(super) fn locate(e: SetupError, overrides: &[Override]) -> SetupError {
    let SetupError::Invalid {
        path,
        section,
        key,
        value,
        message,
    } = e
    else {
        return e;
    };
    let full = format!("{section}.{key}");
    let hit = overrides.iter().rev().find(|o| {
        o.key == full
            || o.key.starts_with(&format!("{full}."))
            || full.starts_with(&format!("{}.", o.key))
    });
    match hit {
        Some(o) => SetupError::Override {
            origin: o.origin.clone(),
            key: o.key.clone(),
            value: value.clone(),
            message: format!("{message} (overriding {path})"),
        },
        None => SetupError::Invalid {
            path,
            section,
            key,
            value,
            message,
        },
    }
}

/// Reads a setup file with its `base` chain, applies `overrides` on top (in order: a later
/// override of the same key wins), and validates the result. Without overrides this is
/// [`super::read_setup`].
pub fn read_setup_with(path: &Path, overrides: &[Override]) -> Result<Setup, SetupError> {
    let merged = super::read_merged(path)?;
    if overrides.is_empty() {
        return super::validate::validate(path, merged);
    }
    let mut top = override_layer(overrides)?;
    top.inherit(&merged);
    super::validate::validate(path, top).map_err(|e| locate(e, overrides))
}
