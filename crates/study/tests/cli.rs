//! The `study` command line: method ids, `study list`, progress without a
//! terminal, per-study README sections, stale files, I/O errors, and
//! reruns that change nothing.

use std::path::{Path, PathBuf};
use std::process::Command;

fn study() -> Command {
    Command::new(env!("CARGO_BIN_EXE_study"))
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("odelab-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(args: &[&str]) -> (bool, String, String) {
    let o = study().args(args).output().expect("study runs");
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn unknown_ids_are_errors_with_a_suggestion_and_the_valid_list() {
    let (ok, _, err) = run(&["list", "--methods", "rk4,dopri55"]);
    assert!(!ok);
    assert!(err.contains("unknown method id `dopri55`"), "{err}");
    assert!(err.contains("did you mean `dopri5`"), "{err}");
    for id in ode::Catalog::standard().ids() {
        assert!(err.contains(id), "valid list lacks {id}: {err}");
    }
    // All wrong: the same error with the valid ids.
    let (ok, _, err) = run(&["list", "--methods", "nope,zzz"]);
    assert!(
        !ok && err.contains("valid ids") && err.contains("rk4"),
        "{err}"
    );
    // Empty ids are errors too.
    let (ok, _, err) = run(&["list", "--methods", "rk4,,dopri5"]);
    assert!(!ok && err.contains("empty id"), "{err}");
}

#[test]
fn ids_are_trimmed_and_list_shows_every_method() {
    let (ok, out, err) = run(&["list", "--methods", "rk4, dopri5"]);
    assert!(ok, "{err}");
    assert!(out.contains("rk4") && out.contains("dopri5"), "{out}");
    assert_eq!(out.lines().count(), 3, "{out}");
    let (ok, out, _) = run(&["list"]);
    assert!(ok);
    let header = out.lines().next().unwrap();
    for col in ["id", "family", "order", "adaptive", "implicit", "studies"] {
        assert!(header.contains(col), "{header}");
    }
    let ids: Vec<String> = ode::Catalog::standard()
        .ids()
        .map(String::from)
        .chain(ode::mechanical::catalog().iter().map(|e| e.id.to_string()))
        .collect();
    for id in &ids {
        assert!(
            out.lines().any(|l| l.split_whitespace().next() == Some(id)),
            "{id}"
        );
    }
    // dopri5: order 5, adaptive, explicit, in the first-order studies.
    let d5 = out.lines().find(|l| l.starts_with("dopri5 ")).unwrap();
    assert!(
        d5.contains(" 5 ") && d5.contains("yes") && d5.contains("convergence"),
        "{d5}"
    );
}

#[test]
fn an_id_that_does_not_apply_names_the_studies_it_applies_to() {
    let out = temp_dir("notapply");
    let (ok, _, err) = run(&[
        "convergence",
        "--quick",
        "--methods",
        "central_difference",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(err.contains("does not apply to convergence"), "{err}");
    assert!(err.contains("newmark") && err.contains("scenes"), "{err}");
    assert!(!out.join("convergence.json").exists());
}

fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let rel = p
                .strip_prefix(dir)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            if rel.starts_with("timings") {
                continue;
            }
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn single_studies_write_their_sections_progress_and_reruns_change_nothing() {
    let out = temp_dir("sections");
    let o = out.to_str().unwrap();
    let (ok, stdout, stderr) = run(&["stability", "--quick", "--out", o]);
    assert!(ok, "{stderr}");
    // Not a terminal: one line per finished study, and a closing summary
    // naming the README, the file count and the size.
    assert!(
        stderr
            .lines()
            .any(|l| l.starts_with("stability: ") && l.ends_with(" s")),
        "{stderr}"
    );
    assert!(
        stdout.contains("README.md") && stdout.contains("files") && stdout.contains("MB"),
        "{stdout}"
    );
    let (ok, _, stderr) = run(&["newmark", "--quick", "--out", o]);
    assert!(ok, "{stderr}");
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(
        readme.contains("## Stability") && readme.contains("## Newmark"),
        "{readme}"
    );
    // Rerunning changes no file outside timings/.
    let before = tree(&out);
    let (ok, _, stderr) = run(&["stability", "--quick", "--out", o]);
    assert!(ok, "{stderr}");
    assert!(tree(&out) == before, "a rerun changed files");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn stale_files_are_removed_and_foreign_files_kept() {
    let out = temp_dir("stale");
    let o = out.to_str().unwrap();
    // The lecture study writes stiff.* only with the lecture's methods.
    let (ok, _, e) = run(&[
        "lecture",
        "--quick",
        "--methods",
        "forward_euler,backward_euler",
        "--out",
        o,
    ]);
    assert!(ok, "{e}");
    assert!(out.join("lecture/stiff.png").is_file());
    std::fs::write(out.join("lecture/mine.txt"), "not the study's").unwrap();
    let (ok, _, e) = run(&["lecture", "--quick", "--methods", "rk4", "--out", o]);
    assert!(ok, "{e}");
    assert!(!out.join("lecture/stiff.png").exists(), "stale file kept");
    assert!(
        out.join("lecture/mine.txt").is_file(),
        "a file the study does not own was removed"
    );
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("--methods rk4"), "the README says what ran");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn an_io_error_names_the_path_and_leaves_the_old_report() {
    let out = temp_dir("ioerr");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("README.md"), "old report").unwrap();
    // A file where the study's directory must go.
    std::fs::write(out.join("newmark"), "in the way").unwrap();
    let (ok, _, err) = run(&["newmark", "--quick", "--out", out.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        err.contains(&out.join("newmark").display().to_string()),
        "{err}"
    );
    assert_eq!(
        err.lines().filter(|l| l.starts_with("error:")).count(),
        1,
        "printed once: {err}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("README.md")).unwrap(),
        "old report"
    );
    assert!(!out.join("newmark.json").exists(), "partial report");
    let staging: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with(".study-staging")
        })
        .collect();
    assert!(staging.is_empty(), "staging directory left behind");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn problems_filter_keeps_the_named_problems_and_rejects_typos() {
    let (ok, _, err) = run(&["convergence", "--quick", "--problems", "kepler,keplr"]);
    assert!(!ok);
    assert!(
        err.contains("unknown problem `keplr`") && err.contains("did you mean `kepler`"),
        "{err}"
    );
    assert!(err.contains("robertson"), "valid list missing: {err}");
    let out = temp_dir("problems");
    let o = out.to_str().unwrap();
    let (ok, _, err) = run(&[
        "convergence",
        "--quick",
        "--methods",
        "rk4",
        "--problems",
        "kepler, linear_complex",
        "--out",
        o,
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("convergence.json")).unwrap())
            .unwrap();
    let mut p: Vec<&str> = v["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["problem"].as_str().unwrap())
        .collect();
    p.sort_unstable();
    assert_eq!(p, ["kepler", "linear_complex"]);
    let _ = std::fs::remove_dir_all(&out);
}
