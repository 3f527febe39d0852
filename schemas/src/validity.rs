//! Validity flags: the bits a stage sets on a sample whose value lies outside the validity of
//! its model. Each stage passes its inputs' flags on, OR-ed with its own, so the damage of a hot
//! spot carries every reason its stress history cannot be trusted (`HotSpotStress::flags`,
//! `PanelIceLoad::flags`, `DamageSummary::flags`).

/// A hot-spot stress above the material's yield stress: the linear elastic structure is
/// outside its validity (set by the FEM stage).
pub const ABOVE_YIELD: u32 = 1 << 0;
/// A DEM contact overlap beyond the stated fraction of a radius: Hertz contact (small overlaps)
/// is outside its validity (set by the DEM stage on the loads of that interval).
pub const OVERLAP: u32 = 1 << 1;
/// The bow load above the stated bound of a jam: ice pressed against a hull that keeps its speed
/// whatever the resistance, which no ice strength limits in this model (set by the coupler).
pub const JAM: u32 = 1 << 2;
/// A reduced structural model whose error against direct integration over its validation window
/// exceeds its budget (set by the FEM stage).
pub const REDUCED_MODEL: u32 = 1 << 3;

/// A rigid level-ice edge loaded beyond what its bonds would carry: the bonded edge would
/// have broken there, which a rigid edge cannot (set by the DEM stage on the loads from then on).
pub const RIGID_EDGE: u32 = 1 << 4;

/// The flags and their names, in bit order.
pub const NAMES: [(u32, &str); 5] = [
    (ABOVE_YIELD, "above yield"),
    (OVERLAP, "DEM overlap"),
    (JAM, "ice jam"),
    (REDUCED_MODEL, "reduced model error"),
    (RIGID_EDGE, "rigid ice edge overloaded"),
];

/// The names of the flags set in `flags`, joined by ", " ("" for none).
pub fn describe(flags: u32) -> String {
    NAMES
        .iter()
        .filter(|(bit, _)| flags & bit != 0)
        .map(|(_, name)| *name)
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_flag_has_one_bit_and_a_name() {
        let mut all = 0;
        for (bit, name) in NAMES {
            assert_eq!(bit.count_ones(), 1, "{name}");
            assert_eq!(all & bit, 0, "{name} repeats a bit");
            all |= bit;
        }
        assert_eq!(describe(0), "");
        assert_eq!(describe(ABOVE_YIELD | JAM), "above yield, ice jam");
    }
}
