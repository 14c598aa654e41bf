//! `recruit batch` end to end: rerun, kill and resume, a broken row, shards and merge.

use super::{SEED_HEADER, batch, deterministic, manifest, seed_rows, summary, trial_files};
use crate::common::cli::{scratch, text};
use std::path::Path;
use std::time::{Duration, Instant};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The seed's setup 2 cannot be solved at any frame (see the README): its trials are
/// `unsolved`, so a batch holding them exits 1.
fn unsolvable(id: &str) -> bool {
    id.starts_with("setup2-")
}

/// Exit status 1: the batch ran, and some trial (setup 2's) did not succeed.
fn ran_with_unsolved(o: &std::process::Output) {
    assert_eq!(o.status.code(), Some(1), "{}", text(o));
    assert!(text(o).contains("unsolved setup2-"), "{}", text(o));
}

#[test]
fn a_rerun_skips_every_finished_trial_and_reports_the_same() {
    let dir = scratch("batch", "rerun");
    let m = manifest(&dir, "trials.csv", SEED_HEADER, &seed_rows());
    let out = dir.join("out");
    let first = batch(&[s(&m), "--out", s(&out), "--jobs", "2"]);
    ran_with_unsolved(&first);
    let one = summary(&out);
    assert_eq!(one.len(), 11, "header + 10 trials");
    for r in &one[1..] {
        let cells = (&r[1][..], &r[2][..], &r[3][..]);
        if unsolvable(&r[0]) {
            assert_eq!(cells, ("unsolved", "0", "51"), "{r:?}");
            assert_eq!(r[4], "", "no max activity without a solved frame");
        } else {
            // Solved at every frame, with its peak activity.
            assert_eq!(cells, ("ok", "51", "51"), "{r:?}");
            assert!(r[4].parse::<f64>().unwrap() > 0.0, "{r:?}");
        }
    }
    let files = trial_files(&out);
    let timings: Vec<Vec<u8>> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_dir())
        .map(|e| std::fs::read(e.path().join("timing.json")).unwrap())
        .collect();
    assert_eq!(timings.len(), 10);

    let second = batch(&[s(&m), "--out", s(&out), "--jobs", "1"]);
    ran_with_unsolved(&second);
    assert!(
        text(&second).contains("0 ok, 8 skipped, 2 unsolved"),
        "{}",
        text(&second)
    );
    let two = summary(&out);
    for r in &two[1..] {
        let want = if unsolvable(&r[0]) {
            "unsolved"
        } else {
            "skipped"
        };
        assert_eq!(r[1], want, "{r:?}");
    }
    assert_eq!(deterministic(&one, false), deterministic(&two, false));
    // No trial was redone: its files, timing included, are the first run's.
    assert_eq!(trial_files(&out), files);
    let timings2: Vec<Vec<u8>> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_dir())
        .map(|e| std::fs::read(e.path().join("timing.json")).unwrap())
        .collect();
    assert_eq!(timings, timings2);
    // The timing columns hold the recorded times, unchanged.
    assert_eq!(one, {
        let mut t = two.clone();
        for r in &mut t[1..] {
            if r[1] == "skipped" {
                r[1] = "ok".into();
            }
        }
        t
    });
}

#[test]
fn shards_sharing_or_merging_their_folders_give_the_unsharded_summary() {
    let dir = scratch("batch", "shards");
    let m = manifest(&dir, "trials.csv", SEED_HEADER, &seed_rows());
    let whole = dir.join("whole");
    let o = batch(&[s(&m), "--out", s(&whole), "--jobs", "2"]);
    ran_with_unsolved(&o);
    // Two shards into two folders (different thread counts), merged.
    let (a, b) = (dir.join("a"), dir.join("b"));
    let o = batch(&[s(&m), "--out", s(&a), "--shard", "0/2", "--jobs", "1"]);
    ran_with_unsolved(&o);
    assert_eq!(summary(&a).len(), 6, "rows 0, 2, 4, 6, 8");
    let o = batch(&[s(&m), "--out", s(&b), "--shard", "1/2", "--jobs", "2"]);
    ran_with_unsolved(&o);
    let merged = dir.join("merged");
    let o = batch(&["--merge", s(&a), s(&b), "--out", s(&merged)]);
    ran_with_unsolved(&o);
    let want = deterministic(&summary(&whole), true);
    assert_eq!(deterministic(&summary(&merged), true), want);
    // The trial folders themselves are the same bytes.
    let mut sharded = trial_files(&a);
    sharded.extend(trial_files(&b));
    assert_eq!(sharded, trial_files(&whole));
    // Shards sharing one --out end with the whole summary.
    let shared = dir.join("shared");
    for k in ["0/2", "1/2"] {
        let o = batch(&[s(&m), "--out", s(&shared), "--shard", k]);
        ran_with_unsolved(&o);
    }
    assert_eq!(deterministic(&summary(&shared), true), want);
    // Bad shards are refused before anything runs.
    for bad in ["2/2", "1/0", "x/2", "1"] {
        let o = batch(&[s(&m), "--out", s(&dir.join("bad")), "--shard", bad]);
        assert_eq!(o.status.code(), Some(2), "--shard {bad}: {}", text(&o));
    }
}

#[test]
fn a_broken_row_fails_alone_with_its_error_in_the_summary() {
    let dir = scratch("batch", "broken");
    let rows = [
        "good,{setup1},".to_string(),
        "typed,{setup3},abc".to_string(),
        "nosetup,missing.toml,".to_string(),
        "good2,{setup4},".to_string(),
    ];
    let m = manifest(&dir, "trials.csv", "id,setup,window.samples", &rows);
    let out = dir.join("out");
    let o = batch(&[s(&m), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let rows = summary(&out);
    let row = |id: &str| rows.iter().find(|r| r[0] == id).unwrap().clone();
    assert_eq!(row("good")[1], "ok");
    assert_eq!(row("good2")[1], "ok");
    let typed = row("typed");
    assert_eq!(typed[1], "failed");
    // The error names the manifest line, the row, the column and the value.
    assert!(
        typed[8].contains("trials.csv:3")
            && typed[8].contains("window.samples")
            && typed[8].contains("abc"),
        "{typed:?}"
    );
    let missing = row("nosetup");
    assert_eq!(missing[1], "failed");
    assert!(missing[8].contains("missing.toml"), "{missing:?}");
    // The failed trials have no done-marker and are redone (still failing) by a rerun; the
    // good ones are skipped.
    let o = batch(&[s(&m), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let again = summary(&out);
    let status: Vec<(&str, &str)> = again[1..]
        .iter()
        .map(|r| (r[0].as_str(), r[1].as_str()))
        .collect();
    assert_eq!(
        status,
        [
            ("good", "skipped"),
            ("good2", "skipped"),
            ("nosetup", "failed"),
            ("typed", "failed")
        ]
    );
    // Fixing the row replaces its failed folder.
    let fixed = [
        "good,{setup1},".to_string(),
        "typed,{setup3},21".to_string(),
    ];
    let m2 = manifest(&dir, "trials.csv", "id,setup,window.samples", &fixed);
    let o = batch(&[s(&m2), "--out", s(&out)]);
    assert!(o.status.success(), "{}", text(&o));
    let after = summary(&out);
    let typed: Vec<&Vec<String>> = after.iter().filter(|r| r[0] == "typed").collect();
    assert_eq!(typed.len(), 1, "{after:?}");
    assert_eq!((typed[0][1].as_str(), typed[0][2].as_str()), ("ok", "21"));
}

#[test]
fn a_killed_batch_resumed_gives_the_uninterrupted_outputs() {
    let dir = scratch("batch", "kill");
    // Trials long enough (several thousand samples) that the kill lands between them.
    let rows: Vec<String> = [1, 3, 4, 5]
        .iter()
        .map(|n| format!("t{n},{{setup{n}}},4000,false"))
        .collect();
    let m = manifest(
        &dir,
        "trials.csv",
        "id,setup,window.samples,output.plots",
        &rows,
    );
    let whole = dir.join("whole");
    let o = batch(&[s(&m), "--out", s(&whole), "--jobs", "1"]);
    assert!(o.status.success(), "{}", text(&o));

    let out = dir.join("out");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_recruit"))
        .args(["batch", s(&m), "--out", s(&out), "--jobs", "1"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let done = |out: &Path| {
        std::fs::read_dir(out).map_or(0, |d| {
            d.flatten()
                // Trial folders in place only: the done-marker is also written (last) inside
                // the temporary folder just before it is moved into place.
                .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
                .filter(|e| e.path().join("done").is_file())
                .count()
        })
    };
    let t0 = Instant::now();
    while done(&out) == 0 {
        assert!(t0.elapsed() < Duration::from_secs(120), "no trial finished");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the batch ended before the kill"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let finished = done(&out);
    assert!(
        finished < 4,
        "the kill came after the whole batch ({finished} done)"
    );
    let o = batch(&[s(&m), "--out", s(&out), "--jobs", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    let resumed = summary(&out);
    let skipped = resumed.iter().filter(|r| r[1] == "skipped").count();
    assert!(skipped >= finished, "{resumed:?}");
    // Byte-identical outputs, timing files aside; no temporary folder left behind.
    assert_eq!(trial_files(&out), trial_files(&whole));
    assert_eq!(
        deterministic(&resumed, false),
        deterministic(&summary(&whole), false)
    );
}

#[test]
fn a_bad_manifest_or_out_folder_is_an_error_before_any_trial() {
    let dir = scratch("batch", "badmanifest");
    let out = dir.join("out");
    let cases = [
        ("id,criterion\n", "must start with id,setup"),
        ("id,setup\na,x.toml\na,y.toml\n", "also the id of line 2"),
        ("id,setup\nx/y,x.toml\n", "ids name folders"),
        (
            "id,setup,window.side\na,x.toml\n",
            "2 cells where the header has 3",
        ),
    ];
    for (text_, want) in cases {
        let m = dir.join("m.csv");
        std::fs::write(&m, text_).unwrap();
        let o = batch(&[s(&m), "--out", s(&out)]);
        assert_eq!(o.status.code(), Some(2), "{text_}: {}", text(&o));
        assert!(text(&o).contains(want), "{text_}: {}", text(&o));
    }
    // A folder of someone else's files is not taken as a batch folder.
    let theirs = dir.join("theirs");
    std::fs::create_dir_all(&theirs).unwrap();
    std::fs::write(theirs.join("notes.txt"), "mine").unwrap();
    let m = manifest(&dir, "ok.csv", "id,setup", &["a,{setup1}".to_string()]);
    let o = batch(&[s(&m), "--out", s(&theirs)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("not a recruit batch folder"),
        "{}",
        text(&o)
    );
}
