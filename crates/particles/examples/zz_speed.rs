use std::hint::black_box;
use std::time::Instant;
fn main() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/room.json")).unwrap();
    for side in [100usize] {
        let mut spec: particles::SceneSpec = serde_json::from_str(&text).unwrap();
        let r = 0.04;
        let h = 2.5 * r;
        let l = side as f64 * h;
        spec.lattices[0].counts = [side; 3];
        spec.lattices[0].spacing = [h; 3];
        spec.lattices[0].origin = [0.5 * h; 3];
        spec.colliders[0].shape = particles::Shape::Box {
            min: [0.0; 3],
            max: [l, 2.0 * l, l],
        };
        spec.ball_contacts = None;
        let n = (side * side * side) as f64;
        let mut sim = particles::Scene::from_spec(spec.clone())
            .unwrap()
            .into_simulation()
            .unwrap();
        for k in 0..60 {
            let t1 = Instant::now();
            black_box(sim.step().unwrap());
            let e = t1.elapsed().as_secs_f64();
            // count touching particles
            let x = sim.x();
            let mut touch = 0;
            let mut blocks = 0;
            for b in 0..(side * side * side / 8) {
                let mut bt = false;
                for q in 0..8 {
                    let i = 8 * b + q;
                    for d in 0..3 {
                        let c = x[3 * i + d];
                        let hi = if d == 1 { 2.0 * l } else { l };
                        if c - r <= 1e-9 || hi - c - r <= 1e-9 {
                            bt = true;
                            touch += 1;
                        }
                    }
                }
                if bt {
                    blocks += 1;
                }
            }
            if k % 5 == 0 {
                println!(
                    "step {k}: {:.2} ns/p, touching {touch}, near blocks {blocks} of {}",
                    e / n * 1e9,
                    side * side * side / 8
                );
            }
        }
    }
}
