//! The CSV reader behind `import` and `fatigue count|damage|fit`: any bytes, with the delimiter
//! detected or given and with or without a time column, are read or refused with a message —
//! no panic, no hang; what is read is finite, as long as its time, and its time increases.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (options, bytes) = match data.split_first() {
        Some((&b, rest)) => (
            brash_series::CsvOptions {
                time_column: (b & 1 == 1).then_some("time"),
                delimiter: [None, Some(b','), Some(b';'), Some(b'\t')][(b as usize >> 1) & 3],
            },
            rest,
        ),
        None => (brash_series::CsvOptions::default(), data),
    };
    match brash_series::parse_csv("fuzz.csv", bytes, &options) {
        Ok(s) => {
            assert!(!s.time.is_empty());
            assert!(s.time.windows(2).all(|w| w[0] < w[1]));
            for c in &s.columns {
                assert_eq!(c.len(), s.time.len());
                assert!(c.iter().all(|v| v.is_finite()));
            }
            assert_eq!(s.units.len(), s.names.len());
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});
