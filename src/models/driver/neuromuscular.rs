//! The neuromuscular path-following driver: the two things a driver does, kept apart. A
//! preview path controller ([`super::preview`]) decides the steering-wheel angle the driver
//! wants; the neuromuscular arm ([`super::arm`]) produces the torque that turns the wheel
//! there. The angle demand knows the car's geometry and nothing of the steering's torque,
//! so one set of parameters drives the car under any assistance law: a lighter steering
//! only means a smaller angle error in the arm.
//!
//! The two are sampled apart: the eyes every `driverStep` (10 ms), the arm every `armStep`
//! (1 ms). The hands hold the wheel, a mechanical coupling: the arm must see the wheel at
//! the plant's rate, so the master steps this driver at 1 ms (at 10 ms the arm and the
//! wheel exchange their grip torque too rarely and the grip mode, about 16 Hz, grows).

use super::arm::{Arm, ArmSettings};
use super::path::{Eyes, VisualDelay};
use super::preview::PreviewSettings;
use super::track::Track;
use crate::models::contract::{Grid, StateReader};

#[derive(Clone, Debug)]
pub struct NeuromuscularDriver {
    pub eyes: Eyes,
    preview: PreviewSettings,
    pub arm: Arm,
    /// The arm's own sampling.
    pub arm_grid: Grid,
    ts: f64,
    delay: VisualDelay,
    /// The angle demand the arm acts on (after the delay) and its rate over the last sample.
    pub demand: f64,
    pub demand_rate: f64,
    started: bool,
}

impl NeuromuscularDriver {
    pub fn new(
        track: Track,
        preview: PreviewSettings,
        arm: ArmSettings,
        visual_delay: f64,
        ts: f64,
        arm_step: f64,
    ) -> Result<NeuromuscularDriver, String> {
        Ok(NeuromuscularDriver {
            eyes: Eyes::new(track),
            preview,
            arm: Arm::new(arm, arm_step)?,
            arm_grid: Grid::new(arm_step),
            ts,
            delay: VisualDelay::new("reactionDelay", visual_delay, "driverStep", ts)?,
            demand: 0.0,
            demand_rate: 0.0,
            started: false,
        })
    }

    /// One look at the road: the vehicle at (x, y) heading ψ at speed u. Updates the angle
    /// demand.
    pub fn look(&mut self, x: f64, y: f64, psi: f64, u: f64) {
        let p = self.eyes.look(x, y, psi);
        let kappa = self.preview.curvature(&self.eyes.track, p.s, x, y, psi, u);
        let wanted = self.preview.wheel_angle(kappa, u);
        if !self.started {
            // the driver has been looking at the road before the start
            self.delay.fill(wanted);
            self.started = true;
        }
        let demand = self.delay.push(wanted);
        self.demand_rate = (demand - self.demand) / self.ts;
        self.demand = demand;
    }


    pub fn save(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&[
            self.demand,
            self.demand_rate,
            f64::from(u8::from(self.started)),
        ]);
        out.extend_from_slice(&self.arm_grid.save());
        self.eyes.save(out);
        self.delay.save(out);
        self.arm.save(out);
    }

    pub fn restore(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        [self.demand, self.demand_rate] = saved.array()?;
        self.started = saved.flag()?;
        self.arm_grid.restore(saved)?;
        self.eyes.restore(saved)?;
        self.delay.restore(saved)?;
        self.arm.restore(saved)
    }
}
