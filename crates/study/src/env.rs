//! The machine and the software the numbers were measured with (the
//! report's appendix). Only facts that stay the same from run to run on
//! one machine: no dates, no load, no commit hash.

use std::fmt::Write as _;

/// CPU model name (Linux `/proc/cpuinfo`), if known.
pub fn cpu_model() -> Option<String> {
    let text = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    text.lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split_once(':'))
        .map(|(_, v)| v.trim().to_string())
}

/// Total memory in GiB (Linux `/proc/meminfo`), if known.
pub fn memory_gib() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kb: f64 = text
        .lines()
        .find(|l| l.starts_with("MemTotal:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()?;
    Some(kb / (1024.0 * 1024.0))
}

/// Operating system and kernel release.
pub fn os() -> String {
    let release = std::fs::read_to_string("/proc/sys/kernel/osrelease")
        .map(|s| s.trim().to_string())
        .unwrap_or_default();
    format!(
        "{} {} {release}",
        std::env::consts::OS,
        std::env::consts::ARCH
    )
    .trim()
    .to_string()
}

/// Logical cores available to the process.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The appendix as markdown.
pub fn appendix() -> String {
    let mut s = String::new();
    let _ = writeln!(s, "| | |\n|---|---|");
    let _ = writeln!(
        s,
        "| CPU | {} |",
        cpu_model().unwrap_or_else(|| "unknown".into())
    );
    let _ = writeln!(s, "| logical cores | {} |", cores());
    if let Some(m) = memory_gib() {
        let _ = writeln!(s, "| memory | {m:.0} GiB |");
    }
    let _ = writeln!(s, "| OS | {} |", os());
    let _ = writeln!(s, "| compiler | {} |", env!("STUDY_RUSTC_VERSION"));
    let _ = writeln!(s, "| profile | {} |", env!("STUDY_PROFILE"));
    let _ = writeln!(s, "| odelab | {} |", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(
        s,
        "| dependencies (Cargo.lock) | {} |",
        env!("STUDY_DEP_VERSIONS")
    );
    let _ = writeln!(
        s,
        "\nSweeps run in parallel on the cores above (results do not depend on the thread \
         count: every unit is computed alone). Work-precision wall times are measured \
         afterwards, serially — one solve at a time on an otherwise idle process — and are \
         written with their spread to `timings/work_precision.json` (not committed); other \
         processes on the machine still add noise to them."
    );
    s
}
