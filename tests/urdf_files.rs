//! The repository's URDF files are the generator's output for the reference parameters.

use aerotail::urdf::{MonopodSpec, MonopodTail};

fn repo_file(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("urdf")
        .join(name)
}

/// Checks `path` against `want`, or writes it with `AEROTAIL_BLESS=1`.
fn check(path: &std::path::Path, want: &str, command: &str) {
    if std::env::var_os("AEROTAIL_BLESS").is_some() {
        std::fs::write(path, want).unwrap();
    }
    let have = std::fs::read_to_string(path).unwrap();
    assert!(
        have == want,
        "{} is stale: run `{command} -o {}` (or AEROTAIL_BLESS=1 cargo test --release)",
        path.display(),
        path.display()
    );
}

#[test]
fn checked_in_urdf_files_equal_the_generator_output() {
    for tail in [MonopodTail::Rw, MonopodTail::Aerotail] {
        let want = MonopodSpec::reference(tail).to_urdf_string().unwrap();
        check(
            &repo_file(&format!("monopod_{}.urdf", tail.name())),
            &want,
            &format!("aerotail urdf --tail-kind {}", tail.name()),
        );
    }
    let want = MonopodSpec::reference_two_tails(None)
        .to_urdf_string()
        .unwrap();
    check(
        &repo_file("monopod_aerotail_2tails.urdf"),
        &want,
        "aerotail urdf --tail-kind aerotail --tails 2",
    );
}
