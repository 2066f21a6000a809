//! `study`: regenerate `reports/` (see the crate docs of `study`).

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Context;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(version, about = "Regenerate the odelab reports")]
struct Cli {
    #[command(subcommand)]
    study: Which,
    /// Output directory.
    #[arg(long, global = true, default_value = "reports")]
    out: PathBuf,
    /// CI-sized sweeps through the same code paths.
    #[arg(long, global = true)]
    quick: bool,
    /// Only these method ids (comma separated).
    #[arg(long, global = true, value_delimiter = ',')]
    methods: Option<Vec<String>>,
}

#[derive(Subcommand, Clone, Copy)]
enum Which {
    /// Every study, then reports/README.md.
    All,
    /// Stability regions, order stars, boundaries, Δt sweeps.
    Stability,
    /// Convergence orders.
    Convergence,
    /// Work-precision diagrams.
    WorkPrecision,
    /// Newmark spectral analysis.
    Newmark,
    /// Particle scenes and the stiff-spring study.
    Scenes,
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let mut cfg = study::Config::new(cli.out.clone());
    cfg.quick = cli.quick;
    cfg.progress = std::io::stderr().is_terminal();
    if let Some(ids) = &cli.methods {
        cfg.filter_methods(ids)?;
    }
    let which = match cli.study {
        Which::All => study::Study::All,
        Which::Stability => study::Study::Stability,
        Which::Convergence => study::Study::Convergence,
        Which::WorkPrecision => study::Study::WorkPrecision,
        Which::Newmark => study::Study::Newmark,
        Which::Scenes => study::Study::Scenes,
    };
    let summary = study::run(which, &cfg)
        .with_context(|| format!("writing reports into {}", cli.out.display()))?;
    println!("wrote {} in {:.1} s", cli.out.display(), summary.seconds);
    Ok(())
}
