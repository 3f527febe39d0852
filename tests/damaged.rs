//! Damaged recordings (issue 18): bit-flipped and cut-short MCAP files are refused with a
//! message, never a panic or an abort (every length read from the file is bounded before
//! anything is allocated), by the reader behind `inspect`, `replay`, `fatigue total` and
//! `study`; `brash recover` salvages every intact message, and the test counts what came back.

mod common;

use std::path::Path;

use brash_recording::Recording;
use brash_recording::recover::{recover, walk};
use common::*;

/// The repo's reference recording: 15 000 messages of four hot spots' stresses, several chunks.
fn reference() -> Vec<u8> {
    std::fs::read(repo().join("recordings/reference/synthetic-hs-stress.mcap")).unwrap()
}

/// A small deterministic generator (SplitMix64) for the damage positions.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

fn messages_in(bytes: &[u8]) -> u64 {
    let s = walk(bytes, |_| {});
    assert!(s.damaged_chunks.is_empty() && s.stopped.is_none(), "{s:?}");
    s.messages
}

/// What a reader reports of a recording's channels: topic, schema, count, time range.
fn channels_of(rec: &Recording) -> Vec<String> {
    rec.channels()
        .iter()
        .map(|c| {
            format!(
                "{} {} {} {:?} {:?}",
                c.topic, c.schema_name, c.message_count, c.time_range_ns, c.metadata
            )
        })
        .collect()
}

#[test]
fn bit_flips_are_refused_or_harmless_never_an_abort_and_recover_keeps_the_intact_chunks() {
    let good = reference();
    let total = messages_in(&good);
    assert_eq!(total, 15_000, "its 15 000 samples");
    let dir = scratch();
    let path = dir.path().join("flipped.mcap");
    let out = dir.path().join("recovered.mcap");
    let mut rng = Rng(18);
    let (mut refused, mut readable) = (0, 0);
    let original = dir.path().join("good.mcap");
    std::fs::write(&original, &good).unwrap();
    let good_rec = Recording::open(&original).unwrap();
    let good_channels = channels_of(&good_rec);
    let good_messages: Vec<Vec<u8>> = good_rec.messages().map(|m| m.data.into_owned()).collect();
    for _ in 0..300 {
        let mut bytes = good.clone();
        let at = (rng.next() % bytes.len() as u64) as usize;
        bytes[at] ^= 1 << (rng.next() % 8);
        std::fs::write(&path, &bytes).unwrap();
        // Refused with a message, or read whole (a flip in padding or an index): never a
        // panic, never an allocation of what a damaged length says.
        match Recording::open(&path) {
            Err(e) => {
                refused += 1;
                assert!(!e.to_string().is_empty());
            }
            Ok(rec) => {
                // Read whole only where nothing it reports changed: the same channels and
                // counts, every message's bytes the same.
                readable += 1;
                assert_eq!(channels_of(&rec), good_channels, "flip at {at}");
                assert!(
                    rec.metadata() == good_rec.metadata(),
                    "flip at {at}: the metadata changed"
                );
                assert!(
                    rec.messages()
                        .map(|m| m.data.into_owned())
                        .eq(good_messages.iter().cloned()),
                    "flip at {at}: a message changed and was read as good"
                );
            }
        }
        // What recover salvages: every message of the chunks that are intact, which is all but
        // the damaged one's at most.
        let r = recover(&path, &out).unwrap();
        let s = &r.salvage;
        assert!(
            s.damaged_chunks.len() <= 1,
            "one flip damages one chunk at most: {s:?}"
        );
        if s.stopped.is_none() && s.damaged_chunks.is_empty() {
            assert_eq!(r.messages_written, total, "flip at {at}: {s:?}");
        }
        // The salvaged file is itself a complete, readable recording of what was kept.
        let back = Recording::open(&out).unwrap();
        assert_eq!(back.messages().count() as u64, r.messages_written);
    }
    eprintln!("300 single-bit flips: {refused} refused with a message, {readable} harmless");
    // The chunks' CRCs and the data section's cover all but the summary (offsets, statistics).
    assert!(
        refused > 250,
        "flips are caught by the CRCs: {refused} of 300"
    );
}

#[test]
fn a_cut_file_is_refused_and_recover_salvages_every_chunk_before_the_cut() {
    let good = reference();
    let total = messages_in(&good);
    let dir = scratch();
    let path = dir.path().join("cut.mcap");
    let out = dir.path().join("recovered.mcap");
    let mut last = 0;
    let mut cuts: Vec<usize> = (1..60).map(|k| k * good.len() / 60).collect();
    cuts.extend([9, good.len() - 100, good.len() - 1]);
    cuts.sort_unstable();
    for cut in cuts {
        std::fs::write(&path, &good[..cut]).unwrap();
        let e = Recording::open(&path)
            .err()
            .unwrap_or_else(|| panic!("cut at {cut} read whole"));
        assert!(!e.to_string().is_empty());
        let r = recover(&path, &out).unwrap();
        // Never fewer messages for a longer piece of the same file, and never more than it had.
        assert!(
            r.messages_written >= last,
            "cut {cut}: {} < {last}",
            r.messages_written
        );
        assert!(r.messages_written <= total);
        last = r.messages_written;
        assert_eq!(
            Recording::open(&out).unwrap().messages().count() as u64,
            r.messages_written
        );
    }
    // Cut 100 bytes short (in the summary): every message is still there.
    std::fs::write(&path, &good[..good.len() - 100]).unwrap();
    assert_eq!(recover(&path, &out).unwrap().messages_written, total);
}

#[test]
fn the_commands_refuse_a_damaged_recording_with_exit_2_and_recover_writes_a_readable_one() {
    let good = reference();
    let dir = scratch();
    // A flip inside the first chunk's compressed bytes (its CRC catches it).
    let mut bytes = good.clone();
    let at = good.len() / 4;
    bytes[at] ^= 0x10;
    let damaged = dir.path().join("damaged.mcap");
    std::fs::write(&damaged, &bytes).unwrap();
    let d = damaged.to_str().unwrap();
    for args in [
        vec!["inspect", d],
        vec!["fatigue", "total", d],
        vec!["replay", d, "--into", "fatigue"],
    ] {
        let out = run_brash(dir.path(), &args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("damaged") && err.contains("brash recover"),
            "{args:?}: {err}"
        );
    }
    let fixed = dir.path().join("fixed.mcap");
    let out = run_brash(
        dir.path(),
        &["recover", d, fixed.to_str().unwrap(), "--json"],
    );
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["damaged_chunks"].as_array().unwrap().len(), 1, "{v}");
    let kept = v["messages_written"].as_u64().unwrap();
    assert!(kept > 10_000 && kept < 15_000, "{v}");
    // The salvaged recording works with the commands, its run metadata kept.
    assert_ok(&run_brash(
        dir.path(),
        &["inspect", fixed.to_str().unwrap()],
    ));
    assert!(Recording::open(&fixed).unwrap().plan().is_ok());
    // An existing output is not replaced without --force; the input is never the output.
    let again = run_brash(dir.path(), &["recover", d, fixed.to_str().unwrap()]);
    assert_eq!(again.status.code(), Some(2));
    let same = run_brash(dir.path(), &["recover", d, d, "--force"]);
    assert_eq!(same.status.code(), Some(2));
    assert!(Path::new(d).is_file());
}

#[test]
fn fuzz_recording_oom_chunk_compression_length() {
    // The `recording` fuzz target's find (fuzz/regressions/): a chunk header whose compression
    // string declares 2 928 048 611 bytes made mcap's parser reserve them (out of memory).
    // Now the record's layout is checked first: refused, nothing allocated.
    let path = repo().join("fuzz/regressions/recording-oom-chunk-compression-length.mcap");
    let bytes = std::fs::read(&path).unwrap();
    let e = Recording::from_bytes(&path, bytes.clone())
        .err()
        .expect("refused");
    assert!(e.to_string().contains("declares"), "{e}");
    let s = walk(&bytes, |_| {});
    assert!(s.stopped.is_some() || !s.damaged_chunks.is_empty(), "{s:?}");
}

#[test]
fn every_fuzz_seed_reads_and_every_regression_is_refused_natively() {
    // The fuzz targets' inputs run through the same code in CI (the fuzzing itself needs the
    // nightly toolchain and takes minutes: BENCHMARKS.md, "Fuzzing"). The seeds are valid files:
    // they must read; the regressions are the fuzzer's finds: they must be refused.
    for e in std::fs::read_dir(repo().join("fuzz/seeds/recording"))
        .unwrap()
        .flatten()
    {
        let bytes = std::fs::read(e.path()).unwrap();
        let rec = Recording::from_bytes(&e.path(), bytes.clone()).unwrap();
        assert_eq!(
            rec.messages().count() as u64,
            messages_in(&bytes),
            "{:?}",
            e.path()
        );
    }
    for e in std::fs::read_dir(repo().join("fuzz/regressions"))
        .unwrap()
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "mcap"))
    {
        let bytes = std::fs::read(e.path()).unwrap();
        assert!(
            Recording::from_bytes(&e.path(), bytes).is_err(),
            "{:?}",
            e.path()
        );
    }
    for e in std::fs::read_dir(repo().join("fuzz/seeds/launch_file"))
        .unwrap()
        .flatten()
    {
        let text = std::fs::read_to_string(e.path()).unwrap();
        let resolved = brash_launch::resolve_text(&e.path(), &text);
        // Study files are seeds too (their text is TOML the parser must survive); they are not
        // launch files and are refused with a message.
        if e.path().to_string_lossy().ends_with(".study.toml") {
            assert!(!resolved.unwrap_err().to_string().is_empty());
        } else {
            resolved.unwrap_or_else(|err| panic!("{:?}: {err}", e.path()));
        }
    }
    for e in std::fs::read_dir(repo().join("fuzz/seeds/study_file"))
        .unwrap()
        .flatten()
    {
        let text = std::fs::read_to_string(e.path()).unwrap();
        let f = brash_launch::study::parse_study_text(&e.path().to_string_lossy(), &text)
            .unwrap_or_else(|err| panic!("{:?}: {err}", e.path()));
        assert!(!f.sub_condition_numbers().is_empty());
    }
    for e in std::fs::read_dir(repo().join("fuzz/seeds/csv_series"))
        .unwrap()
        .flatten()
    {
        let s = brash_series::read_csv(&e.path(), &brash_series::CsvOptions::default())
            .unwrap_or_else(|err| panic!("{:?}: {err}", e.path()));
        assert!(!s.time.is_empty());
    }
    for e in std::fs::read_dir(repo().join("fuzz/seeds/nastran"))
        .unwrap()
        .flatten()
    {
        let text = std::fs::read_to_string(e.path()).unwrap();
        let (s, _) = brash_fem::nastran::read(&e.path().to_string_lossy(), &text)
            .unwrap_or_else(|err| panic!("{:?}: {err}", e.path()));
        assert!(!s.shells.is_empty());
    }
    for e in std::fs::read_dir(repo().join("fuzz/seeds/gmsh"))
        .unwrap()
        .flatten()
    {
        // The fuzz target's roles: "plate" a shell group, "clamped" fixed.
        let roles = brash_fem::gmsh::GroupRoles {
            sections: [(
                "plate".to_string(),
                brash_fem::gmsh::GroupSection {
                    thickness_m: 0.3,
                    young_pa: 7e7,
                    poisson: 0.3,
                    density_kg_m3: 0.0,
                },
            )]
            .into(),
            fixed: vec!["clamped".into()],
        };
        let text = std::fs::read_to_string(e.path()).unwrap();
        let s = brash_fem::gmsh::read(&e.path().to_string_lossy(), &text, &roles)
            .unwrap_or_else(|err| panic!("{:?}: {err}", e.path()));
        assert_eq!(s.shells.len(), 25);
    }
}

#[test]
fn fuzz_nastran_oom_spc1_thru_range() {
    // The `nastran` fuzz target's find (fuzz/regressions/): `SPC1 … 1 THRU 31234563123456` was
    // expanded id by id (250 TB asked for). A range now names the grids defined in it.
    let path = repo().join("fuzz/regressions/nastran-oom-spc1-thru-range.bdf");
    let text = String::from_utf8_lossy(&std::fs::read(&path).unwrap()).into_owned();
    let e = brash_fem::nastran::read("crash.bdf", &text).unwrap_err();
    assert!(e.to_string().contains("no GRID cards"), "{e}");
    // The same range in a valid deck fixes the grids it spans, and only those.
    let deck = std::fs::read_to_string(repo().join("fuzz/seeds/nastran/free-field.bdf"))
        .unwrap()
        .replace(
            "SPC1,1,123456,1,THRU,2",
            "SPC1,1,123456,2,THRU,31234563123456",
        );
    let (s, _) = brash_fem::nastran::read("range.bdf", &deck).unwrap();
    let fixed_nodes: std::collections::BTreeSet<usize> = s.fixed.iter().map(|f| f.0).collect();
    assert_eq!(fixed_nodes.len(), 3, "{:?}", s.fixed);
    assert_eq!(s.fixed.iter().filter(|f| f.0 == 0).count(), 0);
    let backwards = deck.replace("2,THRU,31234563123456", "3,THRU,2");
    let e = brash_fem::nastran::read("back.bdf", &backwards).unwrap_err();
    assert!(
        e.to_string().contains("range 3 THRU 2 runs backwards"),
        "{e}"
    );
}

#[test]
fn fuzz_gmsh_entity_physical_count_overflow() {
    // The `gmsh` fuzz target's find after 1.65 million runs (fuzz/regressions/): an entity line
    // whose count of physical tags was so large that adding it to its position overflowed, and
    // the bounds check with it (a panic slicing the line). Now refused, naming the line.
    let path = repo().join("fuzz/regressions/gmsh-entity-physical-count-overflow.msh");
    let text = String::from_utf8_lossy(&std::fs::read(&path).unwrap()).into_owned();
    let roles = brash_fem::gmsh::GroupRoles::default();
    let e = brash_fem::gmsh::read("crash.msh", &text, &roles).unwrap_err();
    assert!(!e.to_string().is_empty());
    // The same with a count of 1e300 on the plate seed's curve: refused naming the line.
    let seed = std::fs::read_to_string(repo().join("fuzz/seeds/gmsh/plate.msh")).unwrap();
    let bad = seed.replace("1 0 0 0 0 10 0 1 1 0", "1 0 0 0 0 10 0 1e300 1 0");
    let e = brash_fem::gmsh::read("big.msh", &bad, &roles)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("big.msh:11: an entity's physical tags run past its line"),
        "{e}"
    );
}
