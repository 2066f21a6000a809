//! A scene run writes its invariants as JSON, frames as SVG and PNG and an
//! animated GIF.

use particles::{Scene, run_scene};

#[test]
fn bouncing_ball_writes_json_frames_and_gif() {
    let path = format!("{}/scenes/bouncing_ball.json", env!("CARGO_MANIFEST_DIR"));
    let mut scene = Scene::load(path).unwrap();
    scene.spec.t_end = 1.0;
    scene.spec.output.frames = vec![0.0, 0.45];
    scene.spec.output.gif_frames = 5;
    let dir = std::env::temp_dir().join(format!("particles_output_test_{}", std::process::id()));
    let out = run_scene(&scene, Some(&dir)).unwrap();
    let ext = |e: &str| out.files.iter().filter(|f| f.ends_with(e)).count();
    assert_eq!(
        (ext(".svg"), ext(".png"), ext(".gif"), ext(".json")),
        (2, 2, 1, 1)
    );
    // Paths are relative to the output directory.
    assert!(
        out.files.contains(&"bouncing_ball.gif".to_string()),
        "{:?}",
        out.files
    );
    let png = std::fs::read(dir.join("bouncing_ball_t0.45.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let gif = std::fs::read(dir.join("bouncing_ball.gif")).unwrap();
    assert_eq!(&gif[..3], b"GIF");
    let svg = std::fs::read_to_string(dir.join("bouncing_ball_t0.00.svg")).unwrap();
    assert!(svg.contains("<circle"), "the ball is drawn");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("bouncing_ball.json")).unwrap())
            .unwrap();
    let samples = json["report"]["samples"].as_array().unwrap();
    assert_eq!(samples.len(), out.report.samples.len());
    // The ball starts at rest 1 m up: E = m g h (gravity's zero is y = 0).
    let e0 = samples[0]["total"].as_f64().unwrap();
    assert!((e0 - 9.81).abs() < 1e-12);
    // The energy budget: a bouncing ball with c_R = 0.8 loses energy in
    // collisions only, and the budget closes.
    let energy = &json["report"]["energy"];
    assert!(energy["ledger"]["collisions"].as_f64().unwrap() > 1.0);
    assert!(
        energy["relative_residual"].as_f64().unwrap() < 0.01,
        "{energy}"
    );
    assert_eq!(samples[0]["momentum"].as_array().unwrap().len(), 3);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn numbered_frames_and_the_trajectory_are_written_on_request_with_relative_paths() {
    let text = serde_json::json!({
        "name": "seq", "integrator": "symplectic_euler", "dt": 0.01, "t_end": 0.3,
        "particles": [ { "position": [0.0, 1.0, 0.0], "mass": 1.0, "radius": 0.05, "charge": 1.0 },
                       { "position": [0.3, 1.0, 0.0], "mass": 1.0, "radius": 0.05, "charge": -1.0 } ],
        "forces": { "gravity": [0.0, -9.81, 0.0] },
        "colliders": [
            { "shape": { "polyhedron": { "planes": [
                [[0.0, 0.0, 0.0], [0.0, -1.0, 0.0]], [[0.0, 0.3, 0.0], [1.0, 1.0, 0.0]],
                [[0.0, 0.3, 0.0], [-1.0, 1.0, 0.0]], [[0.0, 0.0, 0.3], [0.0, 0.0, 1.0]],
                [[0.0, 0.0, -0.3], [0.0, 0.0, -1.0]] ] } }, "restitution": 0.5 } ],
        "output": { "sequence": 4, "trajectory": { "format": "csv", "frames": 4 }, "frames": [0.1],
                    "view": "oblique" }
    })
    .to_string();
    let scene = Scene::from_json(&text).unwrap();
    let dir = std::env::temp_dir().join(format!("particles_seq_test_{}", std::process::id()));
    let out = run_scene(&scene, Some(&dir)).unwrap();
    for k in 1..=4 {
        let f = format!("frames/frame_{k:04}.png");
        assert!(out.files.contains(&f), "{:?}", out.files);
        assert_eq!(&std::fs::read(dir.join(&f)).unwrap()[1..4], b"PNG");
    }
    assert!(
        out.files.iter().all(|f| !f.starts_with('/')),
        "{:?}",
        out.files
    );
    // The trajectory: a header and one row per particle and frame, the
    // first frame at t = 0 with the initial positions, the last at t_end.
    let csv = std::fs::read_to_string(dir.join("seq_trajectory.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows[0], "frame,t,particle,alive,x,y,z");
    assert_eq!(rows.len(), 1 + 4 * 2);
    assert_eq!(rows[1], "0,0,0,1,0,1,0");
    let last: Vec<f64> = rows[7].split(',').map(|c| c.parse().unwrap()).collect();
    assert!((last[1] - 0.3).abs() < 1e-12 && last[2] == 0.0);
    // The polyhedron is drawn (its edges and its filled silhouette), and
    // the charges get their legend.
    let svg = std::fs::read_to_string(dir.join("seq_t0.10.svg")).unwrap();
    assert!(svg.contains("<polygon"), "no polyhedron drawn");
    assert!(
        svg.contains("+ charge") && svg.contains("− charge"),
        "no legend"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
