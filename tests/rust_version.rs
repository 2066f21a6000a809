//! The workspace's `rust-version` is truthful where it can be checked
//! without a second toolchain: no locked dependency declares a newer
//! minimum Rust than the workspace does. (Standard-library APIs newer than
//! the declared version are caught by clippy's `incompatible_msrv` lint,
//! which CI runs with `-D warnings`; `.ci/run` also builds with that
//! toolchain when rustup can install it.)

use std::process::Command;

fn version(v: &str) -> (u32, u32, u32) {
    let mut it = v.split('.').map(|p| p.parse::<u32>().unwrap_or(0));
    (
        it.next().unwrap_or(0),
        it.next().unwrap_or(0),
        it.next().unwrap_or(0),
    )
}

#[test]
fn no_dependency_needs_a_newer_rust_than_declared() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--locked"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).expect("metadata is JSON");
    let packages = meta["packages"].as_array().expect("packages");
    let declared = packages
        .iter()
        .find(|p| p["name"] == "odelab")
        .and_then(|p| p["rust_version"].as_str())
        .expect("the workspace declares rust-version");
    let ours = version(declared);
    let mut newer = Vec::new();
    let mut checked = 0;
    for p in packages {
        if let Some(v) = p["rust_version"].as_str() {
            checked += 1;
            if version(v) > ours {
                newer.push(format!("{} {} needs {v}", p["name"], p["version"]));
            }
        }
    }
    assert!(
        checked > 20,
        "only {checked} packages declare a rust-version"
    );
    assert!(
        newer.is_empty(),
        "rust-version {declared} is older than dependencies need: {newer:?}"
    );
    // Our own crates inherit the workspace's.
    for name in ["ode", "particles", "study"] {
        let p = packages.iter().find(|p| p["name"] == name).expect(name);
        assert_eq!(p["rust_version"].as_str(), Some(declared), "{name}");
    }
}
