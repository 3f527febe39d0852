//! The study file's parser (`brash study`: TOML → its sections, Table 1's numbers, the rule
//! inputs checked): any bytes are either parsed or refused with a message naming the file —
//! no panic, no hang, no unbounded allocation. (The runs it resolves go through the launch
//! file's parser, the `launch_file` target.)
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        match brash_launch::study::parse_study_text("fuzz.study.toml", text) {
            Ok(file) => {
                let numbers = file.sub_condition_numbers();
                assert!(!numbers.is_empty() && numbers.iter().all(|n| (1..=12).contains(n)));
            }
            Err(e) => assert!(e.starts_with("fuzz.study.toml: ")),
        }
    }
});
