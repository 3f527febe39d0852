//! The recording reader behind `inspect`, `replay`, `fatigue total` and `study`, and the
//! salvage of `brash recover`: any bytes are read or refused with a message — no panic, no
//! abort, no allocation a damaged length asks for.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let name = std::path::Path::new("fuzz.mcap");
    match brash_recording::Recording::from_bytes(name, data.to_vec()) {
        Ok(rec) => {
            // Once open, every message reads and the plan is read or refused.
            let n = rec.messages().count();
            assert!(n as u64 <= data.len() as u64);
            let _ = rec.plan();
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
    let salvage = brash_recording::recover::walk(data, |_| {});
    assert!(salvage.messages <= data.len() as u64);
});
