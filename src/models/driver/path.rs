//! The path-following driver of DOMAIN.md §5.2 (paper §V-C, ref. [32]): a two-point
//! (near/far) visual driver with a lead-lag on the near angle, a reaction delay, a
//! kinesthetic feedback on the wheel angle and a neuromuscular lag,
//!
//! ```text
//! Td(s) = 1/(1 + TN s) · { −e^{−τ s} [Ka θfar(s) + Kc (1 + TL s)/(1 + TI s) θnear(s)] − KD θc(s) }
//! θnear = −(e_y + l_s e_ψ)/l_s + κ(s_c)·l_s/2,   θfar = κ(s_c + u T_f/2)·u T_f/2 − e_ψ
//! ```
//!
//! with the lateral offset e_y (positive left of the centre line), the heading error e_ψ
//! and the closest arc length s_c from [`Track::project`]. The visual command enters with
//! a minus sign because a positive steering-wheel angle steers this rig to the right (the
//! project's sign convention, docs/blocks/README.md); DOMAIN.md writes it for the opposite one.
//!
//! Sampled every `driverStep` T on its own grid: the lead-lag by the bilinear (Tustin)
//! transform, the delay as round(τ/T) samples, the lag exactly for a held input.

use super::delay::Delay;
use crate::models::contract::StateReader;
use super::track::{Projection, Track};

/// The reaction delay's ring: at most 255 samples.
pub type VisualDelay = Delay<256>;

/// What the driver sees of the track: where the car was at the last sample, and from where
/// to search the next projection.
#[derive(Clone, Debug)]
pub struct Eyes {
    pub track: Track,
    hint: usize,
    pub looked: Looked,
}

impl Eyes {
    pub fn new(track: Track) -> Eyes {
        // before the first sample the driver asks for the track's starting speed
        let looked = Looked {
            speed_reference: track.speed[0],
            distance: track.s[0],
            ..Looked::default()
        };
        Eyes {
            track,
            hint: 0,
            looked,
        }
    }

    /// The car at (x, y) heading ψ: its projection on the track, also kept as `looked`.
    pub fn look(&mut self, x: f64, y: f64, psi: f64) -> Projection {
        let p = self.track.project(x, y, self.hint);
        self.hint = p.segment;
        self.looked = Looked {
            lateral_error: p.lateral,
            heading_error: wrap(psi - p.heading),
            distance: p.s,
            speed_reference: self.track.speed_at(p.s),
        };
        p
    }

    pub fn save(&self, out: &mut Vec<f64>) {
        let l = &self.looked;
        out.extend_from_slice(&[
            self.hint as f64,
            l.lateral_error,
            l.heading_error,
            l.distance,
            l.speed_reference,
        ]);
    }

    pub fn restore(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        let [hint, lateral_error, heading_error, distance, speed_reference] = saved.array()?;
        self.hint = (hint as usize).min(self.track.s.len().saturating_sub(2));
        self.looked = Looked {
            lateral_error,
            heading_error,
            distance,
            speed_reference,
        };
        Ok(())
    }
}

/// The driver's gains (DOMAIN.md §5.2, tuned set).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    pub far: f64,
    pub near: f64,
    pub lead: f64,
    pub lag: f64,
    pub delay: f64,
    pub neuromuscular: f64,
    pub kinesthetic: f64,
    pub near_distance: f64,
    pub far_time: f64,
}

/// What a sample shows.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Looked {
    pub lateral_error: f64,
    pub heading_error: f64,
    pub distance: f64,
    pub speed_reference: f64,
}

#[derive(Clone, Debug)]
pub struct PathFollower {
    pub eyes: Eyes,
    g: Gains,
    /// Lead-lag y_k = a·y_{k−1} + b0·x_k + b1·x_{k−1}.
    a: f64,
    b0: f64,
    b1: f64,
    /// (x_{k−1}, y_{k−1}); None before the first sample (which starts at steady state).
    lead_lag: Option<(f64, f64)>,
    delay: VisualDelay,
    alpha: f64,
    pub torque: f64,
}

/// The angle wrapped into (−π, π].
pub(super) fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a - t * (a / t).round();
    if w <= -std::f64::consts::PI { w + t } else { w }
}

impl PathFollower {
    pub fn new(track: Track, g: Gains, ts: f64) -> Result<PathFollower, String> {
        let delay = VisualDelay::new("reactionDelay", g.delay, "driverStep", ts)?;
        let d = ts + 2.0 * g.lag;
        Ok(PathFollower {
            eyes: Eyes::new(track),
            a: (2.0 * g.lag - ts) / d,
            b0: (ts + 2.0 * g.lead) / d,
            b1: (ts - 2.0 * g.lead) / d,
            g,
            lead_lag: None,
            delay,
            alpha: if g.neuromuscular > 0.0 {
                -(-ts / g.neuromuscular).exp_m1()
            } else {
                1.0
            },
            torque: 0.0,
        })
    }

    /// One sample: the vehicle at (x, y) heading ψ at speed u, the wheel at θc.
    pub fn sample(&mut self, x: f64, y: f64, psi: f64, u: f64, theta_c: f64) -> f64 {
        let g = &self.g;
        let p = self.eyes.look(x, y, psi);
        let track = &self.eyes.track;
        let (e_y, e_psi) = (p.lateral, self.eyes.looked.heading_error);
        let far = u.max(0.0) * g.far_time / 2.0;
        let near = -(e_y + g.near_distance * e_psi) / g.near_distance
            + track.curvature_at(p.s) * g.near_distance / 2.0;
        let far_angle = track.curvature_at(p.s + far) * far - e_psi;
        let (x_prev, y_prev) = self.lead_lag.unwrap_or((near, near));
        let ll = self.a * y_prev + self.b0 * near + self.b1 * x_prev;
        self.lead_lag = Some((near, ll));
        let delayed = self.delay.push(g.far * far_angle + g.near * ll);
        let command = -delayed - g.kinesthetic * theta_c;
        self.torque += self.alpha * (command - self.torque);
        self.torque
    }

    /// The state beyond the track and gains, for FMU-state save/restore.
    pub fn save(&self, out: &mut Vec<f64>) {
        let (x, y) = self.lead_lag.unwrap_or((f64::NAN, f64::NAN));
        out.extend_from_slice(&[x, y, self.torque]);
        self.eyes.save(out);
        self.delay.save(out);
    }

    pub fn restore(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        let [x, y, torque] = saved.array()?;
        self.lead_lag = (!x.is_nan()).then_some((x, y));
        self.torque = torque;
        self.eyes.restore(saved)?;
        self.delay.restore(saved)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_keeps_angles_in_one_turn() {
        assert!((wrap(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap(-0.1) + 0.1).abs() < 1e-15);
        assert!((wrap(7.0) - (7.0 - std::f64::consts::TAU)).abs() < 1e-12);
    }

    #[test]
    fn lead_lag_starts_steady_with_unit_gain_and_jumps_by_its_lead() {
        let track = Track::parse("line", "0,0,10\n1000,0,10\n").unwrap();
        let g = Gains {
            far: 0.0,
            near: 1.0,
            lead: 0.6,
            lag: 0.2,
            delay: 0.0,
            neuromuscular: 0.0,
            kinesthetic: 0.0,
            near_distance: 5.0,
            far_time: 1.0,
        };
        let mut d = PathFollower::new(track, g, 0.01).unwrap();
        // 1 m left of a straight line: θnear = −1/5, torque = −Kc·θnear = 0.2 at once
        for k in 0..10 {
            let t = d.sample(k as f64 * 1e-3, 1.0, 0.0, 10.0, 0.0);
            assert!((t - 0.2).abs() < 1e-12, "{t}");
        }
        // a step to 2 m: the bilinear lead-lag jumps by b0 = (T + 2TL)/(T + 2TI) of the
        // step, then settles at the unit gain
        let b0 = (0.01 + 1.2) / (0.01 + 0.4);
        let jump = d.sample(0.02, 2.0, 0.0, 10.0, 0.0);
        assert!((jump - (0.2 + 0.2 * b0)).abs() < 1e-12, "{jump}");
        let mut last = 0.0;
        for k in 0..2000 {
            last = d.sample(0.03 + k as f64 * 1e-6, 2.0, 0.0, 10.0, 0.0);
        }
        assert!((last - 0.4).abs() < 1e-9, "{last}");
    }

    #[test]
    fn the_reaction_delay_is_whole_samples() {
        let track = Track::parse("line", "0,0,10\n1000,0,10\n").unwrap();
        let g = Gains {
            far: 1.0,
            near: 0.0,
            lead: 0.0,
            lag: 0.0,
            delay: 0.12,
            neuromuscular: 0.0,
            kinesthetic: 0.0,
            near_distance: 5.0,
            far_time: 1.0,
        };
        let mut d = PathFollower::new(track, g, 0.01).unwrap();
        // a heading error of 0.1 rad: θfar = −0.1, torque +0.1 after 12 samples
        for k in 0..12 {
            assert_eq!(d.sample(0.0, 0.0, 0.1, 10.0, 0.0), 0.0, "sample {k}");
        }
        assert!((d.sample(0.0, 0.0, 0.1, 10.0, 0.0) - 0.1).abs() < 1e-12);
    }
}
