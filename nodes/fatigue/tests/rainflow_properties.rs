//! Properties of rainflow counting over random series.

use brash_fatigue::rainflow::{CountSettings, Method, RainflowCounter, Residue, count};
use proptest::prelude::*;

fn settings(method: Method, residue: Residue) -> CountSettings {
    CountSettings {
        method,
        residue,
        gate: 0.0,
    }
}

fn series() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-1000i32..1000, 2..300)
        .prop_map(|v| v.into_iter().map(|x| x as f64 * 0.37).collect())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn the_largest_counted_range_is_max_minus_min(s in series()) {
        let span = s.iter().cloned().fold(f64::MIN, f64::max) - s.iter().cloned().fold(f64::MAX, f64::min);
        for st in [settings(Method::ThreePoint, Residue::Half), settings(Method::FourPoint, Residue::Half), settings(Method::FourPoint, Residue::Repeat)] {
            let max = count(&s, st).unwrap().iter().map(|c| c.range).fold(0.0, f64::max);
            prop_assert_eq!(max, span, "{:?}", st);
        }
    }

    #[test]
    fn streaming_in_any_chunks_gives_the_batch_cycles(s in series(), cuts in prop::collection::vec(1usize..40, 1..20)) {
        for st in [settings(Method::ThreePoint, Residue::Half), settings(Method::FourPoint, Residue::Repeat), settings(Method::FourPoint, Residue::Discard)] {
            let batch = count(&s, st).unwrap();
            // Feed chunk by chunk (as messages arrive), the counter living across chunks.
            let mut counter = RainflowCounter::new(st).unwrap();
            let mut streamed = Vec::new();
            let (mut i, mut k) = (0usize, 0usize);
            while i < s.len() {
                let end = (i + cuts[k % cuts.len()]).min(s.len());
                for (j, &x) in s[i..end].iter().enumerate() {
                    counter.push(x, (i + j) as u64, &mut |c| streamed.push(c));
                }
                i = end;
                k += 1;
            }
            counter.finish(&mut |c| streamed.push(c));
            prop_assert_eq!(&batch, &streamed);
        }
    }

    #[test]
    fn three_point_and_four_point_with_half_residue_give_the_same_damage_sum(s in series(), m in 2.0f64..6.0) {
        let sum = |st| count(&s, st).unwrap().iter().map(|c| c.count * c.range.powf(m)).sum::<f64>();
        let a = sum(settings(Method::ThreePoint, Residue::Half));
        let b = sum(settings(Method::FourPoint, Residue::Half));
        prop_assert!((a - b).abs() <= 1e-9 * a.abs().max(1.0), "{} vs {}", a, b);
    }

    #[test]
    fn closing_the_residue_counts_every_cycle_fully_and_never_less_damage_than_discarding(s in series()) {
        let full = count(&s, settings(Method::FourPoint, Residue::Repeat)).unwrap();
        prop_assert!(full.iter().all(|c| c.count == 1.0));
        let d = |cycles: &[brash_fatigue::rainflow::Cycle]| cycles.iter().map(|c| c.count * c.range.powi(3)).sum::<f64>();
        let discarded = count(&s, settings(Method::FourPoint, Residue::Discard)).unwrap();
        prop_assert!(d(&full) >= d(&discarded));
    }
}

#[test]
fn memory_in_streaming_mode_is_the_residue_only() {
    // A long stationary series: the counter holds a handful of turning points, not the series.
    let mut counter = RainflowCounter::new(CountSettings::default()).unwrap();
    let mut rng = 0x1234_5678_u64;
    let mut max_held = 0;
    let mut cycles = 0u64;
    for i in 0..1_000_000u64 {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        let x = (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        counter.push(x, i, &mut |_| cycles += 1);
        max_held = max_held.max(counter.residue_len());
    }
    assert!(cycles > 100_000);
    assert!(max_held < 64, "held {max_held} turning points");
}
