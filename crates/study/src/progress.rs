//! Progress bars for sweeps (indicatif), hidden unless asked for.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar of `len` steps named `what`; hidden when `visible` is false (tests,
/// non-terminal output), so sweeps can tick it unconditionally.
pub fn bar(visible: bool, len: usize, what: &str) -> ProgressBar {
    if !visible {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len as u64);
    if let Ok(style) = ProgressStyle::with_template("{msg:>28} [{bar:40}] {pos}/{len} {elapsed}")
        .map(|s| s.progress_chars("=> "))
    {
        pb.set_style(style);
    }
    pb.set_message(what.to_string());
    pb
}
