//! Progress of a run on the terminal: simulated time, real-time factor, ETA.

use std::time::Duration;

use brash_launch::Plan;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// The progress bar of a run (drawn only when standard error is a terminal).
pub struct Progress {
    bar: ProgressBar,
    duration_s: f64,
}

impl Progress {
    /// A bar for `plan`'s simulated duration.
    pub fn new(plan: &Plan, enabled: bool) -> Progress {
        let bar = ProgressBar::with_draw_target(
            Some(1000),
            if enabled {
                ProgressDrawTarget::stderr()
            } else {
                ProgressDrawTarget::hidden()
            },
        );
        bar.set_style(
            ProgressStyle::with_template("{prefix} [{bar:30}] {msg}")
                .expect("valid template")
                .progress_chars("=> "),
        );
        bar.set_prefix(format!("brash: {}", plan.name));
        Progress {
            bar,
            duration_s: plan.duration_s,
        }
    }

    /// Shows simulated time `sim_s` reached after `wall`.
    pub fn update(&mut self, sim_s: f64, wall: Duration) {
        let frac = (sim_s / self.duration_s).clamp(0.0, 1.0);
        self.bar.set_position((frac * 1000.0) as u64);
        let wall_s = wall.as_secs_f64();
        let rtf = if wall_s > 0.0 { sim_s / wall_s } else { 0.0 };
        let eta = if rtf > 0.0 {
            format!("{:.0} s", (self.duration_s - sim_s).max(0.0) / rtf)
        } else {
            "?".into()
        };
        self.bar.set_message(format!(
            "sim {sim_s:.2}/{:.2} s  {rtf:.2}x real time  ETA {eta}",
            self.duration_s
        ));
    }

    /// Removes the bar.
    pub fn finish(&mut self) {
        self.bar.finish_and_clear();
    }
}
