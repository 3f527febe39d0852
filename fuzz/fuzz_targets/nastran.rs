//! The Nastran bulk-data reader behind a user's ship model (`structure = { nastran = … }`): any
//! bytes are read into a structure or refused with a message naming the line — no panic, no
//! hang, no unbounded allocation.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        match brash_fem::nastran::read("fuzz.bdf", text) {
            Ok((s, _)) => assert!(s.shells.len() + s.beams.len() <= data.len()),
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
});
