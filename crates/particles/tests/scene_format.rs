//! `SCENES.md` against the parser, so the two cannot drift apart:
//!
//! - every section lists exactly the fields the parser reads (the keys of
//!   the section's object serialised back from a scene that uses every
//!   kind of object, and the keys of the force registry);
//! - every default in the table is what the parser fills in for an object
//!   given only its required fields;
//! - every simple range (`> a`, `>= a`, `<= a`, `in [a, b]`) is enforced:
//!   a value just outside is rejected naming the field's JSON path, with an
//!   allowed-range message containing the range as written.

use particles::force::{BuildCtx, registry};
use particles::{ParticleError, Particles, Scene, SceneSpec};
use serde_json::{Value, json};

struct Row {
    field: String,
    ty: String,
    range: String,
    default: String,
}

struct Section {
    path: String,
    rows: Vec<Row>,
}

fn sections() -> Vec<Section> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/SCENES.md")).unwrap();
    let mut out: Vec<Section> = Vec::new();
    for line in text.lines() {
        if let Some(h) = line.strip_prefix("### ") {
            let path = h.trim().trim_matches('`').to_string();
            out.push(Section {
                path,
                rows: Vec::new(),
            });
        } else if line.starts_with("| `") {
            // The first five columns never contain '|' (the meaning may).
            let cells: Vec<String> = line
                .split('|')
                .skip(1)
                .take(5)
                .map(|c| c.trim().to_string())
                .collect();
            let s = out.last_mut().expect("a table under a section");
            s.rows.push(Row {
                field: cells[0].trim_matches('`').to_string(),
                ty: cells[1].clone(),
                range: cells[3].clone(),
                default: cells[4].trim_matches('`').to_string(),
            });
        }
    }
    out
}

/// A scene using every kind of object once (emitters in a second one, so
/// that each section's first object is easy to find).
fn sink() -> Value {
    json!({
        "name": "sink", "description": "every object", "integrator": "rk4", "dt": 0.001, "t_end": 0.01,
        "particles": [
            { "position": [0.0, 0.5, 0.0], "velocity": [0.1, 0.0, 0.0], "mass": 1.0, "radius": 0.05,
              "charge": 1.0, "kind": 1 },
            { "path": { "line": { "start": [0.3, 0.5, 0.0], "velocity": [0.0, 0.1, 0.0] } }, "radius": 0.05, "charge": -1.0 },
            { "path": { "static": { "at": [0.6, 0.5, 0.0] } } },
            { "path": { "keyframes": { "times": [0.0, 1.0], "points": [[0.9, 0.5, 0.0], [1.0, 0.5, 0.0]] } } },
            { "path": { "circle": { "center": [0.0, 1.0, 0.0], "radius": 0.1, "omega": 1.0, "phase": 0.0,
                                    "e1": [1.0, 0.0, 0.0], "e2": [0.0, 1.0, 0.0] } } },
            { "path": { "oscillate": { "center": [0.0, 1.5, 0.0], "amplitude": [0.1, 0.0, 0.0], "omega": 1.0, "phase": 0.0 } } }
        ],
        "lattices": [
            { "origin": [-0.5, 0.2, -0.2], "counts": [2, 2, 2], "spacing": [0.15, 0.15, 0.15], "mass": 0.5,
              "radius": 0.05, "velocity": [0.0, 0.0, 0.0], "jitter": 0.1, "seed": 2, "kind": 3 }
        ],
        "cloths": [
            { "origin": [-0.5, 1.0, -0.5], "u": [0.1, 0.0, 0.0], "w": [0.0, 0.0, 0.1], "nu": 3, "nw": 3,
              "mass": 0.01, "k": 10.0, "kd": 0.01, "shear": true, "pinned": [[0, 0]], "radius": 0.01 }
        ],
        "forces": {
            "gravity": [0.0, -9.81, 0.0],
            "wind": [ { "gust": { "base": [0.0, 0.0, 0.0], "amplitude": [0.01, 0.0, 0.0], "period": 2.0 } },
                      { "uniform": { "value": [0.0, 0.0, 0.001] } } ],
            "drag": { "k": 0.01, "air": [ { "vortex": { "center": [0.0, 0.0, 0.0], "axis": [0.0, 0.0, 1.0], "strength": 0.1, "core": 0.2 } } ] },
            "magnets": { "mu": 0.1, "softening": 0.05, "theta": 0.0 },
            "springs": [ { "a": 0, "b": 6, "k": 1.0, "kd": 0.01, "rest": 0.3 } ],
            "flock": { "repulsion": 0.01, "repulsion_length": 0.1, "attraction": 0.005, "attraction_length": 0.5, "cutoff": 0.5 },
            "propulsion": { "alpha": 0.01, "beta": 0.01 }
        },
        "colliders": [
            { "shape": { "box": { "min": [-2.0, 0.0, -2.0], "max": [2.0, 3.0, 2.0] } }, "side": "inside",
              "restitution": 0.5, "static_friction": 0.4, "kinetic_friction": 0.3 },
            { "shape": { "sphere": { "center": [1.5, 2.5, 1.5], "radius": 0.2 } }, "side": "outside", "restitution": 0.2 },
            { "shape": { "plane": { "point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0] } }, "restitution": 0.1,
              "path": { "line": { "start": [0.0, -0.5, 0.0], "velocity": [0.0, 0.0, 0.0] } },
              "spin": { "pivot": [0.0, 0.0, 0.0], "omega": [0.0, 0.1, 0.0] } },
            { "shape": { "polyhedron": { "planes": [
                [[1.0, 0.0, 1.0], [1.0, 0.0, 0.0]], [[0.8, 0.0, 1.0], [-1.0, 0.0, 0.0]],
                [[1.0, 0.2, 1.0], [0.0, 1.0, 0.0]], [[1.0, 0.0, 1.0], [0.0, -1.0, 0.0]],
                [[1.0, 0.0, 1.0], [0.0, 0.0, 1.0]], [[1.0, 0.0, 0.8], [0.0, 0.0, -1.0]] ] } }, "restitution": 0.5 }
        ],
        "ball_contacts": { "restitution": 0.5, "static_friction": 0.2, "kinetic_friction": 0.1 },
        "guard": { "energy": 10.0, "stretch": 10.0 },
        "output": { "sample_every": 5, "frames": [0.0], "gif_frames": 2, "sequence": 2,
                    "trajectory": { "format": "csv", "frames": 2 }, "view": "oblique",
                    "camera": { "yaw": 10.0, "pitch": 20.0 }, "color": "kind", "size": [64, 64] }
    })
}

/// The sink with an emitter instead of ball contacts.
fn sink_with_emitter() -> Value {
    let mut v = sink();
    v.as_object_mut().unwrap().remove("ball_contacts");
    v["emitters"] = json!([{ "position": [0.0, 0.1, 0.0], "direction": [0.0, 1.0, 0.0], "spread": 0.2,
        "speed": 1.0, "speed_jitter": 0.1, "rate": 100.0, "lifetime": 0.5, "mass": 0.001,
        "radius": 0.01, "start": 0.0, "stop": 1.0, "seed": 3 }]);
    v
}

fn sink_for(section: &str) -> Value {
    if section.starts_with("emitters") {
        sink_with_emitter()
    } else {
        sink()
    }
}

/// JSON path of the first object of a section in `v`, as a list of keys
/// and indices, e.g. `colliders[]` → ["colliders", 0].
fn locate(v: &Value, section: &str) -> Vec<Value> {
    if section.is_empty() {
        return Vec::new();
    }
    // Variant sections: the first object holding the variant key under
    // the right parent.
    if let Some((kind, variant)) = section.split_once('.')
        && ["field", "path", "shape"].contains(&kind)
    {
        fn find(v: &Value, parent: &str, kind: &str, variant: &str, at: &mut Vec<Value>) -> bool {
            match v {
                Value::Object(m) => {
                    let fits = match kind {
                        "field" => parent == "wind" || parent == "air",
                        k => parent == k,
                    };
                    if fits && m.contains_key(variant) {
                        at.push(json!(variant));
                        return true;
                    }
                    for (k, x) in m {
                        at.push(json!(k));
                        if find(x, k, kind, variant, at) {
                            return true;
                        }
                        at.pop();
                    }
                    false
                }
                Value::Array(a) => {
                    for (i, x) in a.iter().enumerate() {
                        at.push(json!(i));
                        if find(x, parent, kind, variant, at) {
                            return true;
                        }
                        at.pop();
                    }
                    false
                }
                _ => false,
            }
        }
        let mut at = Vec::new();
        assert!(
            find(v, "", kind, variant, &mut at),
            "no {section} in the sink"
        );
        return at;
    }
    // Plain sections: in a list, the first element that has the next key.
    let parts: Vec<&str> = section.split('.').collect();
    let mut at = Vec::new();
    for (n, part) in parts.iter().enumerate() {
        match part.strip_suffix("[]") {
            Some(k) => {
                at.push(json!(k));
                let list = get(v, &at).as_array().unwrap();
                let i = match parts.get(n + 1) {
                    Some(next) => list
                        .iter()
                        .position(|e| !e[*next].is_null())
                        .unwrap_or_else(|| panic!("no {section} in the sink")),
                    None => 0,
                };
                at.push(json!(i));
            }
            None => at.push(json!(part)),
        }
    }
    at
}

fn get<'a>(v: &'a Value, at: &[Value]) -> &'a Value {
    at.iter().fold(v, |v, k| match k {
        Value::String(s) => &v[s.as_str()],
        Value::Number(n) => &v[n.as_u64().unwrap() as usize],
        _ => unreachable!(),
    })
}

fn get_mut<'a>(v: &'a mut Value, at: &[Value]) -> &'a mut Value {
    at.iter().fold(v, |v, k| match k {
        Value::String(s) => &mut v[s.as_str()],
        Value::Number(n) => &mut v[n.as_u64().unwrap() as usize],
        _ => unreachable!(),
    })
}

/// `colliders[0].shape.box` for ["colliders", 0, "shape", "box"].
fn dotted(at: &[Value]) -> String {
    let mut s = String::new();
    for k in at {
        match k {
            Value::String(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Value::Number(n) => s.push_str(&format!("[{n}]")),
            _ => unreachable!(),
        }
    }
    s
}

/// The canonical (parsed and re-serialised) form of the whole sink: the
/// spec for everything, the registry's canonical form under `forces`.
fn canonical(v: &Value) -> Value {
    let spec: SceneSpec = serde_json::from_value(v.clone()).unwrap();
    let mut out = serde_json::to_value(&spec).unwrap();
    let p = Particles::new();
    let ctx = |k: &str| BuildCtx {
        particles: &p,
        dt: 0.001,
        at: format!("forces.{k}"),
    };
    let Some(forces) = v["forces"].as_object() else {
        return out;
    };
    for e in registry() {
        if let Some(f) = forces.get(e.key) {
            out["forces"][e.key] = (e.canonical)(f, &ctx(e.key)).unwrap();
        }
    }
    out
}

#[test]
fn every_section_lists_exactly_the_fields_the_parser_reads() {
    let docs = sections();
    assert!(docs.len() >= 30, "{} sections", docs.len());
    for s in &docs {
        let documented: std::collections::BTreeSet<String> =
            s.rows.iter().map(|r| r.field.clone()).collect();
        let actual: std::collections::BTreeSet<String> = if s.path == "forces" {
            registry().iter().map(|e| e.key.to_string()).collect()
        } else {
            let v = canonical(&sink_for(&s.path));
            let at = locate(&sink_for(&s.path), &s.path);
            get(&v, &at)
                .as_object()
                .unwrap_or_else(|| panic!("{}: not an object", s.path))
                .keys()
                .cloned()
                .collect()
        };
        assert_eq!(documented, actual, "section `{}`", s.path);
    }
}

#[test]
fn every_default_is_what_the_parser_fills_in() {
    for s in sections() {
        if s.path == "forces" {
            continue;
        }
        // The section's object with its required fields only.
        let mut v = sink_for(&s.path);
        let at = locate(&v, &s.path);
        let obj = get_mut(&mut v, &at)
            .as_object_mut()
            .unwrap_or_else(|| panic!("{}: not an object", s.path));
        for r in &s.rows {
            if r.default != "required" {
                obj.remove(&r.field);
            }
        }
        let c = canonical(&v);
        let got = get(&c, &at);
        for r in &s.rows {
            if r.default == "required" {
                continue;
            }
            let Ok(expect) = serde_json::from_str::<Value>(&r.default) else {
                continue; // prose ("defaults below", "absent")
            };
            assert_eq!(got[&r.field], expect, "`{}.{}`", s.path, r.field);
        }
    }
}

fn simple_range(range: &str) -> Option<(&'static str, f64, f64)> {
    let first = range.split(';').next().unwrap().trim();
    let num = |s: &str| -> Option<f64> {
        match s.trim() {
            "pi" => Some(std::f64::consts::PI),
            t => t.parse().ok(),
        }
    };
    if let Some(r) = first.strip_prefix(">= ") {
        return num(r).map(|a| (">=", a, 0.0));
    }
    if let Some(r) = first.strip_prefix("> ") {
        return num(r).map(|a| (">", a, 0.0));
    }
    if let Some(r) = first.strip_prefix("<= ") {
        return num(r).map(|a| ("<=", a, 0.0));
    }
    let inner = first.strip_prefix("in [")?.strip_suffix(']')?;
    let (a, b) = inner.split_once(", ")?;
    Some(("in", num(a)?, num(b)?))
}

#[test]
fn every_simple_range_is_enforced_with_its_message() {
    let mut checked = 0;
    for s in sections() {
        for r in &s.rows {
            let Some((op, a, b)) = simple_range(&r.range) else {
                continue;
            };
            let first = r.range.split(';').next().unwrap().trim().to_string();
            let integer = r.ty.contains("usize") || r.ty.contains("u32");
            let mut bad = match op {
                ">=" => vec![a - 1.0],
                ">" => vec![a, a - 1.0],
                "<=" => vec![a + 1.0],
                _ => vec![a - 1.0, b + 1.0],
            };
            if integer {
                bad.retain(|x| *x >= 0.0);
            }
            let base = sink_for(&s.path);
            let at = locate(&base, &s.path);
            for x in bad {
                let mut v = base.clone();
                let list = r.ty.starts_with('[');
                let value = if integer { json!(x as u64) } else { json!(x) };
                let slot = &mut get_mut(&mut v, &at)[&r.field];
                let field = if list {
                    // A list: its first element out of range.
                    let mut l = slot.as_array().cloned().unwrap_or_default();
                    if l.is_empty() {
                        l.push(value.clone());
                    }
                    l[0] = value;
                    *slot = json!(l);
                    format!("{}.{}[0]", dotted(&at), r.field)
                } else {
                    *slot = value;
                    if at.is_empty() {
                        r.field.clone()
                    } else {
                        format!("{}.{}", dotted(&at), r.field)
                    }
                };
                match Scene::from_json(&v.to_string()) {
                    Err(ParticleError::OutOfRange {
                        field: f, allowed, ..
                    }) => {
                        assert_eq!(f, field, "{} = {x}", field);
                        assert!(
                            allowed.contains(&first),
                            "{field}: `{allowed}` vs `{first}`"
                        );
                    }
                    other => panic!("{field} = {x}: {other:?}"),
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 50, "only {checked} range checks");
}

#[test]
fn the_sinks_are_valid_scenes() {
    Scene::from_json(&sink().to_string()).unwrap();
    Scene::from_json(&sink_with_emitter().to_string()).unwrap();
}
