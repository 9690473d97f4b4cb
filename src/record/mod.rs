//! Recorders: consumers of the output stream. The simulation driver pushes one row of
//! channel values per output instant and never knows who listens; a time-history writer,
//! a metric reducer and an in-memory history are recorders alike, and a tuple of
//! recorders is one (static dispatch, nothing boxed in the step loop).

mod braking;
mod drop_metrics;
mod harmonic;
mod leg_load;
mod peak;
mod reducers;
mod ride;
mod shimmy;
mod takeoff;
mod turn;

pub use braking::{BrakeMetrics, BrakeSummary, StopMetrics, StopSummary};
pub use drop_metrics::{DropMetrics, DropSummary};
pub use harmonic::{Excitation, HarmonicFit, Response};
pub use leg_load::{LegLoadFactor, LegLoadFactors};
pub use peak::Peak;
pub use reducers::{ChannelReducers, Reduce};
pub use ride::RideMetrics;
pub use shimmy::{fit_decay, ShimmyMetrics, ShimmySummary};
pub use takeoff::{tail_clearance, TakeOffMetrics, VmcgMetrics, VMCG_DEVIATION_LIMIT};
pub use turn::{TurnMetrics, TurnSummary, STRAIGHT_RADIUS};

use crate::system::Channel;

/// A consumer of output rows.
pub trait Recorder {
    /// Called once before the first row with the channels each row holds, in order.
    fn begin(&mut self, channels: &[Channel]);
    /// One row: the value of every channel at time `t` (the time channel included).
    fn record(&mut self, t: f64, row: &[f64]);
    /// Called once after the last row.
    fn finish(&mut self) {}
    /// Whether rows between a step's ends — the row at `t0`, recorded, and the one at `t1`,
    /// next — could change what it reports. A case with `rows_per_step` above 1 computes
    /// them (one evaluation each) only where some recorder says so: where a peak it
    /// tracks could rise there ([`Peak::may_rise`]). By default they could.
    fn needs_between(&self, _t0: f64, _start: &[f64], _t1: f64, _end: &[f64]) -> bool {
        true
    }
}

impl<A: Recorder, B: Recorder> Recorder for (A, B) {
    fn begin(&mut self, c: &[Channel]) {
        self.0.begin(c);
        self.1.begin(c);
    }
    fn record(&mut self, t: f64, row: &[f64]) {
        self.0.record(t, row);
        self.1.record(t, row);
    }
    fn finish(&mut self) {
        self.0.finish();
        self.1.finish();
    }
    fn needs_between(&self, t0: f64, start: &[f64], t1: f64, end: &[f64]) -> bool {
        self.0.needs_between(t0, start, t1, end) || self.1.needs_between(t0, start, t1, end)
    }
}

impl<R: Recorder + ?Sized> Recorder for &mut R {
    fn begin(&mut self, c: &[Channel]) {
        (**self).begin(c);
    }
    fn record(&mut self, t: f64, row: &[f64]) {
        (**self).record(t, row);
    }
    fn finish(&mut self) {
        (**self).finish();
    }
    fn needs_between(&self, t0: f64, start: &[f64], t1: f64, end: &[f64]) -> bool {
        (**self).needs_between(t0, start, t1, end)
    }
}

/// Keeps every `every`-th row in memory, column by column (for plots and tests); a
/// bounded history thins itself — every other row dropped, the stride doubled — whenever
/// it would pass its row limit, so a very long or very fine run plots in bounded memory.
#[derive(Debug, Clone, Default)]
pub struct History {
    pub names: Vec<String>,
    pub units: Vec<&'static str>,
    pub columns: Vec<Vec<f64>>,
    every: usize,
    seen: usize,
    limit: usize,
}

impl History {
    pub fn new(every: usize) -> Self {
        Self { every: every.max(1), limit: usize::MAX, ..Default::default() }
    }

    /// A history of at most `limit` rows (≥ 2).
    pub fn bounded(every: usize, limit: usize) -> Self {
        Self { limit: limit.max(2), ..Self::new(every) }
    }

    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names.iter().position(|n| n == name).map(|i| self.columns[i].as_slice())
    }

    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, |c| c.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Recorder for History {
    fn begin(&mut self, channels: &[Channel]) {
        self.names = channels.iter().map(|c| c.name.clone()).collect();
        self.units = channels.iter().map(|c| c.unit).collect();
        self.columns = vec![Vec::new(); channels.len()];
        self.seen = 0;
    }
    fn record(&mut self, _t: f64, row: &[f64]) {
        if self.seen % self.every == 0 {
            for (c, v) in self.columns.iter_mut().zip(row) {
                c.push(*v);
            }
            if self.len() > self.limit {
                // Row k was taken at seen = k·every: keeping even k keeps seen ≡ 0 (mod 2·every).
                for c in &mut self.columns {
                    let mut k = 0;
                    c.retain(|_| {
                        k += 1;
                        (k - 1) % 2 == 0
                    });
                }
                self.every *= 2;
            }
        }
        self.seen += 1;
    }
    /// A history keeps what rows come: the rows between serve the metrics, and a run's
    /// metrics are the same with or without its history.
    fn needs_between(&self, _: f64, _: &[f64], _: f64, _: &[f64]) -> bool {
        false
    }
}

/// Records nothing.
pub struct Discard;

impl Recorder for Discard {
    fn begin(&mut self, _: &[Channel]) {}
    fn record(&mut self, _: f64, _: &[f64]) {}
    fn needs_between(&self, _: f64, _: &[f64], _: f64, _: &[f64]) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::{Channel, Source};

    /// A bounded history never passes its limit and keeps evenly spaced rows from the start.
    #[test]
    fn bounded_history_thins_evenly() {
        let mut h = History::bounded(1, 100);
        h.begin(&[Channel { name: "time".into(), unit: "s", source: Source::Time }]);
        for i in 0..10_000 {
            h.record(i as f64, &[i as f64]);
            assert!(h.len() <= 100);
        }
        let c = h.column("time").unwrap();
        let d = c[1] - c[0];
        assert!(c[0] == 0.0 && c.windows(2).all(|w| w[1] - w[0] == d), "{:?}", &c[..5]);
        assert!(h.len() >= 50);
    }
}
