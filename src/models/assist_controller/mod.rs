//! `AssistController`: the EPS torque-control module of paper §II-6, the assistance law
//! under test. Every `controllerStep` on its own grid:
//!
//! `Ta = w · [s·B(F(T), u) − Kd·θ̇c − Kr·min(1, |u|/u_r)·θc]`, `ia = Ta / (Na·kt,a)`,
//!
//! limited to ±`currentLimit` and to `currentRateLimit`, where T is the input torque
//! (`torqueSource`: the torque sensor, as a production EPS, the Observer's driver-torque
//! estimate, or the torsion-bar torque of its state estimate), F the phase-lead filter
//! (1 + s/ωz)/(1 + s/ωp) (Tustin) that keeps the torsion-bar mode damped at a high boost, B the boost curve of `boostTable` (assist torque
//! at the pinion against input torque and vehicle speed u), s = `boostScale`, Kd the column
//! damping, Kr the active return (off by default), and w a smoothstep fade of
//! `assistFadeTime` that follows `assistEnabled` (from 0 at the start).
//!
//! With the torque sensor the assist closes a loop through the torsion bar: the assist
//! moves the pinion, which changes the twist the sensor reads. The driver-torque estimate
//! T̂d = Jc·θ̈c + βc·θ̇c + Tcc adds the column's inertial torque to that loop: boosted, it
//! feeds the column's acceleration back to the pinion (the loop is lost above a boost of
//! about ×0.2 in parking). The virtual torque sensor is the torsion-bar torque of the
//! Observer's state estimate, Kc·(θ̂c − ûr/rp): the sensor's own loop, seen through the
//! Observer's sampling and smoothing, without the inertial term.

pub mod boost;

use super::contract::units::*;
use super::contract::{Config, Grid, Log, Model, ModelType, Severity, StateReader, StepError, Var};
use boost::BoostCurve;

crate::declare_enum! {
    pub enum TorqueSource as TORQUE_SOURCE = "TorqueSource" {
        TorqueSensor = 1, "torqueSensor", "The measured torsion-bar torque (torsionBarTorqueMeasured), as a production EPS";
        DriverTorqueEstimate = 2, "driverTorqueEstimate", "The Observer's driver-torque estimate (driverTorqueEstimated)";
        TorsionBarTorqueEstimate = 3, "torsionBarTorqueEstimate", "A virtual torque sensor: the torsion-bar torque of the Observer's state estimate (torsionBarTorqueEstimated), free of the column's inertial torque";
    }
}

const NONE: &[&str] = &[];

crate::declare_variables! {
    Time = Var::time(),
    TorsionBarTorqueMeasured = Var::input("torsionBarTorqueMeasured", 0.0, "Torque-sensor reading Tcc (HardwareAdapter), positive turning +steeringWheelAngle").unit(&N_M),
    DriverTorqueEstimated = Var::input("driverTorqueEstimated", 0.0, "Driver-torque estimate T̂d (Observer)").unit(&N_M),
    SteeringWheelSpeedMeasured = Var::input("steeringWheelSpeedMeasured", 0.0, "Steering-wheel speed θ̇c (HardwareAdapter), for the damping").unit(&RAD_PER_S).display("deg/s"),
    SteeringWheelAngleMeasured = Var::input("steeringWheelAngleMeasured", 0.0, "Steering-wheel angle θc (HardwareAdapter), for the active return").unit(&RAD).display("deg"),
    LongitudinalSpeed = Var::input("longitudinalSpeed", 0.0, "Vehicle speed u (Vehicle; 0 in parking), selects the boost curve's column").unit(&M_PER_S).display("km/h"),
    AssistEnabled = Var::bool_input("assistEnabled", true, "Assist on; switching fades the assist in or out over assistFadeTime"),
    AssistCurrentReference = Var::output("assistCurrentReference", "Assist-motor current reference ia (to HardwareAdapter, or EpsPlant's assistCurrent)").unit(&A).depends_on(NONE),
    AssistTorque = Var::output("assistTorque", "Assist torque at the pinion the current stands for, Na·kt,a·ia").unit(&N_M).depends_on(NONE),
    BoostInputTorque = Var::output("boostInputTorque", "The input torque after the compensation filter, F(T), at the last sample").unit(&N_M).depends_on(NONE),
    AssistWeight = Var::output("assistWeight", "Fade weight w in [0, 1]").depends_on(NONE),
    AssistCurrentLimited = Var::bool_output("assistCurrentLimited", "True while the current or its rate is at its limit"),
    TorqueSourceParameter = Var::enum_parameter("torqueSource", &TORQUE_SOURCE, 1, "The torque the boost curve acts on"),
    BoostTable = Var::string_parameter("boostTable", "assist/boost_curve.csv", "CSV of the boost curve: a line 'label, speeds...' (m/s), then rows 'inputTorque, assist at each speed' (N·m, assist at the pinion), input from 0 increasing, assist non-decreasing; relative to the FMU's resources folder, or absolute"),
    BoostScale = Var::parameter("boostScale", 1.0, "Factor s on the boost curve (compare laws without editing the table)").range(0.0, 10.0),
    CompensationFilter = Var::bool_parameter("compensationFilter", true, "Phase-lead filter on the torque channel (off: the boost curve on the raw torque)"),
    LeadZeroFrequency = Var::parameter("leadZeroFrequency", 15.0, "Zero of the lead filter fz (ωz = 2π·fz)").unit(&HZ).range(0.01, 1e4),
    LeadPoleFrequency = Var::parameter("leadPoleFrequency", 60.0, "Pole of the lead filter fp > fz, below the controller's Nyquist frequency").unit(&HZ).range(0.01, 1e4),
    DampingGain = Var::parameter("dampingGain", 0.1, "Kd: assist torque taken off per unit of steering-wheel speed").unit(&N_M_S_PER_RAD).range(0.0, 100.0),
    ActiveReturnGain = Var::parameter("activeReturnGain", 0.0, "Kr: assist torque towards the centre per unit of steering-wheel angle at speed; 0: off").unit(&N_M_PER_RAD).range(0.0, 1e3),
    ActiveReturnSpeed = Var::parameter("activeReturnSpeed", 5.0, "u_r: speed from which the active return acts in full (linear from standstill)").unit(&M_PER_S).display("km/h").range(1e-3, 100.0),
    AssistGearRatio = Var::parameter("assistGearRatio", 15.93369, "Na: assist motor to pinion ratio (EpsPlant's)").range(0.1, 1000.0),
    AssistMotorTorqueConstant = Var::parameter("assistMotorTorqueConstant", 0.05, "kt,a of the assist motor (EpsPlant's)").unit(&N_M_PER_A).range(1e-6, 10.0),
    CurrentLimit = Var::parameter("currentLimit", 30.0, "|ia| limit (the rig's AssistCurrentCommand range is ±30 A)").unit(&A).range(1e-3, 1e3),
    CurrentRateLimit = Var::parameter("currentRateLimit", 20000.0, "|dia/dt| limit").unit(&A_PER_S).range(1e-3, 1e9),
    AssistFadeTime = Var::parameter("assistFadeTime", 0.5, "Time of the fade in or out (smoothstep); 0: immediate").unit(&S).range(0.0, 100.0),
    ControllerStep = Var::parameter("controllerStep", 1e-3, "Sample period of the controller").unit(&S).display("ms").range(1e-5, 1.0),
    // declared after the others, so that their value references stay
    TorsionBarTorqueEstimated = Var::input("torsionBarTorqueEstimated", 0.0, "Virtual torque sensor Kc·(θ̂c − ûr/rp) (Observer), for torqueSource = torsionBarTorqueEstimate").unit(&N_M),
}

pub static MODEL_TYPE: ModelType = ModelType {
    name: "AssistController",
    description: "EPS assistance law (Nehaoua et al. 2013, section II-6): speed-dependent boost curve on the torque sensor, the observer's driver-torque estimate or its torsion-bar torque estimate (a virtual torque sensor), phase-lead compensation, damping, active return, current and rate limits",
    variables: VARIABLES,
    default_experiment: (0.0, 12.0, 1e-3),
    documentation: "<p>Ta = w·[s·B(F(T), u) − Kd·θ̇c − Kr·min(1, |u|/u_r)·θc] at the pinion, \
        ia = Ta/(Na·kt,a), limited to ±currentLimit and currentRateLimit. T: \
        torsionBarTorqueMeasured, driverTorqueEstimated or torsionBarTorqueEstimated \
        (torqueSource); F: phase lead \
        (1 + s/ωz)/(1 + s/ωp), Tustin at controllerStep (compensationFilter); B: the boost \
        curve of boostTable, odd in T, bilinear, held outside the table; w: smoothstep fade \
        over assistFadeTime following assistEnabled, from 0 at the start. Sampled every \
        controllerStep; the output is held between samples.</p>",
    // the default boostTable is a file of the resources folder; the linear boost (G = 1)
    // is the assisted rigs' `linear` set's
    defaults_need_resources: true,
    resources: &[
        (
            "assist/boost_curve.csv",
            include_bytes!("../../../resources/assist/boost_curve.csv"),
        ),
        (
            "assist/linear_boost.csv",
            include_bytes!("../../../resources/assist/linear_boost.csv"),
        ),
    ],
};

/// The phase-lead filter (1 + s/ωz)/(1 + s/ωp) by the bilinear (Tustin) transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lead {
    b0: f64,
    b1: f64,
    a1: f64,
    u: f64,
    y: f64,
    started: bool,
}

impl Lead {
    pub fn new(zero_hz: f64, pole_hz: f64, period: f64) -> Lead {
        let a = 2.0 / period;
        let (wz, wp) = (
            2.0 * std::f64::consts::PI * zero_hz,
            2.0 * std::f64::consts::PI * pole_hz,
        );
        let d = 1.0 + a / wp;
        Lead {
            b0: (1.0 + a / wz) / d,
            b1: (1.0 - a / wz) / d,
            a1: (1.0 - a / wp) / d,
            u: 0.0,
            y: 0.0,
            started: false,
        }
    }

    /// One sample. The first starts the filter at rest on its input (no kick).
    pub fn apply(&mut self, u: f64) -> f64 {
        if !self.started {
            self.started = true;
            self.u = u;
            self.y = u;
        }
        let y = self.b0 * u + self.b1 * self.u - self.a1 * self.y;
        self.u = u;
        self.y = y;
        y
    }
}

pub struct AssistController {
    curve: BoostCurve,
    source: TorqueSource,
    scale: f64,
    lead: Option<Lead>,
    damping: f64,
    return_gain: f64,
    return_speed: f64,
    /// Pinion torque per ampere, Na·kt,a.
    torque_per_amp: f64,
    limit: f64,
    max_change: f64,
    fade_per_sample: f64,
    /// The fade's linear progress in [0, 1]; the weight is its smoothstep.
    fade: f64,
    input: f64,
    output: f64,
    limited: bool,
    grid: Grid,
}

/// Builds an instance from validated parameters (the `models!` list calls this).
pub fn create(cfg: &Config<'_>) -> Result<AssistController, String> {
    AssistController::new(cfg)
}

impl AssistController {
    pub fn new(cfg: &Config<'_>) -> Result<AssistController, String> {
        let v = cfg.values;
        let name = &cfg.strings[Vr::BoostTable as usize];
        if name.is_empty() {
            return Err("boostTable is empty: it names the boost curve's CSV file".into());
        }
        let path = cfg.resource_path("boostTable", name)?;
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("boost table {}: cannot read: {e}", path.display()))?;
        let curve = BoostCurve::parse(&path.display().to_string(), &text)?;
        Self::with_curve(v, curve)
    }

    /// The controller on a parsed curve, with the parameter values `v`.
    pub fn with_curve(v: &[f64], curve: BoostCurve) -> Result<AssistController, String> {
        let source = TorqueSource::from_value(
            Vr::TorqueSourceParameter.name(),
            v[Vr::TorqueSourceParameter as usize],
        )?;
        let period = v[Vr::ControllerStep as usize];
        let (fz, fp) = (
            v[Vr::LeadZeroFrequency as usize],
            v[Vr::LeadPoleFrequency as usize],
        );
        let filter = v[Vr::CompensationFilter as usize] != 0.0;
        if filter && !(fz < fp && fp < 0.5 / period) {
            return Err(format!(
                "leadZeroFrequency = {fz} Hz and leadPoleFrequency = {fp} Hz: a lead filter needs fz < fp < {} Hz (the Nyquist frequency of controllerStep = {period} s)",
                0.5 / period
            ));
        }
        let fade_time = v[Vr::AssistFadeTime as usize];
        Ok(AssistController {
            curve,
            source,
            scale: v[Vr::BoostScale as usize],
            lead: filter.then(|| Lead::new(fz, fp, period)),
            damping: v[Vr::DampingGain as usize],
            return_gain: v[Vr::ActiveReturnGain as usize],
            return_speed: v[Vr::ActiveReturnSpeed as usize],
            torque_per_amp: v[Vr::AssistGearRatio as usize]
                * v[Vr::AssistMotorTorqueConstant as usize],
            limit: v[Vr::CurrentLimit as usize],
            max_change: v[Vr::CurrentRateLimit as usize] * period,
            fade_per_sample: if fade_time > 0.0 {
                period / fade_time
            } else {
                1.0
            },
            fade: 0.0,
            input: 0.0,
            output: 0.0,
            limited: false,
            grid: Grid::new(period),
        })
    }

    /// One controller sample from the inputs in `v`; returns the current reference.
    pub fn sample(&mut self, v: &[f64]) -> f64 {
        let raw = match self.source {
            TorqueSource::TorqueSensor => v[Vr::TorsionBarTorqueMeasured as usize],
            TorqueSource::DriverTorqueEstimate => v[Vr::DriverTorqueEstimated as usize],
            TorqueSource::TorsionBarTorqueEstimate => v[Vr::TorsionBarTorqueEstimated as usize],
        };
        self.input = match &mut self.lead {
            Some(f) => f.apply(raw),
            None => raw,
        };
        let speed = v[Vr::LongitudinalSpeed as usize];
        let ret = self.return_gain * (speed.abs() / self.return_speed).min(1.0);
        let torque = self.scale * self.curve.at(self.input, speed)
            - self.damping * v[Vr::SteeringWheelSpeedMeasured as usize]
            - ret * v[Vr::SteeringWheelAngleMeasured as usize];
        let target = if v[Vr::AssistEnabled as usize] != 0.0 {
            1.0
        } else {
            0.0
        };
        self.fade += (target - self.fade).clamp(-self.fade_per_sample, self.fade_per_sample);
        let wanted = super::contract::smoothstep(self.fade) * torque / self.torque_per_amp;
        let bounded = wanted.clamp(-self.limit, self.limit);
        let out = bounded.clamp(self.output - self.max_change, self.output + self.max_change);
        self.limited = out != wanted;
        self.output = out;
        out
    }
}

impl Model for AssistController {
    fn step(&mut self, v: &mut [f64], t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError> {
        let was = self.limited;
        while self.grid.due(t, h) {
            self.sample(v);
            self.grid.k += 1;
        }
        if self.limited && !was && self.output.abs() >= self.limit {
            log.log(
                Severity::Info,
                format_args!(
                    "assistCurrentReference at its limit ±{} A at t = {} s (input torque {} N·m)",
                    self.limit,
                    t + h,
                    self.input
                ),
            );
        }
        self.update_outputs(v);
        Ok(())
    }

    fn update_outputs(&self, v: &mut [f64]) {
        v[Vr::AssistCurrentReference as usize] = self.output;
        v[Vr::AssistTorque as usize] = self.output * self.torque_per_amp;
        v[Vr::BoostInputTorque as usize] = self.input;
        v[Vr::AssistWeight as usize] = super::contract::smoothstep(self.fade);
        v[Vr::AssistCurrentLimited as usize] = if self.limited { 1.0 } else { 0.0 };
    }

    fn save_state(&self, out: &mut Vec<f64>) {
        let (u, y, started) = self
            .lead
            .map_or((0.0, 0.0, false), |l| (l.u, l.y, l.started));
        out.extend_from_slice(&[
            u,
            y,
            f64::from(u8::from(started)),
            self.fade,
            self.input,
            self.output,
            f64::from(u8::from(self.limited)),
        ]);
        out.extend_from_slice(&self.grid.save());
    }

    fn restore_state(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        // the lead filter's values are saved (as zeros) also when it is off
        // finite, as a run leaves them: a NaN would reach the boost curve (found by fuzz/,
        // state target)
        let [u, y] = saved.finite("the lead filter's input and output")?;
        let started = saved.flag()?;
        if let Some(lead) = &mut self.lead {
            (lead.u, lead.y, lead.started) = (u, y, started);
        }
        [self.fade, self.input, self.output] = saved.finite("the fade, the input torque and the current")?;
        self.limited = saved.flag()?;
        self.grid.restore(saved)
    }
}

#[cfg(test)]
mod tests;
