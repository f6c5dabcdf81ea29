//! Replays the fuzz targets (tests/fuzz/targets.rs) on stable, in every `cargo test`: the inputs
//! fuzzing once crashed on (tests/fuzz/regressions/TARGET/), the seed corpora (the repository's own
//! scenes and URDFs), and mutations of the seeds (truncations and byte flips).

#[path = "fuzz/targets.rs"]
#[allow(dead_code)]
mod targets;

use std::path::{Path, PathBuf};

fn files(dir: &str, ext: Option<&str>) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let mut out: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap_or_else(|e| panic!("{}: {e}", root.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && ext.is_none_or(|x| p.extension().is_some_and(|e| e == x)))
        .collect();
    out.sort();
    out
}

fn replay(target: fn(&[u8]), inputs: &[PathBuf]) -> usize {
    // Relative URDF paths of scenes resolve from the repository root, as under cargo fuzz.
    std::env::set_current_dir(env!("CARGO_MANIFEST_DIR")).unwrap();
    for p in inputs {
        let data = std::fs::read(p).unwrap();
        target(&data);
        // Mutations of the seeds: every 7th truncation and single-byte corruptions.
        for cut in (0..data.len()).step_by(data.len() / 7 + 1) {
            target(&data[..cut]);
        }
        for (i, b) in [b'<', b'"', b'=', b'\n', 0xff, b'9'].iter().enumerate() {
            let mut m = data.clone();
            if !m.is_empty() {
                let at = (i * 7919) % m.len();
                m[at] = *b;
                target(&m);
            }
        }
    }
    inputs.len()
}

#[test]
fn scene_target_replays_its_regressions_and_seeds() {
    let mut inputs = files("tests/fuzz/regressions/scene", None);
    inputs.extend(files("scenes/paper", Some("toml")));
    inputs.extend(files("scenes/rapier", Some("toml")));
    assert!(replay(targets::scene, &inputs) > 10);
}

#[test]
fn urdf_target_replays_its_regressions_and_seeds() {
    let mut inputs = files("tests/fuzz/regressions/urdf", None);
    inputs.extend(files("urdf", Some("urdf")));
    assert!(replay(targets::urdf, &inputs) >= 2);
}

#[test]
fn drag_target_replays_its_regressions_and_random_states() {
    let inputs = files("tests/fuzz/regressions/drag", None);
    replay(targets::drag, &inputs);
    // A deterministic stream of byte patterns: every f32 class (NaN, ±inf, subnormal, huge).
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    for _ in 0..2000 {
        let data: Vec<u8> = (0..160)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 24) as u8
            })
            .collect();
        targets::drag(&data);
    }
}
