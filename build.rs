//! Records where the build came from (git revision, versions of the core crates), so that every
//! recording can say which code made it.

use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=.git/HEAD");
    println!("cargo:rerun-if-changed=.git/index");
    println!("cargo:rerun-if-changed=Cargo.lock");
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let revision = match git(&["rev-parse", "HEAD"]) {
        Some(rev) => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty { format!("{rev}-dirty") } else { rev }
        }
        None => "unknown (not built from a git checkout)".to_string(),
    };
    println!("cargo:rustc-env=BRASH_GIT_REVISION={revision}");

    let wanted = [
        "iceoryx2",
        "mcap",
        "serde_json",
        "schemars",
        "toml",
        "faer",
        "nalgebra",
        "rayon",
    ];
    let lock = std::fs::read_to_string("Cargo.lock").unwrap_or_default();
    let mut versions = vec![format!(
        "brash {}",
        std::env::var("CARGO_PKG_VERSION").unwrap_or_default()
    )];
    let mut name = None;
    for line in lock.lines() {
        if let Some(n) = line.strip_prefix("name = ") {
            name = Some(n.trim_matches('"').to_string());
        } else if let (Some(v), Some(n)) = (line.strip_prefix("version = "), name.take())
            && wanted.contains(&n.as_str())
        {
            versions.push(format!("{n} {}", v.trim_matches('"')));
        }
    }
    println!(
        "cargo:rustc-env=BRASH_CRATE_VERSIONS={}",
        versions.join("; ")
    );
}
