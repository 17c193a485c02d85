//! Time-stepping helpers the models share: a communication step in internal steps, a
//! sampled block's own grid, a smooth blend weight.

use super::state::StateReader;

/// A communication step `total` split into whole internal steps of `step` and the
/// remainder after them, when it is more than a rounding error (a relative tolerance of
/// 1e-9 against the rounding of total/step).
pub fn internal_steps(total: f64, step: f64) -> (u64, Option<f64>) {
    let ratio = total / step;
    let mut n = ratio.floor();
    if ratio - n > 1.0 - 1e-9 {
        n += 1.0;
    }
    let rem = total - n * step;
    (n as u64, (rem > 1e-9 * step).then_some(rem))
}

/// A sampled block's own time grid start + k·T, start being the time of its first step
/// (k is counted, so the grid does not drift with the master's accumulated time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub period: f64,
    pub start: Option<f64>,
    /// Samples taken so far; the caller counts them (`k += 1` after each).
    pub k: u64,
}

impl Grid {
    pub fn new(period: f64) -> Grid {
        Grid {
            period,
            start: None,
            k: 0,
        }
    }

    /// Whether sample k falls within a step from `t` to `t + h`. A master's accumulated
    /// time drifts from k·T by more than 1e-12 s within 8000 steps of 1 ms: the tolerance,
    /// 1e-6·T, is far above that and far below T.
    pub fn due(&mut self, t: f64, h: f64) -> bool {
        let start = *self.start.get_or_insert(t);
        start + self.k as f64 * self.period < t + h - 1e-6 * self.period
    }

    /// (start, k) for FMU-state save/restore; NaN for a start not yet known.
    pub fn save(&self) -> [f64; 2] {
        [self.start.unwrap_or(f64::NAN), self.k as f64]
    }

    pub fn restore(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        let start = saved.value()?;
        let k = saved.count("the sampling grid")?;
        if start.is_infinite() {
            return Err("the sampling grid: its saved start is infinite".into());
        }
        if !start.is_nan() {
            saved.next_sample(
                "the sampling grid",
                start + k as f64 * self.period,
                self.period,
            )?;
        }
        self.start = (!start.is_nan()).then_some(start);
        self.k = k;
        Ok(())
    }
}

/// 3s² − 2s³ of s = x clamped to [0, 1]: a blend weight with zero slope at both ends.
pub fn smoothstep(x: f64) -> f64 {
    let s = x.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid stepped to a communication point restores there; one whose next sample
    /// contradicts the saved time, or whose count is no count, is refused (a start far
    /// behind the time made a block catch up one sample at a time without end).
    #[test]
    fn a_restored_grid_must_follow_the_saved_time() {
        let mut g = Grid::new(5e-3);
        let (mut t, h) = (0.0, 1e-3);
        for _ in 0..12 {
            while g.due(t, h) {
                g.k += 1;
            }
            t += h;
        }
        let saved = g.save();
        let mut back = Grid::new(5e-3);
        back.restore(&mut StateReader::new(&saved).at(t)).unwrap();
        assert_eq!(back, g);
        // a fresh grid (no start yet) restores at any time
        Grid::new(5e-3)
            .restore(&mut StateReader::new(&Grid::new(5e-3).save()).at(7.0))
            .unwrap();
        for (state, why) in [
            (
                [-1e6, 3.0],
                "the saved next sample at -999999.985 s does not follow the saved time",
            ),
            (
                [0.0, 1e6],
                "the saved next sample at 5000 s does not follow the saved time",
            ),
            (
                [0.0, -1.0],
                "the saved count -1 is not a whole number of samples",
            ),
            (
                [0.0, 2.5],
                "the saved count 2.5 is not a whole number of samples",
            ),
            ([f64::INFINITY, 1.0], "its saved start is infinite"),
        ] {
            let err = Grid::new(5e-3)
                .restore(&mut StateReader::new(&state).at(t))
                .unwrap_err();
            assert!(err.contains(why), "{state:?}: {err}");
        }
    }
}
