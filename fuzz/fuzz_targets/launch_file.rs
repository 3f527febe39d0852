//! The launch file parser (TOML → plan): any bytes are either resolved or refused with a
//! message — no panic, no hang, no unbounded allocation.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        match brash_launch::resolve_text(std::path::Path::new("fuzz/launch.toml"), text) {
            Ok(plan) => assert!(!plan.nodes.is_empty()),
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
});
