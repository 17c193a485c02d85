//! The simulated rig: what the real rig's drives and sensors do to the signals, as plain
//! functions of a state. The adapter's `simulated` backend and the `rig-emulator` both use
//! it, so the two backends see the same drives and the same quantisation.
//!
//! * Each drive's current loop is a first-order lag of bandwidth fc on the commanded
//!   current, limited to ±`currentLimit`, advanced once per period and held over it:
//!   i_k = i_{k−1} + α (c_k − i_{k−1}), α = 1 − exp(−2π fc T) (the exact discretisation of
//!   the lag for a command held over the period).
//! * Sensors: encoder counts N·θ/(2π) rounded to whole counts (the power-up zero sits in
//!   the middle of a count), the torque sensor at the 0.01 N·m of its frame, the currents
//!   at 1 mA, optional seeded white noise before quantisation, and a delay of whole
//!   periods.

use crate::models::contract::StateReader;
use crate::rig::CanFrame;
use crate::rig::codec::{Analog, Encoders, RigCodec};

/// A drive's current loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    pub alpha: f64,
    pub limit: f64,
    /// The current flowing during the last period [A].
    pub current: f64,
}

impl Drive {
    pub fn new(bandwidth: f64, period: f64, limit: f64) -> Drive {
        Drive {
            alpha: -(-2.0 * std::f64::consts::PI * bandwidth * period).exp_m1(),
            limit,
            current: 0.0,
        }
    }

    /// The current of the next period for a command held over it.
    pub fn next(&self, command: f64) -> f64 {
        let c = command.clamp(-self.limit, self.limit);
        if self.alpha == 1.0 {
            return c;
        }
        (self.current + self.alpha * (c - self.current)).clamp(-self.limit, self.limit)
    }
}

/// What the rig's sensors see of the plant in one period.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Sample {
    /// Column angle θc [rad].
    pub column_angle: f64,
    /// Load-motor angle θl [rad].
    pub load_motor_angle: f64,
    /// Torsion-bar torque Tcc [N·m].
    pub torque: f64,
}

/// The sensor values before the frames round them (rad, N·m, A): what the adapter uses
/// when quantisation is off.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Exact {
    pub column_angle: f64,
    pub load_motor_angle: f64,
    pub torque: f64,
    pub load_current: f64,
    pub assist_current: f64,
}

/// Encoder counts for an angle.
pub fn counts(angle: f64, counts_per_revolution: f64) -> f64 {
    angle * counts_per_revolution / (2.0 * std::f64::consts::PI)
}

/// Packs the rig's two answer frames for a sample and the drives' currents.
pub fn answer(
    codec: &RigCodec,
    counts_per_revolution: f64,
    sample: &Sample,
    currents: (f64, f64),
    counter: u8,
    fault: bool,
) -> ([CanFrame; 2], Exact) {
    let exact = Exact {
        column_angle: sample.column_angle,
        load_motor_angle: sample.load_motor_angle,
        torque: sample.torque,
        load_current: currents.0,
        assist_current: currents.1,
    };
    let enc = codec.encode_encoders(&Encoders {
        column: counts(sample.column_angle, counts_per_revolution),
        load_motor: counts(sample.load_motor_angle, counts_per_revolution),
        counter,
        fault,
    });
    let ana = codec.encode_analog(&Analog {
        torque: exact.torque,
        load_current: exact.load_current,
        assist_current: exact.assist_current,
        counter,
    });
    ([enc, ana], exact)
}

/// A seeded normal generator (SplitMix64 + Box–Muller): the same seed gives the same
/// sequence on every platform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rng(pub u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1].
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64
    }

    /// Two independent standard normals.
    pub fn normal_pair(&mut self) -> (f64, f64) {
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let phi = 2.0 * std::f64::consts::PI * self.uniform();
        (r * phi.cos(), r * phi.sin())
    }
}

/// Standard deviations of the sensor noise.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Noise {
    pub angle: f64,
    pub torque: f64,
    pub current: f64,
}

impl Noise {
    pub fn is_off(&self) -> bool {
        self.angle == 0.0 && self.torque == 0.0 && self.current == 0.0
    }
}

/// Most periods a sample may be delayed.
pub const MAX_DELAY: usize = 64;
const RING: usize = MAX_DELAY + 1;

/// The drives and the sensor chain between the controllers and EpsPlant.
#[derive(Clone, Debug, PartialEq)]
pub struct SimRig {
    pub load: Drive,
    pub assist: Drive,
    pub counts_per_revolution: f64,
    pub noise: Noise,
    pub rng: Rng,
    pub delay: usize,
    ring: [Sample; RING],
    first: Sample,
}

/// The sensor side of one period of the simulated rig, computed without changing it:
/// what its sensors and drives report, before its frames round them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensed {
    pub exact: Exact,
    pub advance: Advance,
}

/// What a period changes in the sensor chain: the sample it stores for the delay line
/// and the generator's next state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Advance {
    sample: Sample,
    rng: Rng,
}

impl SimRig {
    pub fn new(
        load: Drive,
        assist: Drive,
        counts_per_revolution: f64,
        noise: Noise,
        seed: u64,
        delay: usize,
    ) -> SimRig {
        SimRig {
            load,
            assist,
            counts_per_revolution,
            noise,
            rng: Rng(seed),
            delay: delay.min(MAX_DELAY),
            ring: [Sample::default(); RING],
            first: Sample::default(),
        }
    }

    /// The currents the drives apply in the coming period for commanded `command`.
    pub fn drive(&self, command: (f64, f64)) -> (f64, f64) {
        (self.load.next(command.0), self.assist.next(command.1))
    }

    /// Period `k`: the rig answers with its sensors, which see the plant `sample` of the
    /// period's start (the result of the previous period's currents) after the sensor
    /// delay, and the currents of the previous period.
    pub fn sense(&self, k: u64, sample: &Sample) -> Sensed {
        let mut rng = self.rng;
        let mut s = *sample;
        let (mut il, mut ia) = (self.load.current, self.assist.current);
        if !self.noise.is_off() {
            let (a, b) = rng.normal_pair();
            let (c, d) = rng.normal_pair();
            let (e, _) = rng.normal_pair();
            s.column_angle += self.noise.angle * a;
            s.load_motor_angle += self.noise.angle * b;
            s.torque += self.noise.torque * c;
            il += self.noise.current * d;
            ia += self.noise.current * e;
        }
        let seen = if self.delay == 0 || k == 0 {
            s
        } else if (k as usize) < self.delay {
            self.first
        } else {
            self.ring[(k as usize - self.delay) % RING]
        };
        Sensed {
            exact: Exact {
                column_angle: seen.column_angle,
                load_motor_angle: seen.load_motor_angle,
                torque: seen.torque,
                load_current: il,
                assist_current: ia,
            },
            advance: Advance { sample: s, rng },
        }
    }

    pub fn commit(&mut self, k: u64, p: &Advance, applied: (f64, f64)) {
        self.load.current = applied.0;
        self.assist.current = applied.1;
        self.rng = p.rng;
        if k == 0 {
            self.first = p.sample;
        }
        self.ring[k as usize % RING] = p.sample;
    }

    /// The state that `sense`, `drive` and `commit` depend on, for FMU-state save/restore.
    pub fn save(&self, out: &mut Vec<f64>) {
        out.push(self.load.current);
        out.push(self.assist.current);
        // the generator's 64-bit state as two exact 32-bit halves
        out.push((self.rng.0 >> 32) as f64);
        out.push((self.rng.0 & 0xFFFF_FFFF) as f64);
        for s in std::iter::once(&self.first).chain(self.ring.iter()) {
            out.extend_from_slice(&[s.column_angle, s.load_motor_angle, s.torque]);
        }
    }

    pub fn restore(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        let [load, assist, high, low] = saved.array()?;
        self.load.current = load;
        self.assist.current = assist;
        self.rng = Rng(((high as u64) << 32) | (low as u64));
        for slot in std::iter::once(&mut self.first).chain(self.ring.iter_mut()) {
            let [column_angle, load_motor_angle, torque] = saved.array()?;
            *slot = Sample {
                column_angle,
                load_motor_angle,
                torque,
            };
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn current_loop_is_the_exact_first_order_lag() {
        // step response of a lag sampled every T: 1 − exp(−2π fc kT) at the samples
        let (fc, t) = (200.0, 1e-3);
        let mut d = Drive::new(fc, t, 30.0);
        for k in 1..=10 {
            d.current = d.next(2.0);
            let want = 2.0 * (1.0 - (-2.0 * std::f64::consts::PI * fc * t * k as f64).exp());
            assert!(
                (d.current - want).abs() < 1e-12,
                "{k}: {} {want}",
                d.current
            );
        }
        // an ideal loop passes the command, limited
        let d = Drive::new(1e7, 1e-3, 5.0);
        assert_eq!(d.alpha, 1.0);
        assert_eq!(d.next(1.2345678), 1.2345678);
        assert_eq!(d.next(-9.0), -5.0);
    }

    #[test]
    fn noise_has_the_requested_spread_and_is_seeded() {
        let mut r = Rng(7);
        let n = 20_000;
        let (mut s1, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let (a, b) = r.normal_pair();
            s1 += a + b;
            s2 += a * a + b * b;
        }
        let mean = s1 / (2 * n) as f64;
        let var = s2 / (2 * n) as f64 - mean * mean;
        assert!(
            mean.abs() < 0.02 && (var - 1.0).abs() < 0.03,
            "{mean} {var}"
        );
        assert_eq!(Rng(7).normal_pair(), Rng(7).normal_pair());
        assert_ne!(Rng(7).normal_pair(), Rng(8).normal_pair());
    }
}
