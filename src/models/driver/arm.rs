//! The neuromuscular arm of the neuromuscular driver: it turns the steering-wheel angle the
//! path controller wants into the torque the hands put on the wheel (after Pick and Cole,
//! J. Dyn. Sys., Meas., Control 130(3), 031004, 2008: intrinsic muscle stiffness raised by
//! co-contraction, a stretch reflex with its delay and activation lag, the arms' inertia and
//! damping). The hands hold the wheel through the grip, a stiff spring and damper:
//!
//! ```text
//! muscles   Tm = sat( Km·(θdem − θa) + Kr·r ),   Tact·ṙ + r = (θdem − θa)(t − τr)
//! arms      Ja·θ̈a = Tm − Ba·θ̇a − Td
//! grip      Td = Kg·(θa − θc) + Bg·(θ̇a − θ̇c)
//! ```
//!
//! θa is the arms' angle, θc the wheel's, Td the driver torque on the wheel, sat the
//! muscles' torque limit. Linear (within the limit), with the wheel held still:
//!
//! ```text
//! Td(s) = G(s)·[M(s)·θdem(s) − (Ja s² + Ba s + M(s))·θc(s)] / (Ja s² + Ba s + M(s) + G(s))
//! M(s) = Km + Kr·e^{−τr s}/(1 + Tact s),   G(s) = Kg + Bg s
//! ```
//!
//! As the grip stiffens, Td → M·(θdem − θc) − (Ja s² + Ba s)·θc: the arm rigidly on the
//! wheel. The grip's compliance is what lets the arm's inertia act through a sampled
//! interface: the driver sees the wheel once per sample and holds its torque, and an
//! inertia reaction −Ja·θ̈c computed from sampled speeds would lag and destabilise.
//!
//! Sampled every `driverStep` T with θdem held: the reflex sees the stretch at the samples,
//! delayed by round(τr/T) of them; between samples the three states (θa, θ̇a, r) are
//! integrated by RK4 in sub-steps of at most 1 ms, with the wheel's angle extrapolated at
//! the speed it had at the sample.

use super::delay::Delay;
use crate::models::contract::StateReader;

/// The reflex delay's ring: at most 511 samples (0.5 s at 1 ms).
type ReflexDelay = Delay<512>;
/// The longest RK4 sub-step.
const MAX_SUBSTEP: f64 = 1e-3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmSettings {
    /// Km [N·m/rad], intrinsic (co-contraction) stiffness.
    pub muscle_stiffness: f64,
    /// Kr [N·m/rad], stretch-reflex gain.
    pub reflex_stiffness: f64,
    /// τr [s].
    pub reflex_delay: f64,
    /// Tact [s], muscle activation lag of the reflex (0: none).
    pub activation_time: f64,
    /// Ja [kg·m²], arms and hands at the wheel.
    pub inertia: f64,
    /// Ba [N·m·s/rad].
    pub damping: f64,
    /// Kg [N·m/rad], Bg [N·m·s/rad]: the grip.
    pub grip_stiffness: f64,
    pub grip_damping: f64,
    /// |Tm| limit [N·m].
    pub torque_limit: f64,
}

impl ArmSettings {
    /// Steady-state torque per radian of demand with the wheel held still: the muscles'
    /// stiffness in series with the grip.
    pub fn static_stiffness(&self) -> f64 {
        let m = self.muscle_stiffness + self.reflex_stiffness;
        m * self.grip_stiffness / (m + self.grip_stiffness)
    }
}

#[derive(Clone, Debug)]
pub struct Arm {
    p: ArmSettings,
    ts: f64,
    sub: usize,
    reflex: ReflexDelay,
    /// θa, θ̇a, r; None before the first sample (which starts the arm on the wheel, at rest
    /// relative to it, with no reflex).
    state: Option<[f64; 3]>,
    pub torque: f64,
}

impl Arm {
    pub fn new(p: ArmSettings, ts: f64) -> Result<Arm, String> {
        let reflex = ReflexDelay::new("reflexDelay", p.reflex_delay, "armStep", ts)?;
        // RK4 needs a sub-step well inside its stability region for the fastest mode
        let fastest = ((p.muscle_stiffness + p.reflex_stiffness + p.grip_stiffness) / p.inertia)
            .sqrt()
            + (p.damping + p.grip_damping) / p.inertia
            + if p.activation_time > 0.0 {
                1.0 / p.activation_time
            } else {
                0.0
            };
        let h_max = MAX_SUBSTEP.min(1.0 / fastest);
        let sub = (ts / h_max).ceil().max(1.0);
        if sub > 10_000.0 {
            return Err(format!(
                "the arm's fastest mode ({fastest:.3e} 1/s) needs {sub} sub-steps per driverStep = {ts} s; at most 10000 are allowed (raise armInertia or lower the stiffnesses)"
            ));
        }
        Ok(Arm {
            p,
            ts,
            sub: sub as usize,
            reflex,
            state: None,
            torque: 0.0,
        })
    }

    fn derivative(&self, x: &[f64; 3], demand: f64, reflex_in: f64, wheel: (f64, f64)) -> [f64; 3] {
        let p = &self.p;
        let (theta_c, omega_c) = wheel;
        let tm = (p.muscle_stiffness * (demand - x[0]) + p.reflex_stiffness * x[2])
            .clamp(-p.torque_limit, p.torque_limit);
        let td = p.grip_stiffness * (x[0] - theta_c) + p.grip_damping * (x[1] - omega_c);
        let rd = if p.activation_time > 0.0 {
            (reflex_in - x[2]) / p.activation_time
        } else {
            0.0
        };
        [x[1], (tm - p.damping * x[1] - td) / p.inertia, rd]
    }

    /// One sample: the demand θdem, the wheel at θc turning at θ̇c. Returns the driver
    /// torque for the coming sample period (the grip's torque at its end).
    pub fn sample(&mut self, demand: f64, theta_c: f64, omega_c: f64) -> f64 {
        let mut x = self.state.unwrap_or([theta_c, omega_c, 0.0]);
        let reflex_in = self.reflex.push(demand - x[0]);
        if self.p.activation_time <= 0.0 {
            x[2] = reflex_in;
        }
        let h = self.ts / self.sub as f64;
        let wheel = |tau: f64| (theta_c + omega_c * tau, omega_c);
        for j in 0..self.sub {
            let tau = j as f64 * h;
            let add = |a: &[f64; 3], k: &[f64; 3], f: f64| {
                [a[0] + f * k[0], a[1] + f * k[1], a[2] + f * k[2]]
            };
            let k1 = self.derivative(&x, demand, reflex_in, wheel(tau));
            let k2 = self.derivative(
                &add(&x, &k1, h / 2.0),
                demand,
                reflex_in,
                wheel(tau + h / 2.0),
            );
            let k3 = self.derivative(
                &add(&x, &k2, h / 2.0),
                demand,
                reflex_in,
                wheel(tau + h / 2.0),
            );
            let k4 = self.derivative(&add(&x, &k3, h), demand, reflex_in, wheel(tau + h));
            for i in 0..3 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        self.state = Some(x);
        let (theta_end, _) = wheel(self.ts);
        self.torque =
            self.p.grip_stiffness * (x[0] - theta_end) + self.p.grip_damping * (x[1] - omega_c);
        self.torque
    }


    pub fn save(&self, out: &mut Vec<f64>) {
        let x = self.state.unwrap_or([f64::NAN; 3]);
        out.extend_from_slice(&x);
        out.push(self.torque);
        self.reflex.save(out);
    }

    pub fn restore(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        let x: [f64; 3] = saved.array()?;
        self.state = (!x[0].is_nan()).then_some(x);
        self.torque = saved.value()?;
        self.reflex.restore(saved)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    type C = (f64, f64);
    fn mul(a: C, b: C) -> C {
        (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
    }
    fn div(a: C, b: C) -> C {
        let d = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
    }
    fn add(a: C, b: C) -> C {
        (a.0 + b.0, a.1 + b.1)
    }

    fn settings() -> ArmSettings {
        ArmSettings {
            muscle_stiffness: 30.0,
            reflex_stiffness: 40.0,
            reflex_delay: 0.04,
            activation_time: 0.03,
            inertia: 0.1,
            damping: 1.5,
            grip_stiffness: 300.0,
            grip_damping: 3.0,
            torque_limit: 1e3,
        }
    }

    /// Td/θdem = G·M / (Ja s² + Ba s + M + G) at s = jω (the module's transfer function).
    fn transfer(p: &ArmSettings, w: f64) -> C {
        let (c, s) = ((w * p.reflex_delay).cos(), (w * p.reflex_delay).sin());
        let reflex = div(
            (p.reflex_stiffness * c, -p.reflex_stiffness * s),
            (1.0, w * p.activation_time),
        );
        let m = add((p.muscle_stiffness, 0.0), reflex);
        let g = (p.grip_stiffness, p.grip_damping * w);
        let arm = (-p.inertia * w * w, p.damping * w);
        div(mul(g, m), add(add(arm, m), g))
    }

    /// A sine demand at several frequencies, the wheel held at 0: amplitude and phase of
    /// the torque's fundamental against the transfer function (with the zero-order hold of
    /// the demand, (1 − e^{−jωT})/(jωT)), sampled at 1 ms.
    #[test]
    fn the_arm_follows_its_transfer_function() {
        let ts = 1e-3;
        let p = settings();
        for f in [0.2, 0.5, 1.0, 2.0, 4.0] {
            let w = 2.0 * PI * f;
            let mut arm = Arm::new(p, ts).unwrap();
            let periods = 6.0;
            let n = (periods / f / ts).round() as usize;
            let (mut re, mut im) = (0.0, 0.0);
            // settle for 3 s, then project the torque over whole periods
            let settle = (3.0 / ts) as usize;
            for k in 0..settle + n {
                let t = k as f64 * ts;
                let td = arm.sample((w * t).sin(), 0.0, 0.0);
                if k >= settle {
                    // the torque at the end of the sample, t + T
                    let te = t + ts;
                    re += td * (w * te).sin();
                    im += td * (w * te).cos();
                }
            }
            let got = (2.0 * re / n as f64, 2.0 * im / n as f64);
            let zoh = div((1.0 - (w * ts).cos(), (w * ts).sin()), (0.0, w * ts));
            let want = mul(transfer(&p, w), zoh);
            let (ga, wa) = (got.0.hypot(got.1), want.0.hypot(want.1));
            let phase = (got.1.atan2(got.0) - want.1.atan2(want.0) + PI).rem_euclid(2.0 * PI) - PI;
            assert!((ga / wa - 1.0).abs() < 0.01, "{f} Hz: |Td| {ga} vs {wa}");
            assert!(phase.abs() < 0.01, "{f} Hz: phase off by {phase} rad");
        }
    }

    #[test]
    fn a_held_demand_settles_at_the_series_stiffness_and_the_limit_caps_it() {
        let p = settings();
        let mut arm = Arm::new(p, 0.01).unwrap();
        let mut td = 0.0;
        for _ in 0..500 {
            td = arm.sample(0.1, 0.0, 0.0);
        }
        // Km + Kr = 70 in series with Kg = 300
        let want = 0.1 * 70.0 * 300.0 / 370.0;
        assert!((td - want).abs() < 1e-9, "{td} vs {want}");
        assert!((p.static_stiffness() - 70.0 * 300.0 / 370.0).abs() < 1e-12);
        let mut weak = Arm::new(
            ArmSettings {
                torque_limit: 3.0,
                ..p
            },
            0.01,
        )
        .unwrap();
        for _ in 0..500 {
            td = weak.sample(1.0, 0.0, 0.0);
        }
        assert!((td - 3.0).abs() < 1e-9, "{td}");
    }

    /// The reflex acts round(τr/T) samples late: with no intrinsic stiffness and no
    /// activation lag, the muscles pull only once the stretch has come through.
    #[test]
    fn the_reflex_comes_after_its_delay() {
        let p = ArmSettings {
            muscle_stiffness: 0.0,
            activation_time: 0.0,
            reflex_delay: 0.04,
            ..settings()
        };
        let mut arm = Arm::new(p, 0.01).unwrap();
        for k in 0..4 {
            assert_eq!(arm.sample(0.1, 0.0, 0.0), 0.0, "sample {k}");
        }
        assert!(arm.sample(0.1, 0.0, 0.0) > 0.0);
        let e = Arm::new(
            ArmSettings {
                reflex_delay: 0.6,
                ..p
            },
            0.001,
        )
        .unwrap_err();
        assert!(
            e.contains("reflexDelay = 0.6 s") && e.contains("armStep") && e.contains("at most 511"),
            "{e}"
        );
    }

    #[test]
    fn save_and_restore_continue_bit_for_bit() {
        let mut a = Arm::new(settings(), 0.01).unwrap();
        for k in 0..30 {
            a.sample((k as f64 * 0.1).sin(), 0.01 * k as f64, 0.1);
        }
        let mut s = Vec::new();
        a.save(&mut s);
        let next: Vec<f64> = (0..10)
            .map(|k| a.sample(0.2, 0.001 * k as f64, 0.0))
            .collect();
        let mut b = Arm::new(settings(), 0.01).unwrap();
        let mut saved = StateReader::new(&s);
        b.restore(&mut saved).unwrap();
        saved.finish().unwrap();
        let again: Vec<f64> = (0..10)
            .map(|k| b.sample(0.2, 0.001 * k as f64, 0.0))
            .collect();
        assert_eq!(next, again);
    }
}
