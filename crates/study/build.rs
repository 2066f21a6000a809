//! Records the compiler and the locked versions of the dependencies whose
//! numbers the reports depend on, for the report's hardware and version
//! appendix.

use std::process::Command;

fn main() {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let version = Command::new(rustc)
        .arg("--version")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=STUDY_RUSTC_VERSION={version}");
    let lock = concat!(env!("CARGO_MANIFEST_DIR"), "/../../Cargo.lock");
    println!("cargo:rerun-if-changed={lock}");
    let text = std::fs::read_to_string(lock).unwrap_or_default();
    let wanted = [
        "faer",
        "nalgebra",
        "ode_solvers",
        "plotters",
        "rayon",
        "serde_json",
    ];
    let mut found = Vec::new();
    let mut name = String::new();
    for line in text.lines() {
        if let Some(v) = line.strip_prefix("name = ") {
            name = v.trim_matches('"').to_string();
        } else if let Some(v) = line.strip_prefix("version = ")
            && wanted.contains(&name.as_str())
        {
            found.push(format!("{name} {}", v.trim_matches('"')));
        }
    }
    found.sort();
    found.dedup();
    println!("cargo:rustc-env=STUDY_DEP_VERSIONS={}", found.join(", "));
    println!(
        "cargo:rustc-env=STUDY_PROFILE={}",
        std::env::var("PROFILE").unwrap_or_default()
    );
}
