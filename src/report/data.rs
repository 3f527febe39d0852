//! What the report reads from each run of a study: the bow ice load, the hot-spot stresses and
//! the FEM node's report, from the run's recording and the files beside it.

use std::collections::BTreeMap;
use std::path::Path;

use brash_recording::Recording;
use brash_schemas::messages::{HotSpotStress, IceLoad};

use crate::error::CliError;

/// One run's series and figures of merit.
#[derive(Debug, Clone, Default)]
pub struct RunData {
    /// (time s, bow force x, y, z N, resultant N), every sample.
    pub ice_load: Vec<(f64, [f64; 3], f64)>,
    /// Hot spot → (time s, stress Pa), every sample.
    pub stress: BTreeMap<u32, Vec<(f64, f64)>>,
    /// Mean of the bow resultant over the run, N.
    pub mean_bow_load_n: f64,
    /// Peaks of the bow resultant (one per excursion above its mean), N.
    pub load_amplitudes_n: Vec<f64>,
    /// The FEM node's report (NAME.fem.json), when there is one.
    pub fem_report: Option<serde_json::Value>,
    /// The run's plan, as recorded.
    pub plan: Option<brash_launch::Plan>,
    /// The brash revision that made the recording.
    pub git_revision: String,
}

/// One peak per excursion of `x` above its mean (the ice load amplitudes of Fig. 7): the
/// largest value between an up-crossing of the mean and the next down-crossing.
pub fn amplitudes_above_mean(x: &[f64]) -> Vec<f64> {
    if x.is_empty() {
        return Vec::new();
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let mut peaks = Vec::new();
    let mut current: Option<f64> = None;
    for &v in x {
        if v > mean {
            current = Some(current.map_or(v, |c: f64| c.max(v)));
        } else if let Some(c) = current.take() {
            peaks.push(c);
        }
    }
    // An excursion still open at the end is not a complete one: left out.
    peaks
}

/// Reads a run's recording (and `NAME.fem.json` beside it).
pub fn read(path: &Path) -> Result<RunData, CliError> {
    let rec = Recording::open(path)?;
    let shown = path.display();
    let bad = |e: brash_schemas::envelope::EnvelopeError| CliError::Input(format!("{shown}: {e}"));
    let ice = rec
        .channel("ice_load")
        .filter(|c| c.is_complete())
        .map(|c| c.id);
    let hs = rec
        .channel("hot_spot_stress")
        .filter(|c| c.is_complete())
        .map(|c| c.id);
    let mut out = RunData::default();
    for m in rec.messages() {
        if Some(m.channel_id) == ice {
            let e = brash_schemas::envelope::decode::<IceLoad>(&m.data).map_err(bad)?;
            if !e.header.end_of_stream {
                for l in e.items {
                    out.ice_load
                        .push((e.header.sim_time_s, l.bow_force_n, l.bow_resultant_n));
                }
            }
        } else if Some(m.channel_id) == hs {
            let e = brash_schemas::envelope::decode::<HotSpotStress>(&m.data).map_err(bad)?;
            if !e.header.end_of_stream {
                for s in e.items {
                    out.stress
                        .entry(s.hot_spot_id)
                        .or_default()
                        .push((e.header.sim_time_s, s.stress_pa));
                }
            }
        }
    }
    let resultant: Vec<f64> = out.ice_load.iter().map(|s| s.2).collect();
    if !resultant.is_empty() {
        out.mean_bow_load_n = resultant.iter().sum::<f64>() / resultant.len() as f64;
    }
    out.load_amplitudes_n = amplitudes_above_mean(&resultant);
    out.fem_report = std::fs::read_to_string(path.with_extension("fem.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    out.plan = rec.plan().ok();
    out.git_revision = rec
        .metadata()
        .values()
        .find_map(|m| m.get("git_revision").cloned())
        .unwrap_or_default();
    Ok(out)
}

/// At most `n` points of a series, evenly strided (for plotting; every point is kept when
/// there are fewer).
pub fn thin<T: Copy>(series: &[T], n: usize) -> Vec<T> {
    if series.len() <= n || n == 0 {
        return series.to_vec();
    }
    let stride = series.len().div_ceil(n);
    series.iter().step_by(stride).copied().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_amplitude_per_excursion_above_the_mean() {
        // Mean 1.0: excursions [3, 2] and [4]; the last open excursion [5] is left out.
        let x = [0.0, 3.0, 2.0, 0.0, 4.0, -3.0, 0.0, 0.0, 5.0];
        let mean: f64 = x.iter().sum::<f64>() / x.len() as f64;
        assert!((mean - 1.222).abs() < 1e-3);
        assert_eq!(amplitudes_above_mean(&x), vec![3.0, 4.0]);
    }

    #[test]
    fn thinning_keeps_the_first_point_and_at_most_n() {
        let x: Vec<usize> = (0..1001).collect();
        let t = thin(&x, 100);
        assert!(t.len() <= 100 && t.len() >= 90, "{}", t.len());
        assert_eq!(t[0], 0);
        assert_eq!(thin(&x[..10], 100).len(), 10);
    }
}
