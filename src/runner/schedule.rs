//! When a run samples its probes, writes its frames and ends: the times of the next events and
//! whether a step has reached one.

use crate::scenes::Scene;

/// The run's cadence: end time and step limit, the frame and probe intervals, and the next time
/// of each.
#[derive(Clone, Debug)]
pub struct Schedule {
    /// Simulated time at which the run ends, s.
    pub end_time: f64,
    /// Steps at which the run ends.
    pub max_steps: u64,
    /// Frame interval, s (0: no frames but the first and the last).
    pub frame_interval: f64,
    /// Probe interval, s.
    pub probe_interval: f64,
    /// Time of the next frame, s.
    pub next_frame: f64,
    /// Time of the next probe sample, s.
    pub next_probe: f64,
    /// How close to a time counts as on it, s.
    pub eps: f64,
}

impl Schedule {
    /// The scene's cadence for a run at time `time` (0, or that of a resumed checkpoint); the
    /// probe interval defaults to a tenth of the frame interval, or a hundredth of the run.
    pub fn new(scene: &Scene, time: f64) -> Schedule {
        let end_time = scene.simulation.end_time;
        let frame_interval = scene.output.interval;
        let probe_interval = scene
            .output
            .probe_interval
            .unwrap_or(if frame_interval > 0.0 {
                frame_interval / 10.0
            } else {
                end_time / 100.0
            });
        Schedule {
            end_time,
            max_steps: scene.simulation.max_steps.unwrap_or(u64::MAX),
            frame_interval,
            probe_interval,
            next_frame: next_after(time, frame_interval),
            next_probe: next_after(time, probe_interval),
            eps: 1e-12 * end_time,
        }
    }

    /// Whether a run at `time` after `steps` steps is over.
    pub fn over(&self, time: f64, steps: u64) -> bool {
        time >= self.end_time - self.eps || steps >= self.max_steps
    }

    /// The next probe, frame or the end, whichever comes first.
    pub fn next_event(&self) -> f64 {
        let next = self.next_probe.min(self.end_time);
        if self.frame_interval > 0.0 {
            next.min(self.next_frame)
        } else {
            next
        }
    }

    /// Whether the event at `t` is due at `now`, after an advance towards `event` that reached
    /// it or not.
    pub fn due(&self, t: f64, now: f64, event: f64, reached: bool) -> bool {
        (reached && t <= event) || now >= t - self.eps
    }

    /// The probe sample at `now` taken: the next one.
    pub fn probe_taken(&mut self, now: f64) {
        self.next_probe = next_after(now, self.probe_interval);
    }

    /// The frame at `now` written: the next one.
    pub fn frame_written(&mut self, now: f64) {
        self.next_frame = next_after(now, self.frame_interval);
    }
}

/// The first multiple of `interval` after `t` (infinite for no interval).
fn next_after(t: f64, interval: f64) -> f64 {
    if interval > 0.0 {
        ((t / interval + 1e-9).floor() + 1.0) * interval
    } else {
        f64::INFINITY
    }
}
