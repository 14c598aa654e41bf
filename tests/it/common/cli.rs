//! Running the `recruit` binary from tests.

use std::path::PathBuf;
use std::process::{Command, Output};

/// Path inside the repository.
pub fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// Runs `recruit` with `args` from the repository root.
pub fn recruit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_recruit"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("recruit runs")
}

/// Runs `recruit id` on the shipped seed model and walking trial, its ground reactions as the
/// loads (`--model data/models/seed.toml --motion/--grf data/motion/subject01-walk.csv`),
/// followed by `extra`.
pub fn recruit_id(extra: &[&str]) -> Output {
    let mut args = vec![
        "id",
        "--model",
        "data/models/seed.toml",
        "--motion",
        "data/motion/subject01-walk.csv",
        "--grf",
        "data/motion/subject01-walk.csv",
    ];
    args.extend_from_slice(extra);
    recruit(&args)
}

/// A fresh, empty scratch folder for one test (`tag` keeps test files apart).
pub fn scratch(tag: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("recruit-{tag}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Standard output and error of a run, concatenated.
pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}
