//! The architecture's promises that a build can check (issue 17): the physics of each stage builds
//! without the transport — with its `node` feature off, no physics crate depends on iceoryx2,
//! `brash-runtime` or `brash-launch` — and no module imports one that imports it back.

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
        assert_eq!(
            transport(&without),
            Vec::<String>::new(),
            "{krate}: {without}"
        );
        // The check can fail: the node crates' default build does pull the transport in.
        if matches!(krate, "brash-dem" | "brash-fem" | "brash-fatigue") {
            assert!(!transport(&tree(&[])).is_empty(), "{krate} with its node");
        }
    }
}

/// The modules a source file names (`crate::NAME` or, inside a folder module, `super::NAME`),
/// outside comments and its test module.
fn named_modules(text: &str, prefix: &str) -> std::collections::BTreeSet<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let mut out = std::collections::BTreeSet::new();
    for line in code.lines().filter(|l| !l.trim_start().starts_with("//")) {
        let mut rest = line;
        while let Some(at) = rest.find(prefix) {
            rest = &rest[at + prefix.len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.insert(name);
            }
        }
    }
    out
}

/// A cycle in `graph`, if there is one.
fn find_cycle(
    graph: &std::collections::BTreeMap<String, std::collections::BTreeSet<String>>,
) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        graph: &std::collections::BTreeMap<String, std::collections::BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut std::collections::BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(at) = path.iter().position(|p| p == n) {
            let mut cycle = path[at..].to_vec();
            cycle.push(n.to_string());
            return Some(cycle);
        }
        if done.contains(n) {
            return None;
        }
        path.push(n.to_string());
        for d in graph.get(n).into_iter().flatten() {
            if graph.contains_key(d)
                && let Some(c) = visit(d, graph, path, done)
            {
                return Some(c);
            }
        }
        path.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = std::collections::BTreeSet::new();
    graph
        .keys()
        .find_map(|n| visit(n, graph, &mut Vec::new(), &mut done))
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    use std::collections::{BTreeMap, BTreeSet};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for krate in [
        "dem", "fem", "fluid", "coupler", "fatigue", "hull", "launch", "runtime",
    ] {
        let src = root.join("nodes").join(krate).join("src");
        // Top-level modules, and the submodules of each folder module.
        let mut top: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        let mut folders: BTreeMap<String, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
        let mut files = vec![src.clone()];
        while let Some(p) = files.pop() {
            if p.is_dir() {
                files.extend(std::fs::read_dir(&p).unwrap().flatten().map(|e| e.path()));
                continue;
            }
            if p.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let rel = p.strip_prefix(&src).unwrap().with_extension("");
            let parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            let text = std::fs::read_to_string(&p).unwrap();
            let name = parts[0].clone();
            if name == "lib" || name == "main" {
                continue;
            }
            let deps = named_modules(&text, "crate::");
            top.entry(name.clone())
                .or_default()
                .extend(deps.into_iter().filter(|d| *d != name));
            if parts.len() == 2 && parts[1] != "mod" {
                let sub = parts[1].clone();
                let mut deps = named_modules(&text, "super::");
                deps.extend(named_modules(&text, &format!("crate::{name}::")));
                folders
                    .entry(name)
                    .or_default()
                    .entry(sub.clone())
                    .or_default()
                    .extend(deps.into_iter().filter(|d| *d != sub));
            }
        }
        assert!(
            top.len() > 1,
            "{krate}: no modules found in {}",
            src.display()
        );
        assert_eq!(find_cycle(&top), None, "brash-{krate}: an import cycle");
        for (folder, graph) in &folders {
            assert_eq!(
                find_cycle(graph),
                None,
                "brash-{krate}::{folder}: an import cycle"
            );
        }
    }
    // The check can fail: a cycle is found where there is one.
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.entry("a".into()).or_default().insert("b".into());
    g.entry("b".into()).or_default().insert("a".into());
    assert!(find_cycle(&g).is_some());
}
