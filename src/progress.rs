//! What a run shows while it goes: a bar on a terminal, a plain line every tenth of
//! the run otherwise, nothing with `--json`.

use std::io::IsTerminal;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use sluice_engine::driver::{Clock, Observer, RunError};
use sluice_engine::{Simulation, StepError};

pub struct Progress {
    bar: Option<ProgressBar>,
    end: f64,
    quiet: bool,
    /// The step the run began (or restarted) at, and when.
    first_step: u64,
    start: Instant,
    lines: Clock,
}

impl Progress {
    pub fn new(end: f64, quiet: bool) -> Progress {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::new(1_000_000);
            bar.set_style(
                ProgressStyle::with_template("{bar:40} {msg} ETA {eta}").expect("static template"),
            );
            bar
        });
        Progress {
            bar,
            end,
            quiet,
            first_step: 0,
            start: Instant::now(),
            lines: Clock::new(0.1 * end),
        }
    }

    fn clear(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

impl Observer for Progress {
    fn start(&mut self, sim: &mut Simulation) -> Result<(), RunError> {
        self.first_step = sim.state.step;
        self.start = Instant::now();
        self.lines = Clock::after(self.lines.interval(), sim.state.time);
        Ok(())
    }

    fn after_step(&mut self, sim: &mut Simulation, _began: f64) -> Result<(), RunError> {
        let s = &sim.state;
        let wall = self.start.elapsed().as_secs_f64().max(1e-9);
        let rate = (s.step - self.first_step) as f64 / wall;
        let msg = format!(
            "t = {:.4}/{} s, step {}, {:.1} steps/s",
            s.time, self.end, s.step, rate
        );
        if let Some(bar) = &self.bar {
            if s.step.is_multiple_of(10) {
                bar.set_position((1e6 * s.time / self.end).min(1e6) as u64);
                bar.set_message(msg);
            }
        } else if !self.quiet && self.lines.tick(s.time) {
            eprintln!("{msg}");
        }
        Ok(())
    }

    fn failed(&mut self, _sim: &mut Simulation, _error: &StepError) -> Result<(), RunError> {
        self.clear();
        Ok(())
    }

    fn finish(&mut self, _sim: &mut Simulation) -> Result<(), RunError> {
        self.clear();
        Ok(())
    }
}
