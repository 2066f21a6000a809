//! `study`: regenerate `reports/` (see the crate docs of `study`).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use study::sweep::Shard;
use study::{Config, Study};

#[derive(Parser)]
#[command(version, about = "Regenerate the odelab reports")]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Output directory.
    #[arg(long, global = true, default_value = "reports")]
    out: PathBuf,
    /// CI-sized sweeps through the same code paths.
    #[arg(long, global = true)]
    quick: bool,
    /// Only these method ids (comma separated; see `study list`).
    #[arg(long, global = true)]
    methods: Option<String>,
    /// Only these problems in the convergence and work-precision studies
    /// (comma separated names, e.g. `kepler,robertson`).
    #[arg(long, global = true)]
    problems: Option<String>,
    /// Compute only the K-th of N deterministic slices of every sweep and
    /// write partial results (merge them with `study merge`).
    #[arg(long, global = true, value_name = "K/N")]
    shard: Option<Shard>,
}

#[derive(Subcommand)]
enum Command {
    /// Every study, then README.md in the output directory.
    All,
    /// Stability regions, order stars, boundaries, Δt sweeps.
    Stability,
    /// Convergence orders and error constants.
    Convergence,
    /// Work-precision diagrams.
    WorkPrecision,
    /// Newmark-family spectral analysis, orders, γ sweep.
    Newmark,
    /// The lecture's claims: stiff behaviour, SSP forms, Newton, the cloth.
    Lecture,
    /// Particle scenes, their formula checks, the stiff-spring limit.
    Scenes,
    /// Rigid bodies: closed-form checks, the flip, drifts, scenes.
    Rigid,
    /// List every method: id, family, order, adaptive, implicit, studies.
    List,
    /// Assemble the partial results of `--shard K/N` runs into --out.
    Merge {
        /// The shard output directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<(), study::StudyError> {
    let mut cfg = Config::new(cli.out.clone());
    cfg.quick = cli.quick;
    cfg.progress = std::io::stderr().is_terminal();
    cfg.log = true;
    cfg.shard = cli.shard;
    let studies: Vec<Study> = match &cli.command {
        Command::All => Study::EACH.to_vec(),
        Command::Stability => vec![Study::Stability],
        Command::Convergence => vec![Study::Convergence],
        Command::WorkPrecision => vec![Study::WorkPrecision],
        Command::Newmark => vec![Study::Newmark],
        Command::Lecture => vec![Study::Lecture],
        Command::Scenes => vec![Study::Scenes],
        Command::Rigid => vec![Study::Rigid],
        Command::List => {
            if let Some(raw) = &cli.methods {
                let ids = study::methods::parse_list(raw)?;
                study::methods::validate(&cfg, &ids, &Study::EACH)?;
                cfg.filter_methods(&ids)?;
            }
            print!("{}", study::methods::list_table(&cfg));
            return Ok(());
        }
        Command::Merge { dirs } => {
            let s = study::merge(dirs, cli.out.clone(), true)?;
            summary(&cli.out, &s);
            return Ok(());
        }
    };
    if let Some(raw) = &cli.methods {
        let ids = study::methods::parse_list(raw)?;
        study::methods::validate(&cfg, &ids, &studies)?;
        cfg.filter_methods(&ids)?;
    }
    if let Some(raw) = &cli.problems {
        let names = study::methods::parse_list(raw)?;
        cfg.problems.filter(&names)?;
    }
    let s = study::run(&studies, &cfg)?;
    if cli.shard.is_some() {
        println!(
            "wrote the partial results of shard {} into {} ({} files) in {:.1} s",
            cli.shard
                .map_or(String::new(), |s| format!("{}/{}", s.k, s.n)),
            cli.out.display(),
            s.files,
            s.seconds
        );
    } else {
        summary(&cli.out, &s);
    }
    Ok(())
}

fn summary(out: &std::path::Path, s: &study::Summary) {
    println!(
        "wrote {}: {} files, {:.1} MB, in {:.1} s",
        out.join("README.md").display(),
        s.files,
        s.bytes as f64 / 1e6,
        s.seconds
    );
}
