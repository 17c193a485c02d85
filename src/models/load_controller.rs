//! `LoadController`: the load-force loop of paper §V-A (DOMAIN.md §7.4). A PI on the rack
//! force error with feed-forward through the load-side force gain:
//!
//! `il = [Fr,ref + Kp·(Fr,ref − F̂r) + Ki·∫(Fr,ref − F̂r) dt] / G`, `G = dFr/dil`
//!
//! where G is EpsPlant's `loadForceGain` (negative: a positive load current pushes the rack
//! towards +ur, i.e. makes a negative rack force, DOMAIN.md §1.1). The current is limited
//! to ±`currentLimit`; the integrator stops while the output is saturated and the error
//! would drive it further (conditional integration, anti-windup). The controller samples
//! its inputs every `controllerStep` (paper: 1 ms) on its own grid and holds its output.

use super::units::*;
use super::{Config, Grid, Log, Model, ModelType, Severity, StepError, Var};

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
}

pub static MODEL_TYPE: ModelType = ModelType {
    name: "LoadController",
    description: "Load rack-force controller (Nehaoua et al. 2013, section V-A): PI on the reference minus the estimated rack force with feed-forward, current limit and anti-windup",
    variables: VARIABLES,
    default_experiment: (0.0, 12.0, 1e-3),
    documentation: "<p>il = [Fr,ref + Kp·e + Ki·∫e dt] / G with e = Fr,ref − F̂r and G = \
        loadForceGain (negative: a positive current makes a negative rack force). Limited \
        to ±currentLimit with conditional integration. Sampled every controllerStep.</p>",
    create,
    resources: &[],
};

pub struct LoadController {
    gain: f64,
    kp: f64,
    ki: f64,
    limit: f64,
    integral: f64,
    output: f64,
    error: f64,
    saturated: bool,
    grid: Grid,
}

fn create(cfg: &Config<'_>) -> Result<super::AnyModel, String> {
    Ok(LoadController::new(cfg.values)?.into())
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
            integral: 0.0,
            output: 0.0,
            error: 0.0,
            saturated: false,
            grid: Grid::new(v[Vr::ControllerStep as usize]),
        })
    }

    /// One controller sample.
    pub fn sample(&mut self, reference: f64, estimate: f64) -> f64 {
        let e = reference - estimate;
        let raw = (reference + self.kp * e + self.ki * self.integral) / self.gain;
        let out = raw.clamp(-self.limit, self.limit);
        self.saturated = out != raw;
        // integrate unless saturated with the error pushing further into the limit;
        // d(raw)/d(integral) has the sign of ki/gain
        let pushes_out = (raw - out) * (self.ki * e / self.gain) > 0.0;
        if !(self.saturated && pushes_out) {
            self.integral += e * self.grid.period;
        }
        self.error = e;
        self.output = out;
        out
    }
}

impl Model for LoadController {
    fn step(&mut self, v: &mut [f64], t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError> {
        let r = v[Vr::RackForceReference as usize];
        let e = v[Vr::RackForceEstimated as usize];
        let was = self.saturated;
        while self.grid.due(t, h) {
            self.sample(r, e);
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
    }

    fn save_state(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&[
            self.integral,
            self.output,
            self.error,
            f64::from(u8::from(self.saturated)),
        ]);
        out.extend_from_slice(&self.grid.save());
    }

    fn restore_state(&mut self, s: &[f64]) -> Result<(), String> {
        self.integral = s[0];
        self.output = s[1];
        self.error = s[2];
        self.saturated = s[3] != 0.0;
        self.grid.restore(&s[4..6]);
        Ok(())
    }

    fn state_len(&self) -> usize {
        6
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
