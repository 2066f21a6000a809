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
    assert_eq!(samples[0]["momentum"].as_array().unwrap().len(), 3);
    std::fs::remove_dir_all(&dir).unwrap();
}
