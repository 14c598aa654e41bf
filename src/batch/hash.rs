//! The content hash that names a trial's directory: the validated setup (with its bases and
//! overrides, without `[output]`), the bytes of every input file, and recruit's version.
//!
//! FNV-1a, 64 bits, written here rather than taken from a crate: it is a few lines, stable
//! across platforms, Rust versions and runs (unlike `std`'s `DefaultHasher`), and the hash is
//! not a security boundary but a cache key, where 64 bits make an accidental collision among
//! a million trials about one in 10⁸.

use crate::setup::{LoadsChoice, Setup};
use std::path::{Path, PathBuf};

/// FNV-1a over bytes (64-bit offset basis and prime).
#[derive(Debug, Clone, Copy)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    /// Adds `bytes`.
    pub fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// Adds a length-prefixed field (so that `ab`+`c` and `a`+`bc` differ).
    pub fn field(&mut self, bytes: &[u8]) {
        self.write(&(bytes.len() as u64).to_le_bytes());
        self.write(bytes);
    }

    /// The hash so far.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

/// Every file a setup reads: model, actuator files, motion, loads (an ExternalLoads `.xml`
/// and the data file it names).
pub fn input_files(setup: &Setup) -> Vec<PathBuf> {
    let mut v = vec![setup.model_file.clone()];
    v.extend(setup.actuator_files.iter().cloned());
    v.push(setup.motion_file.clone());
    match &setup.loads {
        LoadsChoice::None => {}
        LoadsChoice::Table(p) => v.push(p.clone()),
        LoadsChoice::ExternalLoads(p) => {
            v.push(p.clone());
            if let Some(d) = external_loads_datafile(p) {
                v.push(d);
            }
        }
    }
    v
}

/// The `datafile` an OpenSim ExternalLoads file names (relative to it), if it can be read.
fn external_loads_datafile(path: &Path) -> Option<PathBuf> {
    let text = std::fs::read_to_string(path).ok()?;
    let doc = roxmltree::Document::parse(&text).ok()?;
    let node = doc.descendants().find(|n| n.has_tag_name("datafile"))?;
    let name = node.text()?.trim();
    Some(path.parent().unwrap_or(Path::new(".")).join(name))
}

fn file_name(p: &Path) -> PathBuf {
    p.file_name().map_or_else(PathBuf::new, PathBuf::from)
}

/// The trial hash of a validated setup. Paths enter by file name only (the contents are
/// hashed), so moving a data tree keeps the hashes; `[output]` (folder, plots, `.sto`) does not
/// enter. Fails when an input file cannot be read.
pub fn trial_hash(setup: &Setup) -> Result<u64, (PathBuf, std::io::Error)> {
    let mut s = setup.clone();
    s.path = file_name(&s.path);
    s.model_file = file_name(&s.model_file);
    s.motion_file = file_name(&s.motion_file);
    s.actuator_files = s.actuator_files.iter().map(|p| file_name(p)).collect();
    s.loads = match &s.loads {
        LoadsChoice::None => LoadsChoice::None,
        LoadsChoice::Table(p) => LoadsChoice::Table(file_name(p)),
        LoadsChoice::ExternalLoads(p) => LoadsChoice::ExternalLoads(file_name(p)),
    };
    s.output_dir = PathBuf::new();
    s.plots = false;
    s.sto = false;
    let mut h = Fnv1a::default();
    h.field(b"recruit trial v1");
    h.field(env!("CARGO_PKG_VERSION").as_bytes());
    // `Debug` of the setup: every field, maps in key order, floats to the last bit; its form
    // may change between versions, which the version above covers.
    h.field(format!("{s:?}").as_bytes());
    for f in input_files(setup) {
        let bytes = std::fs::read(&f).map_err(|e| (f.clone(), e))?;
        h.field(file_name(&f).to_string_lossy().as_bytes());
        h.field(&bytes);
    }
    Ok(h.finish())
}

#[cfg(test)]
mod tests {
    use super::Fnv1a;

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        // Fowler, Noll, Vo reference values for FNV-1a 64.
        let hash = |s: &[u8]| {
            let mut h = Fnv1a::default();
            h.write(s);
            h.finish()
        };
        assert_eq!(hash(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(hash(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(hash(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
