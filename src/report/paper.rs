//! The paper's printed results the report sets brash's beside (Zhang et al. 2024, Table 2 and
//! §6.3–6.4), and the trends it states, as checks with their numbers. Nothing here is used to
//! tune a result: these are what brash is compared with.

/// Table 2 of the paper: ice-induced fatigue damage d_i of hot spots 1–4 (columns) in Table 1's
/// sub-conditions 1–12 (rows), with the paper's low-temperature S–N curve (its parameters are
/// not published).
pub const TABLE2: [[f64; 4]; 12] = [
    [3.10e-4, 5.12e-4, 1.63e-3, 3.77e-3],
    [5.30e-4, 9.11e-4, 2.99e-3, 7.30e-3],
    [6.40e-4, 1.15e-3, 3.91e-3, 9.20e-3],
    [5.70e-4, 9.92e-4, 3.33e-3, 8.52e-3],
    [7.20e-4, 1.33e-3, 4.59e-3, 1.15e-2],
    [9.70e-4, 1.93e-3, 6.61e-3, 1.70e-2],
    [9.52e-4, 1.89e-3, 6.57e-3, 1.77e-2],
    [1.25e-3, 2.65e-3, 9.03e-3, 2.48e-2],
    [1.49e-3, 3.47e-3, 1.12e-2, 3.05e-2],
    [1.52e-3, 3.65e-3, 1.23e-2, 3.25e-2],
    [1.91e-3, 4.78e-3, 1.63e-2, 4.29e-2],
    [2.57e-3, 6.80e-3, 2.31e-2, 6.24e-2],
];

/// Table 2's printed totals (Eq. 23) of hot spots 1–4.
pub const TABLE2_TOTALS: [f64; 4] = [1.34e-2, 3.01e-2, 1.02e-1, 2.68e-1];

/// The paper's rule-style (LR FAD-ICE) damage over its DEM–FEM damage, "about 1.85" (§6.4).
pub const RULE_OVER_DIRECT: f64 = 1.85;

/// The paper's average error rates of HS2, HS3, HS4 against HS1 (§6.3): 124, 656 and 1896 % —
/// those of the totals, (D_i − D_1)/D_1 with D of Eq. 23 (the test below shows it).
pub const ERROR_RATE_PERCENT: [f64; 3] = [124.0, 656.0, 1896.0];

/// The paper's damage of hot spot `id` (1–4) in sub-condition `n` (1–12).
pub fn table2(n: u32, id: u32) -> Option<f64> {
    let row = TABLE2.get((n as usize).checked_sub(1)?)?;
    row.get((id as usize).checked_sub(1)?).copied()
}

/// A trend the paper states, checked on brash's numbers.
#[derive(Debug, Clone)]
pub struct TrendCheck {
    /// What the paper states.
    pub statement: String,
    /// Pairs (or sub-conditions) that follow it.
    pub holds: usize,
    /// Pairs (or sub-conditions) compared.
    pub of: usize,
    /// Why the check cannot be decided (a run outside the models' validity), if so.
    pub not_established: Option<String>,
    /// The numbers behind it, in words.
    pub detail: String,
}

impl TrendCheck {
    /// Holds for every pair compared (and at least one was).
    pub fn holds_fully(&self) -> bool {
        self.of > 0 && self.holds == self.of
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table2_rows_sum_to_the_printed_totals() {
        // Eq. 23 on the printed table: each column's sum is its printed total to the printed
        // three digits (tolerance: half a unit of the last printed digit, 0.5 % of 1.34e-2).
        for (k, total) in TABLE2_TOTALS.iter().enumerate() {
            let sum: f64 = TABLE2.iter().map(|r| r[k]).sum();
            assert!(
                (sum - total).abs() / total < 0.005,
                "HS{}: {sum} vs {total}",
                k + 1
            );
        }
        assert_eq!(table2(12, 4), Some(6.24e-2));
        assert_eq!(table2(0, 1), None);
        assert_eq!(table2(1, 5), None);
    }

    #[test]
    fn the_printed_error_rates_are_those_of_the_totals() {
        // §6.3's "average" rates are (D_i − D_1)/D_1 of the Table 2 sums (124, 656, 1896 %
        // to 0.2 %), not the mean of the twelve sub-conditions' rates (106, 594, 1698 %).
        for (k, printed) in ERROR_RATE_PERCENT.iter().enumerate() {
            let total = |c: usize| TABLE2.iter().map(|r| r[c]).sum::<f64>();
            let of_totals = 100.0 * (total(k + 1) - total(0)) / total(0);
            assert!(
                (of_totals - printed).abs() / printed < 0.002,
                "HS{}: {of_totals:.1} % vs printed {printed} %",
                k + 2
            );
            let mean: f64 = TABLE2
                .iter()
                .map(|r| 100.0 * (r[k + 1] - r[0]) / r[0])
                .sum::<f64>()
                / 12.0;
            assert!(
                (mean - printed).abs() / printed > 0.05,
                "HS{}: {mean}",
                k + 2
            );
        }
    }
}
