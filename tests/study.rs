//! `brash study` and `brash report` end to end on the small chain scene (issue 20): the resolved
//! runs consistent with Table 1 by construction; an interrupted study resumed without running
//! its finished sub-conditions again, with the same total bit for bit as an uninterrupted one;
//! the study re-assessed from its recorded ice (`--replay-from fem`) reproduces every stress and
//! damage bit for bit, and with another S-N curve gives another damage without running the ice; the report written with every figure, and rendered (headless Chromium, where
//! installed) to a page that is not blank.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::*;

/// A study file of `sub_conditions` on launch/study-small.toml, its directory `dir`.
fn study_file(dir: &Path, sub_conditions: &str) -> PathBuf {
    let base = repo().join("launch/study-small.toml");
    let text = format!(
        r#"[study]
name = "t"
base = "{}"
dir = "out"
sub_conditions = {sub_conditions}

[rule]
load_shape = 1.2
load_scale_kn = 20.0
impacts_per_nmile = 2000.0
hot_spots = [{{ id = 1, frame_span_m = 1.0, section_modulus_cm3 = 25.0 }}, {{ id = 4, frame_span_m = 1.0, section_modulus_cm3 = 25.0, scf = 1.5 }}]
"#,
        base.display()
    );
    let path = dir.join("study.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn study_json(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("out/study.json")).unwrap()).unwrap()
}

/// `brash study FILE --replay-from fem --jobs 2` in `dir`, and the replay's study.json.
fn replay_from_fem(dir: &Path, file: &Path) -> serde_json::Value {
    let run = run_brash(
        dir,
        &[
            "study",
            file.to_str().unwrap(),
            "--replay-from",
            "fem",
            "--jobs",
            "2",
        ],
    );
    assert_ok(&run);
    serde_json::from_slice(&std::fs::read(dir.join("out/replay-fem/study.json")).unwrap()).unwrap()
}

fn mtime(p: &Path) -> std::time::SystemTime {
    std::fs::metadata(p).unwrap().modified().unwrap()
}

#[test]
fn a_small_study_is_consistent_resumes_after_an_interruption_and_reports() {
    // --- Uninterrupted: sub-conditions 4 and 7 (6 and 9 kn at 50 %), two at once. ---
    let a = scratch();
    let file_a = study_file(a.path(), "[4, 7]");
    let run = run_brash(
        a.path(),
        &["study", file_a.to_str().unwrap(), "--jobs", "2"],
    );
    let err = assert_ok(&run);
    assert!(err.contains("sc04") && err.contains("ETA"), "{err}");
    let ja = study_json(a.path());
    // Each resolved run carries Table 1's speed and concentration in the DEM scene and the same
    // number in the fatigue node; the damage says the same sub-condition.
    for (n, speed, conc) in [(4u32, 6.0, 0.5), (7, 9.0, 0.5)] {
        let launch: toml::Table = toml::from_str(
            &std::fs::read_to_string(a.path().join(format!("out/sc{n:02}.toml"))).unwrap(),
        )
        .unwrap();
        let scene = &launch["nodes"]["dem"]["params"]["scene"];
        assert_eq!(scene["speed_kn"].as_float(), Some(speed));
        assert_eq!(scene["ice"]["concentration"].as_float(), Some(conc));
        assert_eq!(
            launch["nodes"]["fatigue"]["params"]["sub_condition"].as_integer(),
            Some(n as i64)
        );
        assert!(
            launch["nodes"]["fatigue"]["params"]
                .get("speed_kn")
                .is_none(),
            "the speed is stated once"
        );
    }
    let runs = ja["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for r in runs {
        assert_eq!(r["reused"], false);
        for d in r["damage"].as_array().unwrap() {
            assert_eq!(d["sub_condition"], r["sub_condition"], "{d}");
            // Eq. 22's S/L: 21 130 nmile over the distance sailed in the counted window, which
            // runs from the first stress sample (one 2 ms load step in) to the last: 0.598 s.
            let sailed_nmile = r["speed_kn"].as_f64().unwrap() * 0.598 / 3600.0;
            let scale = d["life_scale"].as_f64().unwrap();
            assert!(
                (scale - 21_130.0 / sailed_nmile).abs() / scale < 1e-6,
                "{d}"
            );
        }
    }
    // Eq. 23: each total is the sum of its sub-conditions' damage, in Table 1's order.
    for t in ja["totals"].as_array().unwrap() {
        let id = &t["hot_spot_id"];
        let sum: f64 = runs
            .iter()
            .flat_map(|r| r["damage"].as_array().unwrap().iter())
            .filter(|d| &d["hot_spot_id"] == id)
            .map(|d| d["life_damage"].as_f64().unwrap())
            .sum();
        assert_eq!(t["total_damage"].as_f64().unwrap(), sum, "{t}");
        assert!(sum > 0.0, "the ice reaches the bow in both: {t}");
    }
    assert_eq!(
        ja["missing"].as_array().unwrap().len(),
        10,
        "{}",
        ja["missing"]
    );

    // `fatigue total` over the study's recordings gives the study's totals; a run of another
    // ship (the synthetic stresses: no scene, no FEM) is refused from the sum unless told.
    let recs = [
        a.path().join("out/sc04.mcap"),
        a.path().join("out/sc07.mcap"),
    ];
    let r: Vec<&str> = recs.iter().map(|p| p.to_str().unwrap()).collect();
    let total = run_brash(a.path(), &["fatigue", "total", r[0], r[1], "--json"]);
    assert_ok(&total);
    let total: serde_json::Value = serde_json::from_slice(&total.stdout).unwrap();
    for (t, s) in total["hot_spots"]
        .as_array()
        .unwrap()
        .iter()
        .zip(ja["totals"].as_array().unwrap())
    {
        assert_eq!(t["total_damage"], s["total_damage"]);
    }
    let other = a.path().join("synthetic.mcap");
    let scene = repo().join("launch/synthetic-stress.toml");
    assert_ok(&run_brash(
        a.path(),
        &[
            "run",
            scene.to_str().unwrap(),
            "--output",
            other.to_str().unwrap(),
        ],
    ));
    let mixed = run_brash(
        a.path(),
        &["fatigue", "total", r[0], other.to_str().unwrap()],
    );
    let err = String::from_utf8_lossy(&mixed.stderr);
    assert_eq!(mixed.status.code(), Some(2), "{err}");
    assert!(
        err.contains("another ship") && err.contains("--allow-mixed"),
        "{err}"
    );
    let allowed = run_brash(
        a.path(),
        &[
            "fatigue",
            "total",
            r[0],
            other.to_str().unwrap(),
            "--allow-mixed",
        ],
    );
    assert_ok(&allowed);

    // --- Interrupted after its first sub-condition, then resumed. One run at a time. ---
    let b = scratch();
    let file_b = study_file(b.path(), "[4, 7]");
    let mut child = Command::new(brash())
        .args(["study", file_b.to_str().unwrap(), "--jobs", "1"])
        .current_dir(b.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let first = b.path().join("out/sc04.run.json");
    let started = Instant::now();
    while !first.exists() {
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "sc04 never finished"
        );
        assert!(child.try_wait().unwrap().is_none(), "the study ended early");
        std::thread::sleep(Duration::from_millis(50));
    }
    // SIGTERM to the study: it passes it on to the running sc07 and says how to resume.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGTERM);
    }
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("interrupted") && err.contains("resume"),
        "{err}"
    );
    assert!(!b.path().join("out/sc07.mcap").exists(), "{err}");
    assert!(!b.path().join("out/study.json").exists(), "{err}");
    let sc04_time = mtime(&b.path().join("out/sc04.mcap"));
    // Resumed: sc04 reused (its recording untouched), only sc07 run.
    let run = run_brash(
        b.path(),
        &["study", file_b.to_str().unwrap(), "--jobs", "1"],
    );
    let err = assert_ok(&run);
    assert!(err.contains("1 of 2 sub-conditions done already"), "{err}");
    assert!(!err.contains("sc04 (6 kn"), "sc04 ran again: {err}");
    assert_eq!(mtime(&b.path().join("out/sc04.mcap")), sc04_time);
    let jb = study_json(b.path());
    assert_eq!(jb["runs"][0]["reused"], true);
    assert_eq!(jb["runs"][1]["reused"], false);
    // The same total, bit for bit, as the uninterrupted study (other directory, other number
    // of runs at once).
    assert_eq!(ja["totals"], jb["totals"]);
    for k in 0..2 {
        assert_eq!(ja["runs"][k]["damage"], jb["runs"][k]["damage"]);
    }
    // Run once more: everything reused, nothing run, the same result.
    let run = run_brash(b.path(), &["study", file_b.to_str().unwrap(), "--json"]);
    assert_ok(&run);
    let again: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(again["totals"], ja["totals"]);
    assert!(
        again["runs"]
            .as_array()
            .unwrap()
            .iter()
            .all(|r| r["reused"] == true)
    );

    // --- Re-assessed from the recorded ice (--replay-from fem): the FEM and fatigue nodes
    // fed the recorded loads by a player reproduce every stress and damage bit for bit. ---
    let ice_time = mtime(&a.path().join("out/sc07.mcap"));
    let replayed = replay_from_fem(a.path(), &file_a);
    assert_eq!(replayed["totals"], ja["totals"]);
    for k in 0..2 {
        assert_eq!(replayed["runs"][k]["damage"], ja["runs"][k]["damage"]);
    }
    for n in ["sc04", "sc07"] {
        let live = payloads(&a.path().join(format!("out/{n}.mcap")), "/hot_spot_stress");
        let again = payloads(
            &a.path().join(format!("out/replay-fem/{n}.mcap")),
            "/hot_spot_stress",
        );
        assert_eq!(live.len(), 300);
        assert_eq!(again.len(), 300);
        // The same items at the same step and time (the header's run id is the replay's own).
        for (x, y) in live.iter().zip(&again) {
            let x: serde_json::Value = serde_json::from_slice(x).unwrap();
            let y: serde_json::Value = serde_json::from_slice(y).unwrap();
            assert_eq!(
                x["items"], y["items"],
                "{n}: the replayed FEM's stresses differ"
            );
            assert_eq!(x["header"]["sim_time_s"], y["header"]["sim_time_s"]);
            assert_eq!(x["header"]["step"], y["header"]["step"]);
        }
    }
    // With another S-N curve the same ice gives another damage; the ice is not run again.
    let text = std::fs::read_to_string(&file_a).unwrap();
    std::fs::write(
        &file_a,
        format!("{text}\n[fatigue]\ncurve = \"F-seawater-cp\"\n"),
    )
    .unwrap();
    let f_curve = replay_from_fem(a.path(), &file_a);
    assert_eq!(f_curve["curve"], "F-seawater-cp");
    for (f, d) in f_curve["totals"]
        .as_array()
        .unwrap()
        .iter()
        .zip(ja["totals"].as_array().unwrap())
    {
        // The F curve in seawater is below D in air: more damage from the same stresses.
        assert!(
            f["total_damage"].as_f64() > d["total_damage"].as_f64(),
            "{f} vs {d}"
        );
    }
    assert_eq!(mtime(&a.path().join("out/sc07.mcap")), ice_time);
    // The fatigue stage replayed from a study's recording: the same damage.
    let rec = a.path().join("out/sc07.mcap");
    assert_replays_identically(a.path(), &rec, "fatigue", "1 messages on 1 channel");
    // A replay's --output is not replaced without --force.
    let out = a.path().join("fatigue-again.mcap");
    let args = [
        "replay",
        rec.to_str().unwrap(),
        "--into",
        "fatigue",
        "--output",
        out.to_str().unwrap(),
    ];
    assert_ok(&run_brash(a.path(), &args));
    let again = run_brash(a.path(), &args);
    let err = String::from_utf8_lossy(&again.stderr);
    assert_eq!(again.status.code(), Some(2), "{err}");
    assert!(err.contains("exists") && err.contains("--force"), "{err}");
    let forced: Vec<&str> = args.iter().copied().chain(["--force"]).collect();
    assert_ok(&run_brash(a.path(), &forced));

    // --- The report: every figure in the page and on disk; rendered, not blank. ---
    let dir = a.path().join("out");
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    for fig in [
        "fig05-ice-load.svg",
        "fig06-mean-load.svg",
        "fig07-amplitude-pdf.svg",
        "fig09-stress.svg",
        "fig10-mean-stress.svg",
        "table2-damage.svg",
        "fig11-error-rate.svg",
        "fig12-rule.svg",
    ] {
        assert!(
            html.contains(fig) && md.contains(fig),
            "{fig} not in the report"
        );
        let svg = std::fs::read_to_string(dir.join(fig)).unwrap();
        // Plots have axes with units and a legend.
        assert!(svg.contains("<svg"), "{fig}");
        // Axis labels end in their unit ("simulated time, s", "hot-spot stress, MPa" …): the
        // y axis always, the x axis unless it is a category (sub-condition, hot spot).
        let units = [", s", ", kN", ", MPa", ", kn", ", %", ", -", ", 1/kN"];
        let labelled = svg
            .lines()
            .filter(|l| units.iter().any(|u| l.trim_end().ends_with(u)))
            .count();
        let categories =
            fig.starts_with("fig11") || fig.starts_with("fig12") || fig.starts_with("table2");
        let want = if categories { 1 } else { 2 };
        assert!(
            labelled >= want,
            "{fig}: {labelled} axis labels with a unit"
        );
        assert!(svg.len() > 2000, "{fig}: {} bytes", svg.len());
    }
    for must in [
        "Table 2",
        "paper",
        "D &lt; 0.5",
        "damage rises with ice concentration",
        "HS4 &gt; HS3 &gt; HS2 &gt; HS1",
        "rule-style",
        "FSICR R_CH",
        "Weibull",
        // 6 and 9 kn at 50 %: the damage's rise with speed taken apart.
        "rise with speed is made of",
        "damage of a cycle",
    ] {
        assert!(html.contains(must), "report lacks {must:?}");
    }
    // The paper's printed Table 2 beside brash's: HS4 of sub-condition 7 is 1.770e-2 there.
    assert!(
        html.contains("1.770e-2"),
        "the paper's Table 2 is not beside brash's"
    );
    // `brash report` writes the same page again from the directory.
    std::fs::remove_file(dir.join("report.html")).unwrap();
    assert_ok(&run_brash(a.path(), &["report", dir.to_str().unwrap()]));
    assert_eq!(
        std::fs::read_to_string(dir.join("report.html")).unwrap(),
        html
    );
    render_in_chromium(&dir.join("report.html"));
}

/// Renders the page in headless Chromium and checks the screenshot is a page, not blank.
fn render_in_chromium(page: &Path) {
    let Some(chromium) = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
    else {
        eprintln!(
            "skipped: the report's rendering check needs chromium (apt-get install chromium)"
        );
        return;
    };
    let shot = page.with_file_name("report.png");
    let out = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--window-size=1100,4000",
        ])
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap();
    assert!(shot.is_file(), "{}", String::from_utf8_lossy(&out.stderr));
    // A rendered page with text, tables and eight plots compresses far worse than a blank one
    // (a blank 1100 x 4000 PNG is a few kB).
    let size = std::fs::metadata(&shot).unwrap().len();
    assert!(size > 200_000, "the screenshot is {size} bytes: blank?");
}

#[test]
fn a_study_runs_on_when_its_executable_is_replaced_under_it() {
    // A long study outlives a `cargo build` or `cargo install` of brash: every run of it (and
    // every node of a run) is started from the image the study itself was started from, not
    // from whatever file now has its path. The study runs from a copy; once its first run has
    // started, the copy is replaced by a script that fails — the second run must not be it.
    let a = scratch();
    let exe = a.path().join("brash");
    std::fs::copy(brash(), &exe).unwrap();
    let file = study_file(a.path(), "[4, 5]");
    let study = Command::new(&exe)
        .args([
            "study",
            file.to_str().unwrap(),
            "--jobs",
            "1",
            "--no-report",
        ])
        .current_dir(a.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let first_log = a.path().join("out/sc04.log");
    let start = Instant::now();
    while !first_log.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the first run never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::fs::remove_file(&exe).unwrap();
    std::fs::write(
        &exe,
        "#!/bin/sh\necho 'the replaced executable ran' >&2\nexit 7\n",
    )
    .unwrap();
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&exe, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let out = study.wait_with_output().unwrap();
    let err = assert_ok(&out);
    assert!(!err.contains("replaced executable"), "{err}");
    let runs = study_json(a.path())["runs"].as_array().unwrap().clone();
    assert_eq!(runs.len(), 2, "{err}");
    for r in &runs {
        assert_eq!(r["reused"], false);
        assert!(!r["damage"].as_array().unwrap().is_empty(), "{r}");
    }
}

#[test]
fn bad_study_files_are_refused_before_anything_runs() {
    let dir = scratch();
    let base = repo().join("launch/study-small.toml");
    let cases = [
        (
            "name = \"t\"\nbase = \"BASE\"\nsub_condition = [4]",
            "unknown field `sub_condition`",
        ),
        (
            "name = \"t\"\nbase = \"BASE\"\nsub_conditions = [13]",
            "13 is not in Table 1 (allowed 1 ..= 12)",
        ),
        (
            "name = \"t\"\nbase = \"BASE\"\nsub_conditions = [4, 4]",
            "4 is given twice",
        ),
        (
            "name = \"t\"\nbase = \"BASE\"\nsub_conditions = []",
            "is empty",
        ),
        ("name = \"t t\"\nbase = \"BASE\"", "study.name"),
        (
            "name = \"t\"\nbase = \"nowhere.toml\"",
            "cannot read the base scene",
        ),
        (
            "name = \"t\"\nbase = \"BASE\"\nduration_s = -1.0",
            "study.duration_s = -1 must be > 0 s",
        ),
        (
            "name = \"t\"\nbase = \"BASE\"\n[fatigue]\nsub_condition = 3",
            "the study sets each run's sub-condition",
        ),
        (
            "name = \"t\"\nbase = \"BASE\"\n[fatigue]\ncurve = \"no-such-curve\"",
            "curve",
        ),
        (
            "name = \"t\"\nbase = \"BASE\"\n[rule]\nload_shape = 0.0\nload_scale_kn = 1.0\nimpacts_per_nmile = 1.0\nhot_spots = [{ id = 1, frame_span_m = 1.0, section_modulus_cm3 = 1.0 }]",
            "rule.load_shape = 0 must be > 0",
        ),
    ];
    for (k, (body, expect)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("s{k}.toml"));
        std::fs::write(
            &path,
            format!(
                "[study]\ndir = \"out{k}\"\n{}\n",
                body.replace("BASE", base.to_str().unwrap())
            ),
        )
        .unwrap();
        let out = run_brash(dir.path(), &["study", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "case {k}: {err}");
        assert!(
            err.contains(expect),
            "case {k}: expected {expect:?} in: {err}"
        );
        assert!(
            !dir.path().join(format!("out{k}")).exists(),
            "case {k}: something was written"
        );
    }
    // A base scene whose fatigue node states its own speed could contradict Table 1: refused.
    let text = std::fs::read_to_string(&base)
        .unwrap()
        .replace("sub_condition = 5,", "sub_condition = 5, speed_kn = 6.0,");
    let own = dir.path().join("own-speed.toml");
    std::fs::write(&own, text.replace("../recordings/out/", "")).unwrap();
    let path = dir.path().join("s-own.toml");
    std::fs::write(
        &path,
        format!("[study]\nname = \"t\"\nbase = \"{}\"\n", own.display()),
    )
    .unwrap();
    let out = run_brash(dir.path(), &["study", path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("nodes.fatigue.params.speed_kn is set"),
        "{err}"
    );
}

#[test]
fn a_study_runs_through_slurm_end_to_end() {
    // A one-machine Slurm (Debian's slurm-wlm and munge) started by the repo's script.
    let installed = Command::new("slurmctld")
        .arg("-V")
        .output()
        .is_ok_and(|o| o.status.success());
    if !installed {
        eprintln!(
            "skipped: Slurm is not installed here (apt-get install slurm-wlm munge; .ci/run does)"
        );
        return;
    }
    let setup = Command::new(repo().join("scripts/slurm-single-node.sh"))
        .output()
        .unwrap();
    if !setup.status.success() {
        let why = String::from_utf8_lossy(&setup.stderr);
        if why.contains("run as root") {
            eprintln!("skipped: starting Slurm needs root: {why}");
            return;
        }
        panic!("scripts/slurm-single-node.sh failed: {why}");
    }
    let dir = scratch();
    let file = study_file(dir.path(), "[4]");
    let run = run_brash(
        dir.path(),
        &[
            "study",
            file.to_str().unwrap(),
            "--slurm",
            "--slurm-cpus",
            "1",
        ],
    );
    let err = assert_ok(&run);
    assert!(err.contains("submitted to Slurm as array job"), "{err}");
    assert!(dir.path().join("out/slurm/array.sh").is_file());
    // The dependent job assembles the total once the array's task has succeeded.
    let json = dir.path().join("out/study.json");
    let started = Instant::now();
    while !json.exists() {
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "no study.json after 300 s; status: {}",
            String::from_utf8_lossy(
                &run_brash(dir.path(), &["study", file.to_str().unwrap(), "--status"]).stdout
            )
        );
        std::thread::sleep(Duration::from_millis(500));
    }
    // study.json is written by a rename: whole once it is there.
    let j = study_json(dir.path());
    let r = &j["runs"][0];
    assert_eq!(r["sub_condition"], 4);
    assert_eq!(r["reused"], true, "the assembling job ran nothing itself");
    assert!(
        r["wall_s"].as_f64().unwrap() > 0.0,
        "the task's wall time: {r}"
    );
    for (t, d) in j["totals"]
        .as_array()
        .unwrap()
        .iter()
        .zip(r["damage"].as_array().unwrap())
    {
        assert_eq!(t["total_damage"], d["life_damage"]);
    }
    let status = run_brash(dir.path(), &["study", file.to_str().unwrap(), "--status"]);
    let text = String::from_utf8_lossy(&status.stdout);
    assert!(text.contains("sc04") && text.contains("done ("), "{text}");
    assert!(text.contains("total (job "), "{text}");
}
