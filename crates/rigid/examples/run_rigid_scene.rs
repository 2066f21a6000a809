//! Run a rigid-body scene and write its invariants (JSON), last frame (PNG)
//! and GIF: `cargo run --release -p rigid --example run_rigid_scene -- SCENE.json OUT_DIR`.

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 3 {
        eprintln!("usage: run_rigid_scene SCENE.json OUT_DIR");
        std::process::exit(2);
    }
    let result = rigid::scene::Scene::load(&args[1])
        .and_then(|s| rigid::render::run_scene(&s, Some(std::path::Path::new(&args[2]))));
    match result {
        Ok(out) => {
            let last = out.report.samples.last().copied().unwrap_or_default();
            println!(
                "{}: {} steps with {}, final E = {:.6e} J, max penetration {:.3e} m, up to {} contacts and {} sweeps",
                out.scene,
                out.report.steps,
                out.report.integrator,
                last.total,
                out.report
                    .samples
                    .iter()
                    .map(|s| s.penetration)
                    .fold(0.0, f64::max),
                out.report.max_contacts,
                out.report.max_sweeps,
            );
            for f in out.files {
                println!("  wrote {f}");
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
