//! The architecture's promises that a build can check: the physics of each stage builds without
//! the transport (issue 17) — with its `node` feature off, no physics crate depends on iceoryx2,
//! `brash-runtime` or `brash-launch`.

use std::process::Command;

#[test]
fn physics_crates_build_without_the_transport() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    for krate in [
        "brash-dem",
        "brash-fem",
        "brash-fluid",
        "brash-coupler",
        "brash-fatigue",
        "brash-hull",
        "brash-schemas",
    ] {
        let tree = |features: &[&str]| {
            let out = Command::new(&cargo)
                .args(["tree", "-p", krate, "-e", "normal", "--prefix", "none"])
                .args(features)
                .current_dir(env!("CARGO_MANIFEST_DIR"))
                .output()
                .expect("cargo runs");
            assert!(
                out.status.success(),
                "cargo tree -p {krate}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            String::from_utf8(out.stdout).unwrap()
        };
        let transport = |t: &str| {
            t.lines()
                .filter(|l| {
                    let name = l.split_whitespace().next().unwrap_or("");
                    matches!(name, "iceoryx2" | "brash-runtime" | "brash-launch")
                })
                .map(str::to_string)
                .collect::<Vec<_>>()
        };
        let without = tree(&["--no-default-features"]);
        assert!(without.contains(krate), "{without}");
        assert_eq!(transport(&without), Vec::<String>::new(), "{krate}: {without}");
        // The check can fail: the node crates' default build does pull the transport in.
        if matches!(krate, "brash-dem" | "brash-fem" | "brash-fatigue") {
            assert!(!transport(&tree(&[])).is_empty(), "{krate} with its node");
        }
    }
}
