//! `study`: regenerate `reports/` (see the crate docs of `study`).

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Context;
use clap::Parser;

#[derive(Parser)]
#[command(version, about = "Regenerate the odelab reports")]
struct Cli {
    #[command(subcommand)]
    study: study::Study,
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

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let mut cfg = study::Config::new(cli.out.clone());
    cfg.quick = cli.quick;
    cfg.progress = std::io::stderr().is_terminal();
    if let Some(ids) = &cli.methods {
        cfg.filter_methods(ids)?;
    }
    let summary = study::run(cli.study, &cfg)
        .with_context(|| format!("writing reports into {}", cli.out.display()))?;
    println!("wrote {} in {:.1} s", cli.out.display(), summary.seconds);
    Ok(())
}
