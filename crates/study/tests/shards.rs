//! Sweeps beyond one machine: three shards merged give the same report as
//! one run (timings aside), and the merge refuses what does not fit.

use std::path::{Path, PathBuf};

use study::sweep::Shard;
use study::{Config, Study};

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("odelab-shard-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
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

fn config(out: PathBuf, shard: Option<Shard>) -> Config {
    let mut cfg = Config::new(out);
    cfg.quick = true;
    let ids: Vec<String> = [
        "forward_euler",
        "rk4",
        "backward_euler",
        "dopri5",
        "central_difference",
        "lecture_newmark",
    ]
    .map(String::from)
    .to_vec();
    cfg.filter_methods(&ids).unwrap();
    cfg.shard = shard;
    cfg
}

#[test]
fn three_shards_merge_to_the_single_run() {
    let studies = [
        Study::Stability,
        Study::Convergence,
        Study::Newmark,
        Study::Scenes,
    ];
    let single = temp_dir("single");
    study::run(&studies, &config(single.clone(), None)).unwrap();
    let dirs: Vec<PathBuf> = (1..=3).map(|k| temp_dir(&format!("part{k}"))).collect();
    for (k, d) in dirs.iter().enumerate() {
        let s = study::run(&studies, &config(d.clone(), Some(Shard { k: k + 1, n: 3 }))).unwrap();
        assert!(s.sections.is_empty(), "a shard writes no report");
        assert!(!d.join("README.md").exists());
        assert!(d.join("partial/convergence.json").is_file());
    }
    let merged = temp_dir("merged");
    study::merge(&dirs, merged.clone(), false).unwrap();
    let (a, b) = (tree(&single), tree(&merged));
    let names = |t: &[(String, Vec<u8>)]| t.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&a), names(&b));
    for ((na, ca), (_, cb)) in a.iter().zip(&b) {
        assert!(
            ca == cb,
            "{na} differs between the single run and the merge"
        );
    }
    // A merge with a shard missing, or twice, is refused.
    assert!(study::merge(&dirs[..2], temp_dir("missing"), false).is_err());
    let twice = vec![
        dirs[0].clone(),
        dirs[0].clone(),
        dirs[1].clone(),
        dirs[2].clone(),
    ];
    assert!(study::merge(&twice, temp_dir("twice"), false).is_err());
    for d in dirs.iter().chain([&single, &merged]) {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn shard_specs_parse_and_slice_deterministically() {
    let s: Shard = "2/3".parse().unwrap();
    assert_eq!((s.k, s.n), (2, 3));
    assert!(" 1 / 1 ".parse::<Shard>().is_ok());
    for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
        assert!(bad.parse::<Shard>().is_err(), "{bad}");
    }
    // Every unit in exactly one of N shards.
    for i in 0..50 {
        let owners = (1..=4).filter(|k| Shard { k: *k, n: 4 }.owns(i)).count();
        assert_eq!(owners, 1);
    }
}

/// Shards of a run with a user's own problem merge (through
/// `merge_with` and a configuration holding the problem) to the single
/// run; the plain merge, which knows only the built-in problems, refuses
/// them naming the problem.
#[test]
fn shards_with_a_user_problem_merge_with_its_configuration() {
    let with_user = |out: PathBuf, shard: Option<Shard>| {
        let mut cfg = config(out, shard);
        let gauss = ode::problems::Custom::new(
            "gauss",
            ode::from_fn(1, |t, y: &[f64], d: &mut [f64]| d[0] = -2.0 * t * y[0]),
            (0.0, 2.0),
            vec![1.0],
        )
        .with_exact(|t, out| out[0] = (-t * t).exp());
        cfg.problems.add(gauss).unwrap();
        cfg.problems
            .filter(&["gauss".to_string(), "kepler".to_string()])
            .unwrap();
        cfg
    };
    let studies = [Study::Convergence];
    let single = temp_dir("user-single");
    study::run(&studies, &with_user(single.clone(), None)).unwrap();
    let dirs: Vec<PathBuf> = (1..=2)
        .map(|k| temp_dir(&format!("user-part{k}")))
        .collect();
    for (k, d) in dirs.iter().enumerate() {
        study::run(
            &studies,
            &with_user(d.clone(), Some(Shard { k: k + 1, n: 2 })),
        )
        .unwrap();
    }
    let err = study::merge(&dirs, temp_dir("user-plain"), false).unwrap_err();
    assert!(err.to_string().contains("`gauss`"), "{err}");
    let merged = temp_dir("user-merged");
    study::merge_with(with_user(merged.clone(), None), &dirs).unwrap();
    let (a, b) = (tree(&single), tree(&merged));
    assert_eq!(a.len(), b.len());
    for ((na, ca), (nb, cb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(
            ca == cb,
            "{na} differs between the single run and the merge"
        );
    }
    for d in dirs.iter().chain([&single, &merged]) {
        let _ = std::fs::remove_dir_all(d);
    }
}
