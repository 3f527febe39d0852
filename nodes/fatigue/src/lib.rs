//! # brash-fatigue — the last stage of the pipeline (paper §6, Eq. 20–24)
//!
//! Hot-spot stress time histories in, fatigue damage per hot spot out:
//!
//! 1. [`turning_points`] — reversals of the series (plateaus once, optional hysteresis gate);
//! 2. [`rainflow`] — streaming rainflow counting: ASTM three-point, four-point, and the residue
//!    counted as half cycles, discarded, or closed fully (the paper's "improved" counting);
//! 3. [`mean_stress`] — Goodman (Eq. 24), Gerber, Soderberg, with a stated rule for compressive
//!    means;
//! 4. [`sn_curve`] — DNV-RP-C203 curves (air, seawater with cathodic protection, free corrosion),
//!    IIW FAT classes, user curves;
//! 5. [`damage`] — Palmgren–Miner (Eq. 20–21), life scaling S/L (Eq. 22), sum over
//!    sub-conditions (Eq. 23), the paper's Table 1 study plan and the D < 0.5 criterion;
//! 6. [`matrix`] — range–mean and from–to rainflow matrices, range histograms, on fixed bins;
//! 7. [`weibull`] — closed-form damage for Weibull ranges; Weibull and log-normal fits;
//! 8. [`simplified`] — a rule-style simplified assessment (assumptions stated there);
//! 9. [`assessment`] — a hot spot's whole assessment, fed sample by sample: what the node runs and
//!    what `brash fatigue` runs, one implementation;
//! 10. [`params`], [`stage`], [`node`] — the node's parameters, its transport-free stage (every
//!     hot spot's damage, flags and 95 % interval from equal sub-windows) and the short loop that
//!     feeds it from its port.
//!
//! Units: stresses in Pa everywhere; S–N curves take MPa internally, as they are published.

#![warn(missing_docs)]

pub mod assessment;
pub mod damage;
mod error;
pub mod matrix;
pub mod mean_stress;
#[cfg(feature = "node")]
pub mod node;
pub mod params;
pub mod rainflow;
pub mod simplified;
pub mod sn_curve;
pub mod stage;
pub mod turning_points;
pub mod weibull;

pub use error::FatigueError;
