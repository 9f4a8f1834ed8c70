//! "The first step at or after each multiple of an interval": snapshots, gauge
//! samples, progress lines and `Schedule::Period` stages all fire on it. A step rarely
//! lands on a multiple, so the clock fires on the first step that reaches one and then
//! waits for the next multiple after the time it fired at (never for a multiple already
//! passed, which would fire twice in a row after a long step).

/// A clock of one interval and the simulated time it fires at next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    interval: f64,
    next: f64,
}

/// The first multiple of `interval` strictly after `time`.
pub fn next_multiple(time: f64, interval: f64) -> f64 {
    ((time / interval).floor() + 1.0) * interval
}

impl Clock {
    /// Fires at the first step it is asked about (time 0 is a multiple).
    pub fn new(interval: f64) -> Clock {
        Clock {
            interval,
            next: 0.0,
        }
    }

    /// Fires next at the first multiple after `time` (it has fired at `time`).
    pub fn after(interval: f64, time: f64) -> Clock {
        Clock {
            interval,
            next: next_multiple(time, interval),
        }
    }

    /// Fires next at `next`, as a checkpoint recorded it.
    pub fn resume(interval: f64, next: f64) -> Clock {
        Clock { interval, next }
    }

    pub fn interval(&self) -> f64 {
        self.interval
    }

    /// The simulated time it fires at next.
    pub fn next(&self) -> f64 {
        self.next
    }

    /// Whether it fires at `time`; if so it then waits for the next multiple.
    pub fn tick(&mut self, time: f64) -> bool {
        if time < self.next {
            return false;
        }
        self.next = next_multiple(time, self.interval);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fires_at_the_first_step_at_or_after_each_multiple() {
        let mut c = Clock::new(0.1);
        let fired: Vec<f64> = [0.0, 0.04, 0.08, 0.12, 0.16, 0.2, 0.45, 0.5]
            .into_iter()
            .filter(|&t| c.tick(t))
            .collect();
        // 0.45 passes 0.3 and 0.4 at once: it fires once, not three times.
        assert_eq!(fired, vec![0.0, 0.12, 0.2, 0.45, 0.5]);
    }

    #[test]
    fn after_waits_for_the_next_multiple() {
        let mut c = Clock::after(0.25, 0.3);
        assert_eq!(c.next(), 0.5);
        assert!(!c.tick(0.49));
        assert!(c.tick(0.5));
        assert_eq!(c.next(), 0.75);
        assert_eq!(Clock::resume(0.25, 0.75), c);
    }
}
