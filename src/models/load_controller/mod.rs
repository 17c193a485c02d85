//! `LoadController`: the load-force loop of paper §V-A (DOMAIN.md §7.4). A PI on the rack
//! force error with feed-forward through the load-side force gain:
//!
//! `il = [Fr,ref − m̂l·âr − b̂l·v̂r + Kp·(Fr,ref − F̂r) + Ki·∫(Fr,ref − F̂r) dt] / G`, `G = dFr/dil`
//!
//! where G is EpsPlant's `loadForceGain` (negative: a positive load current pushes the rack
//! towards +ur, i.e. makes a negative rack force, DOMAIN.md §1.1). The screw side of eq
//! (22) adds the load side's inertia and damping to the rack force,
//! `Fr = ml·ür + bl·u̇r + G·il`; the optional compensation (`inertiaCompensation` m̂l,
//! `dampingCompensation` b̂l, both 0 by default) takes them out with the observer's rack
//! speed v̂r and its filtered derivative âr, so that at speed the rack does not carry the
//! ball screw, belt and load motor (about 2400 kg at the rack). The current is limited
//! to ±`currentLimit`; the integrator stops while the output is saturated and the error
//! would drive it further (conditional integration, anti-windup). The controller samples
//! its inputs every `controllerStep` (paper: 1 ms) on its own grid and holds its output.

use super::contract::units::*;
use super::contract::{Config, Grid, Log, Model, ModelType, Severity, StateReader, StepError, Var};

const NONE: &[&str] = &[];

crate::declare_variables! {
    Time = Var::time(),
    RackForceReference = Var::input("rackForceReference", 0.0, "Reference rack force Fr,ref (FrontAssembly), positive resisting +rackPosition").unit(&N).display("kN"),
    RackForceEstimated = Var::input("rackForceEstimated", 0.0, "Estimated rack force F̂r (Observer)").unit(&N).display("kN"),
    LoadCurrentReference = Var::output("loadCurrentReference", "Load-motor current reference il").unit(&A).depends_on(NONE),
    ForceError = Var::output("forceError", "Rack force error Fr,ref − F̂r at the last sample").unit(&N).depends_on(NONE),
    CurrentSaturated = Var::bool_output("currentSaturated", "True while the current reference is at its limit"),
    LoadForceGain = Var::parameter("loadForceGain", -2714.336, "Quasi-static rack force per load current G = dFr/dil (EpsPlant's loadForceGain: −2πη·Nl·kt,l/p)").unit(&N_PER_A).range(-1e6, 1e6),
    ProportionalGain = Var::parameter("proportionalGain", 0.1, "Kp of the PI on the force error (the loop closes through the observer's estimate, which limits its bandwidth)").range(0.0, 1e3),
    IntegralGain = Var::parameter("integralGain", 2.0, "Ki of the PI on the force error").unit(&PER_S).range(0.0, 1e5),
    CurrentLimit = Var::parameter("currentLimit", 10.0, "|il| limit of the load motor's current").unit(&A).range(1e-3, 1e3),
    ControllerStep = Var::parameter("controllerStep", 1e-3, "Sample period of the controller (paper: 1 ms)").unit(&S).display("ms").range(1e-5, 1.0),
    RackSpeedEstimated = Var::input("rackSpeedEstimated", 0.0, "Estimated rack speed v̂r (Observer), for the load-side compensation").unit(&M_PER_S),
    InertiaCompensation = Var::parameter("inertiaCompensation", 0.0, "m̂l: load-side inertia at the rack taken out of the force, (2π/p)²·η·(Js + Nl²·Jl) for all of it (EpsPlant's loadSideMass); 0: none").unit(&KG).range(0.0, 1e5),
    DampingCompensation = Var::parameter("dampingCompensation", 0.0, "b̂l: load-side damping at the rack taken out of the force, (2π/p)²·η·(βs + Nl²·βl) for all of it (EpsPlant's loadSideDamping); 0: none").unit(&N_S_PER_M).range(0.0, 1e6),
    AccelerationFilterTime = Var::parameter("accelerationFilterTime", 0.02, "Time constant of the first-order filter on the difference of rackSpeedEstimated that gives âr").unit(&S).display("ms").range(1e-4, 10.0),
    EstimateFadeIn = Var::parameter("estimateFadeIn", 0.0, "The terms that use the observer's estimates (the PI's error, the compensation) are faded in over this time from the start (smoothstep), so that the observer's start-up transient does not drive the load motor; 0: from the first sample").unit(&S).range(0.0, 100.0),
    CompensationForce = Var::output("compensationForce", "m̂l·âr + b̂l·v̂r at the last sample (subtracted from the feed-forward)").unit(&N).depends_on(NONE),
}

pub static MODEL_TYPE: ModelType = ModelType {
    name: "LoadController",
    description: "Load rack-force controller (Nehaoua et al. 2013, section V-A): PI on the reference minus the estimated rack force with feed-forward, current limit and anti-windup",
    variables: VARIABLES,
    default_experiment: (0.0, 12.0, 1e-3),
    documentation: "<p>il = [Fr,ref − m̂l·âr − b̂l·v̂r + Kp·e + Ki·∫e dt] / G with e = \
        Fr,ref − F̂r and G = loadForceGain (negative: a positive current makes a negative \
        rack force). m̂l = inertiaCompensation and b̂l = dampingCompensation (default 0) \
        take the load side's inertia and damping (EpsPlant's loadSideMass, \
        loadSideDamping) out of the rack force, with v̂r = rackSpeedEstimated and âr its \
        difference filtered over accelerationFilterTime. The terms that use the estimates \
        fade in over estimateFadeIn. Limited to ±currentLimit with conditional \
        integration. Sampled every controllerStep.</p>",
    defaults_need_resources: false,
    resources: &[],
};

pub struct LoadController {
    gain: f64,
    kp: f64,
    ki: f64,
    limit: f64,
    inertia: f64,
    damping: f64,
    /// Filter coefficient T/(τ + T) of the acceleration estimate.
    alpha: f64,
    /// Samples over which the estimate terms fade in (0: none).
    fade_samples: f64,
    speed: f64,
    accel: f64,
    compensation: f64,
    integral: f64,
    output: f64,
    error: f64,
    saturated: bool,
    grid: Grid,
}

/// Builds an instance from validated parameters (the `models!` list calls this).
pub fn create(cfg: &Config<'_>) -> Result<LoadController, String> {
    LoadController::new(cfg.values)
}

impl LoadController {
    pub fn new(v: &[f64]) -> Result<LoadController, String> {
        let gain = v[Vr::LoadForceGain as usize];
        if gain.abs() < 1e-9 {
            return Err(format!("loadForceGain = {gain} N/A: it must not be 0"));
        }
        Ok(LoadController {
            gain,
            kp: v[Vr::ProportionalGain as usize],
            ki: v[Vr::IntegralGain as usize],
            limit: v[Vr::CurrentLimit as usize],
            inertia: v[Vr::InertiaCompensation as usize],
            damping: v[Vr::DampingCompensation as usize],
            alpha: {
                let t = v[Vr::ControllerStep as usize];
                t / (v[Vr::AccelerationFilterTime as usize] + t)
            },
            fade_samples: v[Vr::EstimateFadeIn as usize] / v[Vr::ControllerStep as usize],
            speed: 0.0,
            accel: 0.0,
            compensation: 0.0,
            integral: 0.0,
            output: 0.0,
            error: 0.0,
            saturated: false,
            grid: Grid::new(v[Vr::ControllerStep as usize]),
        })
    }

    /// One controller sample.
    pub fn sample(&mut self, reference: f64, estimate: f64) -> f64 {
        self.sample_with_speed(reference, estimate, self.speed)
    }

    /// One controller sample with the rack speed estimate for the load-side compensation.
    pub fn sample_with_speed(&mut self, reference: f64, estimate: f64, speed: f64) -> f64 {
        let period = self.grid.period;
        self.accel += self.alpha * ((speed - self.speed) / period - self.accel);
        self.speed = speed;
        let w = if self.fade_samples > 0.0 {
            super::contract::smoothstep(self.grid.k as f64 / self.fade_samples)
        } else {
            1.0
        };
        self.compensation = w * (self.inertia * self.accel + self.damping * speed);
        let raw_error = reference - estimate;
        let e = w * raw_error;
        let raw =
            (reference - self.compensation + self.kp * e + self.ki * self.integral) / self.gain;
        let out = raw.clamp(-self.limit, self.limit);
        self.saturated = out != raw;
        // integrate unless saturated with the error pushing further into the limit;
        // d(raw)/d(integral) has the sign of ki/gain
        let pushes_out = (raw - out) * (self.ki * e / self.gain) > 0.0;
        if !(self.saturated && pushes_out) {
            self.integral += e * self.grid.period;
        }
        self.error = raw_error;
        self.output = out;
        out
    }
}

impl Model for LoadController {
    fn step(&mut self, v: &mut [f64], t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError> {
        let r = v[Vr::RackForceReference as usize];
        let e = v[Vr::RackForceEstimated as usize];
        let speed = v[Vr::RackSpeedEstimated as usize];
        let was = self.saturated;
        while self.grid.due(t, h) {
            self.sample_with_speed(r, e, speed);
            self.grid.k += 1;
        }
        if self.saturated && !was {
            log.log(
                Severity::Warning,
                format_args!(
                    "loadCurrentReference saturated at ±{} A at t = {} s (force error {} N)",
                    self.limit,
                    t + h,
                    self.error
                ),
            );
        }
        self.update_outputs(v);
        Ok(())
    }

    fn update_outputs(&self, v: &mut [f64]) {
        v[Vr::LoadCurrentReference as usize] = self.output;
        v[Vr::ForceError as usize] = self.error;
        v[Vr::CurrentSaturated as usize] = if self.saturated { 1.0 } else { 0.0 };
        v[Vr::CompensationForce as usize] = self.compensation;
    }

    fn save_state(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&[
            self.integral,
            self.output,
            self.error,
            f64::from(u8::from(self.saturated)),
            self.speed,
            self.accel,
            self.compensation,
        ]);
        out.extend_from_slice(&self.grid.save());
    }

    fn restore_state(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        [self.integral, self.output, self.error] = saved.array()?;
        self.saturated = saved.flag()?;
        [self.speed, self.accel, self.compensation] = saved.array()?;
        self.grid.restore(saved)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controller() -> LoadController {
        LoadController::new(&MODEL_TYPE.start_values()).unwrap()
    }

    #[test]
    fn feed_forward_has_the_sign_of_domain_1_1() {
        let mut c = controller();
        // no error: il = Fr,ref / G; 1 kN of resisting force needs a negative current
        let il = c.sample(1000.0, 1000.0);
        assert!((il - 1000.0 / -2714.336).abs() < 1e-12);
        assert!(il < 0.0);
    }

    #[test]
    fn integral_removes_a_steady_error_on_a_static_plant() {
        // plant: Fr = G·il·0.8 (a 20 % weaker motor than assumed)
        let mut c = controller();
        let mut fr = 0.0;
        for _ in 0..20_000 {
            let il = c.sample(2000.0, fr);
            fr = -2714.336 * 0.8 * il;
        }
        assert!((fr - 2000.0).abs() < 1e-6 * 2000.0, "{fr}");
    }

    /// One sample per 1 ms step when the master accumulates its time (t += h), as fmpy
    /// and most masters do: a 1e-9·T tolerance sampled twice at step 7983 and not at all
    /// at step 8007 (measured).
    #[test]
    fn one_sample_per_period_with_an_accumulated_master_time() {
        let mut c = controller();
        let mut v = MODEL_TYPE.start_values();
        let mut log = Quiet;
        let mut t = 0.0;
        for step in 0..24_000u64 {
            v[Vr::RackForceReference as usize] = 1.0;
            c.step(&mut v, t, 1e-3, &mut log).unwrap();
            assert_eq!(c.grid.k, step + 1, "step {step} at t = {t}");
            t += 1e-3;
        }
    }

    /// With the compensation, a rack that moves as a ramp in speed (constant acceleration a)
    /// is loaded by the current that makes Fr = ml·a + bl·v + G·il equal the reference: the
    /// feed-forward takes ml·a + bl·v out once the filter has settled.
    #[test]
    fn load_side_compensation_cancels_inertia_and_damping() {
        let mut v = MODEL_TYPE.start_values();
        let (ml, bl, a) = (2131.8, 14212.0, 0.3);
        v[Vr::InertiaCompensation as usize] = ml;
        v[Vr::DampingCompensation as usize] = bl;
        v[Vr::ProportionalGain as usize] = 0.0;
        v[Vr::IntegralGain as usize] = 0.0;
        let mut c = LoadController::new(&v).unwrap();
        let g = v[Vr::LoadForceGain as usize];
        let (mut fr, mut speed) = (0.0, 0.0);
        for k in 0..2000 {
            speed = a * 1e-3 * k as f64;
            let il = c.sample_with_speed(500.0, fr, speed);
            fr = ml * a + bl * speed + g * il;
        }
        assert!((fr - 500.0).abs() < 1e-6 * 500.0, "{fr}");
        assert!((c.compensation - (ml * a + bl * speed)).abs() < 1e-9 * c.compensation);
        // without it the same rack carries the load side
        let mut plain = controller();
        let il = plain.sample_with_speed(500.0, 500.0, speed);
        assert!((ml * a + bl * speed + g * il - 500.0 - (ml * a + bl * speed)).abs() < 1e-9);
    }

    struct Quiet;
    impl Log for Quiet {
        fn log(&mut self, _: Severity, _: std::fmt::Arguments<'_>) {}
    }

    #[test]
    fn saturation_does_not_wind_up() {
        let mut c = controller();
        for _ in 0..5000 {
            let il = c.sample(1e6, 0.0);
            assert!(il.abs() <= 10.0);
        }
        assert!(c.saturated);
        let frozen = c.integral;
        // back in range, the output leaves the limit at once
        let il = c.sample(1000.0, 1000.0);
        assert!(il.abs() < 10.0, "{il}");
        // at most the first sample integrated before the limit was hit
        assert!(frozen.abs() <= 1e6 * 1e-3, "{frozen}");
    }
}
