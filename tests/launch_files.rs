//! The launch files shipped in `launch/` load, and every node's parameters pass the checks
//! `brash run` makes before anything starts — a key renamed or a range tightened in the code
//! shows up here, not in a user's first run. The paper's scene's variants say what their
//! headers say they are.

use std::path::{Path, PathBuf};

/// The files of `launch/` whose names `keep` accepts (hidden ones never), sorted.
fn shipped(keep: impl Fn(&str) -> bool) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("launch");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("launch/")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            !name.starts_with('.') && keep(name)
        })
        .collect();
    files.sort();
    files
}

fn launch_files() -> Vec<PathBuf> {
    shipped(|name| name.ends_with(".toml") && !name.ends_with(".study.toml"))
}

/// The DEM node's parameters of launch file `file`.
fn dem_params(file: &str) -> serde_json::Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("launch")
        .join(file);
    let plan = brash_launch::load(&path).unwrap_or_else(|e| panic!("{file}: {e}"));
    let dem = plan
        .nodes
        .iter()
        .find(|n| n.name == "dem")
        .unwrap_or_else(|| panic!("{file}: no dem node"));
    dem.params.clone()
}

fn dem_scene(file: &str) -> serde_json::Value {
    dem_params(file)["scene"].clone()
}

#[test]
fn every_shipped_launch_file_loads_and_passes_the_parameter_checks() {
    let files = launch_files();
    assert!(files.len() >= 8, "only {} launch files found", files.len());
    for path in &files {
        let name = path.display().to_string();
        let plan = brash_launch::load(path).unwrap_or_else(|e| panic!("{name}: {e}"));
        brash::check::check_plan(&plan, &name).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn the_paper_scenes_variants_differ_from_it_where_their_headers_say() {
    // The launch file's step divides the coupling interval only (its header's figures).
    assert_eq!(
        dem_params("channel-6kn-90.toml")["step_divides"],
        "coupling_interval"
    );
    let base = dem_scene("channel-6kn-90.toml");
    let preview = dem_scene("channel-6kn-90-preview.toml");
    let reference = dem_scene("channel-6kn-90-reference.toml");
    assert_eq!(base["level_ice"]["model"], "rigid");
    assert!(base["window"].get("behind_bow_m").is_none());
    // The preview: the window cut 60 m behind the bow and 14 steps per contact, nothing else
    // of the scene changed.
    assert_eq!(preview["window"]["behind_bow_m"], 60.0);
    assert_eq!(preview["steps_per_contact"], 14);
    assert!(
        base.get("steps_per_contact").is_none(),
        "the base takes the default, 20"
    );
    let mut preview_rest = preview.clone();
    preview_rest["window"]
        .as_object_mut()
        .unwrap()
        .remove("behind_bow_m");
    preview_rest["window"]["behind_m"] = base["window"]["behind_m"].clone();
    preview_rest
        .as_object_mut()
        .unwrap()
        .remove("steps_per_contact");
    assert_eq!(preview_rest, base, "the preview's scene differs elsewhere");
    // The reference: bonded edges, nothing else of the scene changed.
    assert_eq!(reference["level_ice"]["model"], "bonded");
    let mut reference_rest = reference.clone();
    reference_rest["level_ice"]["model"] = "rigid".into();
    assert_eq!(
        reference_rest, base,
        "the reference's scene differs elsewhere"
    );
}

#[test]
fn every_shipped_study_file_resolves_its_runs() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("launch");
    let studies = shipped(|name| name.ends_with(".study.toml"));
    assert!(
        studies.len() >= 3,
        "only {} study files found",
        studies.len()
    );
    for path in &studies {
        let name = path.display().to_string();
        let study = brash::study::file::resolve(path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!study.runs.is_empty(), "{name}: no runs");
        for run in &study.runs {
            brash::check::check_plan(&run.plan, &run.name)
                .unwrap_or_else(|e| panic!("{name}: {}: {e}", run.name));
        }
    }
    // The paper's study at the preview setting: the twelve sub-conditions on the preview scene.
    let preview = brash::study::file::resolve(&dir.join("table1-paper-preview.study.toml"))
        .expect("the preview study resolves");
    assert_eq!(preview.runs.len(), 12);
    assert!(preview.base.ends_with("launch/channel-6kn-90-preview.toml"));
}
