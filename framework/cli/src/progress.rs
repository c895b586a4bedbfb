//! Progress display of `strata run`: a bar (indicatif) on a terminal, plain lines (at most one a
//! second, and the last step) otherwise. Both show the simulated time against the end time, the
//! percentage of the simulated span done, the elapsed wall time and an estimate of the remaining
//! wall time ([`eta`]), then the step's size, Newton iterations, residual and cuts:
//!
//! ```text
//! step 8: t = 8.0000e-1 / 1.0000e0 s (80.0 %), elapsed 0:00:01, ETA 0:00:00; dt = 1.000e-1 s, Newton 4, |R| 1.47e-13
//! ```

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};
use strata::engine::{Simulation, StepReport};

/// Shows how far the simulated time has come.
pub struct Progress {
    bar: Option<ProgressBar>,
    /// Simulated time at the start of this process (0, or a resumed run's checkpoint time), s.
    start: f64,
    /// End time, s.
    end: f64,
    started: Instant,
    last_line: Option<Instant>,
}

/// Ticks of the bar over the simulated span.
const TICKS: u64 = 1000;

impl Progress {
    /// A display for a run from `start` to `end` seconds of simulated time.
    pub fn new(start: f64, end: f64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(TICKS);
            bar.set_style(
                ProgressStyle::with_template("[{bar:30}] {msg}").expect("valid template").progress_chars("=> "),
            );
            bar
        });
        Self { bar, start, end, started: Instant::now(), last_line: None }
    }

    /// Reports an accepted step.
    pub fn step(&mut self, sim: &Simulation, report: &StepReport) {
        let elapsed = self.started.elapsed();
        let msg = format!(
            "step {}: {}; dt = {:.3e} s, Newton {}, |R| {:.2e}{}",
            report.step,
            status(sim.time, self.start, self.end, elapsed),
            report.dt,
            report.newton_iterations(),
            report.residual(),
            if report.cuts > 0 { format!(" ({} cuts)", report.cuts) } else { String::new() }
        );
        // Every layer start and every cut is logged, whatever the throttling of the step lines.
        let starts = report.layers_started.iter().map(|l| {
            format!(
                "step {}: layer {} started ({:.3e} m² cut from the layer below, {:.3e} m² in the slot)",
                report.step,
                l.layer + 1,
                l.cut,
                l.created
            )
        });
        let cuts = report
            .cut_reasons
            .iter()
            .map(|(dt, reason)| format!("step {}: cut at dt = {dt:.3e} s: {reason}", report.step));
        for line in starts.chain(cuts) {
            match &self.bar {
                Some(bar) => bar.println(line),
                None => eprintln!("{line}"),
            }
        }
        match &self.bar {
            Some(bar) => {
                bar.set_position((fraction(sim.time, self.start, self.end) * TICKS as f64).round() as u64);
                bar.set_message(msg);
            }
            None => {
                let due = self.last_line.is_none_or(|t| t.elapsed() >= Duration::from_secs(1));
                if due || sim.time >= self.end * (1.0 - 1e-12) {
                    eprintln!("{msg}");
                    self.last_line = Some(Instant::now());
                }
            }
        }
    }

    /// Clears the bar.
    pub fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish();
        }
    }
}

/// The part of the simulated span `[start, end]` done at `time`, in [0, 1].
fn fraction(time: f64, start: f64, end: f64) -> f64 {
    if end > start { ((time - start) / (end - start)).clamp(0.0, 1.0) } else { 1.0 }
}

/// Remaining wall time if the rest of the span goes at the mean rate so far:
/// `elapsed · (end − time) / (time − start)`; `None` before any simulated time has passed.
fn eta(time: f64, start: f64, end: f64, elapsed: Duration) -> Option<Duration> {
    let done = time - start;
    if done.is_nan() || done <= 0.0 {
        return None;
    }
    Duration::try_from_secs_f64(elapsed.as_secs_f64() * ((end - time).max(0.0) / done)).ok()
}

/// A wall time as `H:MM:SS`.
fn clock(d: Duration) -> String {
    let s = d.as_secs();
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

/// `t = TIME / END s (P %), elapsed H:MM:SS, ETA H:MM:SS` (`ETA ?` before any progress).
fn status(time: f64, start: f64, end: f64, elapsed: Duration) -> String {
    let percent = 100.0 * (if time >= end { 1.0 } else { time / end });
    let eta = eta(time, start, end, elapsed).map_or_else(|| "?".to_string(), clock);
    format!("t = {time:.4e} / {end:.4e} s ({percent:.1} %), elapsed {}, ETA {eta}", clock(elapsed))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_shows_end_time_percent_elapsed_and_eta() {
        // A quarter of 3051 s simulated in 10 minutes: 30 minutes to go.
        let line = status(762.75, 0.0, 3051.0, Duration::from_secs(600));
        assert_eq!(line, "t = 7.6275e2 / 3.0510e3 s (25.0 %), elapsed 0:10:00, ETA 0:30:00");
        // A resumed run estimates from its own rate: from t = 1000 s, 500 s simulated in 100 s.
        let line = status(1500.0, 1000.0, 3000.0, Duration::from_secs(100));
        assert_eq!(line, "t = 1.5000e3 / 3.0000e3 s (50.0 %), elapsed 0:01:40, ETA 0:05:00");
        assert!(status(0.0, 0.0, 1.0, Duration::ZERO).ends_with("ETA ?"));
        assert!(status(1.0, 0.0, 1.0, Duration::from_secs(3725)).contains("(100.0 %), elapsed 1:02:05, ETA 0:00:00"));
    }

    #[test]
    fn fraction_is_clamped_and_an_empty_span_is_done() {
        assert_eq!(fraction(2.0, 0.0, 1.0), 1.0);
        assert_eq!(fraction(0.5, 0.0, 1.0), 0.5);
        assert_eq!(fraction(3.0, 3.0, 3.0), 1.0);
    }
}
