//! `Driver`: the driver torque on the steering wheel (paper §V-B, V-C; DOMAIN.md §4.2, §5.2).
//!
//! Mode `angleTracking` (the parking manoeuvre): an arm impedance holding the wheel,
//! `Td = K·(θref − θc) + B·(θ̇ref − θ̇c)`, with θref a sine (default ±1.5 turns, 12 s,
//! DOMAIN.md §7.2) or a table of (time, angle) read from a CSV file. The inputs are the
//! true wheel angle and speed (the driver holds the real wheel), with direct feedthrough.
//!
//! The sampled loop matters: with the driver sampled every T the damping term is stable
//! only for `B·T/Jc < 2`; the default B = 4 N·m·s/rad is stable at the paper's 10 ms with
//! Jc = 0.04 kg·m² (DOMAIN.md's 8 N·m·s/rad assumed 1 ms).
//!
//! Mode `pathFollowing` (the cornering manoeuvre, §V-C): the two-point visual driver of
//! DOMAIN.md §5.2 on a track read from a CSV file ([`path`], [`track`]), with the
//! vehicle's position, heading and speed as inputs; its torque passes a neuromuscular lag,
//! so it has no direct feedthrough. Its gains are torques per angle: they fit one steering
//! gain, and a boost of slope G multiplies that gain by 1 + G.
//!
//! Mode `pathFollowingNeuromuscular`: a preview path controller ([`preview`]) decides the
//! steering-wheel angle, a neuromuscular arm ([`arm`]) produces the torque that turns the
//! wheel there ([`neuromuscular`]); nothing in it depends on the steering's torque gain, so
//! one parameter set holds under any assistance law. The arm holds the wheel and is sampled
//! every `armStep` (1 ms): step the Driver at that rate.

pub mod arm;
mod csv;
pub mod delay;
pub mod neuromuscular;
pub mod path;
pub mod preview;
pub mod track;

use std::f64::consts::PI;

use super::contract::units::*;
use super::contract::{Config, Grid, Log, Model, ModelType, Severity, StateReader, StepError, Var};

crate::declare_enum! {
    pub enum DriverMode as DRIVER_MODE = "DriverMode" {
        AngleTracking = 1, "angleTracking", "Track a steering-wheel angle reference with an arm impedance (parking manoeuvre)";
        PathFollowing = 2, "pathFollowing", "Follow the track of trackFile with the two-point visual driver (cornering manoeuvre)";
        PathFollowingNeuromuscular = 3, "pathFollowingNeuromuscular", "Follow the track of trackFile with a preview path controller giving a steering-wheel angle demand to a neuromuscular arm (the same parameters under any assistance law)";
    }
}

crate::declare_enum! {
    pub enum ReferenceProfile as REFERENCE_PROFILE = "ReferenceProfile" {
        Sine = 1, "sine", "θref = referenceAmplitude·sin(2π t / referencePeriod)";
        Table = 2, "table", "θref interpolated linearly in the CSV file referenceTable (time [s], angle [rad])";
    }
}

const FEEDTHROUGH: &[&str] = &["steeringWheelAngle", "steeringWheelSpeed"];
const NONE: &[&str] = &[];

crate::declare_variables! {
    Time = Var::time(),
    SteeringWheelAngle = Var::input("steeringWheelAngle", 0.0, "True steering-wheel angle θc (the wheel the driver holds)").unit(&RAD).display("deg"),
    SteeringWheelSpeed = Var::input("steeringWheelSpeed", 0.0, "True steering-wheel speed θ̇c").unit(&RAD_PER_S).display("deg/s"),
    DriverTorque = Var::output("driverTorque", "Driver torque Td on the steering wheel").unit(&N_M).depends_on(FEEDTHROUGH),
    SteeringWheelAngleReference = Var::output("steeringWheelAngleReference", "The angle the driver aims at, θref (pathFollowingNeuromuscular: the angle demand θdem of its path controller)").unit(&RAD).display("deg").depends_on(NONE),
    SteeringWheelSpeedReference = Var::output("steeringWheelSpeedReference", "Its rate θ̇ref (pathFollowingNeuromuscular: over the last arm sample)").unit(&RAD_PER_S).display("deg/s").depends_on(NONE),
    DriverModeParameter = Var::enum_parameter("driverMode", &DRIVER_MODE, 1, "What the driver does"),
    ReferenceProfileParameter = Var::enum_parameter("referenceProfile", &REFERENCE_PROFILE, 1, "Where the angle reference comes from"),
    ReferenceAmplitude = Var::parameter("referenceAmplitude", 3.0 * PI, "Amplitude of the sine reference (default 1.5 turns)").unit(&RAD).display("deg").range(0.0, 50.0),
    ReferencePeriod = Var::parameter("referencePeriod", 12.0, "Period of the sine reference").unit(&S).range(1e-3, 1e4),
    ReferenceTable = Var::string_parameter("referenceTable", "", "CSV file of the table reference: rows 'time, angle' in s and rad, times increasing; relative to the FMU's resources folder, or absolute"),
    ArmStiffness = Var::parameter("armStiffness", 300.0, "Arm stiffness K of the angle-tracking impedance").unit(&N_M_PER_RAD).range(0.0, 1e5),
    ArmDamping = Var::parameter("armDamping", 4.0, "Arm damping B of the angle-tracking impedance (B·T/Jc < 2 for a driver sampled every T)").unit(&N_M_S_PER_RAD).range(0.0, 1e3),
    TrackFile = Var::string_parameter("trackFile", "tracks/synthetic_track.csv", "path following (both modes): CSV of the track, rows 'arcLength, curvature, speed' (m, 1/m, m/s; +curvature = left), starting at the origin heading +X; relative to the FMU's resources folder, or absolute"),
    FarGain = Var::parameter("farGain", 90.0, "pathFollowing: Ka, gain on the far-point angle").unit(&N_M_PER_RAD).range(0.0, 1e4),
    NearGain = Var::parameter("nearGain", 30.0, "pathFollowing: Kc, gain on the near-point angle").unit(&N_M_PER_RAD).range(0.0, 1e4),
    LeadTime = Var::parameter("leadTime", 0.6, "pathFollowing: TL, lead of the near-angle compensation").unit(&S).range(0.0, 100.0),
    LagTime = Var::parameter("lagTime", 0.2, "pathFollowing: TI, lag of the near-angle compensation").unit(&S).range(0.0, 100.0),
    ReactionDelay = Var::parameter("reactionDelay", 0.12, "path following (both modes): τ, visual reaction delay (whole driverStep samples)").unit(&S).range(0.0, 2.0),
    NeuromuscularLag = Var::parameter("neuromuscularLag", 0.11, "pathFollowing: TN, time constant of the arm's neuromuscular lag").unit(&S).range(0.0, 10.0),
    KinestheticGain = Var::parameter("kinestheticGain", 5.0, "pathFollowing: KD, feedback of the steering-wheel angle").unit(&N_M_PER_RAD).range(0.0, 1e4),
    NearPointDistance = Var::parameter("nearPointDistance", 5.0, "pathFollowing: l_s, distance of the near point").unit(&M).range(0.1, 100.0),
    FarPointTime = Var::parameter("farPointTime", 1.0, "pathFollowing: T_f, preview time of the far point (distance u·T_f/2)").unit(&S).range(0.0, 10.0),
    DriverStep = Var::parameter("driverStep", 0.01, "path following (both modes): sample period of the driver (its eyes, in pathFollowingNeuromuscular) on its own grid").unit(&S).display("ms").range(1e-4, 1.0),
    // pathFollowing: the vehicle (Vehicle) and what the driver sees of the track (declared
    // last, so that the value references of the angle-tracking variables stay as they were)
    PositionX = Var::input("positionX", 0.0, "path following (both modes): position X of the vehicle's centre of gravity, earth axes (Vehicle)").unit(&M),
    PositionY = Var::input("positionY", 0.0, "path following (both modes): position Y of the vehicle's centre of gravity (Vehicle)").unit(&M),
    YawAngle = Var::input("yawAngle", 0.0, "path following (both modes): vehicle heading ψ (Vehicle)").unit(&RAD).display("deg"),
    LongitudinalSpeed = Var::input("longitudinalSpeed", 0.0, "path following (both modes): vehicle longitudinal speed u (Vehicle)").unit(&M_PER_S).display("km/h"),
    LongitudinalSpeedReference = Var::output("longitudinalSpeedReference", "path following (both modes): the track's speed at the closest point (to Vehicle)").unit(&M_PER_S).display("km/h").depends_on(NONE),
    LateralError = Var::output("lateralError", "path following (both modes): distance of the vehicle from the centre line at the last sample, positive to the left").unit(&M).depends_on(NONE),
    HeadingError = Var::output("headingError", "path following (both modes): vehicle heading minus the track's at the last sample").unit(&RAD).display("deg").depends_on(NONE),
    TrackDistance = Var::output("trackDistance", "path following (both modes): arc length of the closest centre-line point at the last sample").unit(&M).depends_on(NONE),
    // pathFollowingNeuromuscular (declared after the others: their value references stay)
    PreviewNearTime = Var::parameter("previewNearTime", 0.6, "pathFollowingNeuromuscular: preview time of the nearest preview point (distance u·t along the track)").unit(&S).range(0.01, 10.0),
    PreviewFarTime = Var::parameter("previewFarTime", 1.5, "pathFollowingNeuromuscular: preview time of the farthest preview point").unit(&S).range(0.01, 10.0),
    PreviewPoints = Var::int_parameter("previewPoints", 6, "pathFollowingNeuromuscular: number of preview points, evenly spread in time from previewNearTime to previewFarTime").range(1.0, 64.0),
    SteeringRatio = Var::parameter("steeringRatio", 18.3, "pathFollowingNeuromuscular: the car as the driver knows it: steering-wheel angle per road-wheel angle i_s (the shipped FrontAssembly and EpsPlant: about 18.3 on centre)").range(1.0, 100.0),
    Wheelbase = Var::parameter("wheelbase", 2.76, "pathFollowingNeuromuscular: wheelbase L of the car as the driver knows it (Vehicle's lf + lr)").unit(&M).range(0.5, 20.0),
    UndersteerGradient = Var::parameter("understeerGradient", 0.0025, "pathFollowingNeuromuscular: understeer gradient K_us of the car as the driver knows it, δ = (L + K_us·u²)·κ (docs/sources.md §7.3)").unit(&RAD_S2_PER_M).range(-0.1, 0.1),
    MuscleStiffness = Var::parameter("muscleStiffness", 60.0, "pathFollowingNeuromuscular: intrinsic arm stiffness Km at the wheel, raised by co-contraction (typical: a few N·m/rad relaxed to tens co-contracted; Pick and Cole 2006, 2008)").unit(&N_M_PER_RAD).range(0.0, 1e4),
    ReflexStiffness = Var::parameter("reflexStiffness", 40.0, "pathFollowingNeuromuscular: stretch-reflex gain Kr on the arm's angle error (of the order of the intrinsic stiffness: a large reflex gain destabilises; Pick and Cole 2008, Hoult and Cole 2008)").unit(&N_M_PER_RAD).range(0.0, 1e4),
    ReflexDelay = Var::parameter("reflexDelay", 0.04, "pathFollowingNeuromuscular: stretch-reflex delay τr (spinal reflex: 30-50 ms), whole armStep samples").unit(&S).display("ms").range(0.0, 0.5),
    MuscleActivationTime = Var::parameter("muscleActivationTime", 0.03, "pathFollowingNeuromuscular: time constant Tact of the reflex's muscle activation (typical 20-40 ms); 0: none").unit(&S).display("ms").range(0.0, 1.0),
    ArmInertia = Var::parameter("armInertia", 0.1, "pathFollowingNeuromuscular: inertia Ja of the arms and hands about the column (typical 0.05-0.15 kg·m²; Pick and Cole 2006)").unit(&KG_M2).range(1e-3, 10.0),
    ArmViscousDamping = Var::parameter("armViscousDamping", 3.0, "pathFollowingNeuromuscular: viscous damping Ba of the arms (typical 0.5-3 N·m·s/rad; Pick and Cole 2006)").unit(&N_M_S_PER_RAD).range(0.0, 1e3),
    GripStiffness = Var::parameter("gripStiffness", 300.0, "pathFollowingNeuromuscular: stiffness Kg of the hands' grip on the wheel (tissue compliance; with the arm's inertia on the column the grip mode is about 16 Hz, above the driver's band)").unit(&N_M_PER_RAD).range(1.0, 1e5),
    GripDamping = Var::parameter("gripDamping", 3.0, "pathFollowingNeuromuscular: damping Bg of the grip (Bg·T/Jc < 2 for a driver sampled every T, as armDamping)").unit(&N_M_S_PER_RAD).range(0.0, 1e3),
    ArmStep = Var::parameter("armStep", 1e-3, "pathFollowingNeuromuscular: sample period of the arm, which holds the wheel: step the Driver at this rate (the plant's)").unit(&S).display("ms").range(1e-5, 0.1),
    MuscleTorqueLimit = Var::parameter("muscleTorqueLimit", 30.0, "pathFollowingNeuromuscular: largest torque the arms' muscles produce at the wheel").unit(&N_M).range(0.0, 1e3),
}

pub static MODEL_TYPE: ModelType = ModelType {
    name: "Driver",
    description: "Driver model (Nehaoua et al. 2013, sections V-B, V-C): steering-wheel angle tracking by an arm impedance (parking manoeuvre), path following by a two-point visual driver (cornering), or by a preview path controller and a neuromuscular arm (any assistance law)",
    variables: VARIABLES,
    default_experiment: (0.0, 12.0, 1e-2),
    documentation: "<p>angleTracking: Td = K(θref − θc) + B(θ̇ref − θ̇c), θref a sine or a \
        CSV table. With the driver sampled every T, the damping term is stable for \
        B·T/Jc &lt; 2.</p><p>pathFollowing: the two-point visual driver of docs/sources.md \
        §5.2 (near and far angles, lead-lag, reaction delay, kinesthetic feedback, \
        neuromuscular lag) on the track of trackFile, sampled every driverStep. The \
        synthetic track of §7.3 (2050 m, 101.8 s) ships in resources/tracks.</p>\
        <p>pathFollowingNeuromuscular: a multi-point preview of the track gives the mean \
        pursuit curvature κ of previewPoints points from previewNearTime to previewFarTime \
        ahead, the angle demand θdem = −i_s(L + K_us u²)κ (after the reaction delay), and a \
        neuromuscular arm turns it into torque: muscles Tm = sat(Km(θdem − θa) + Kr r), \
        Tact ṙ + r = (θdem − θa)(t − τr), arms Ja θ̈a = Tm − Ba θ̇a − Td, grip Td = Kg(θa − θc) + \
        Bg(θ̇a − θ̇c). The eyes sample every driverStep, the arm every armStep (1 ms): step \
        the Driver at armStep.</p>",
    defaults_need_resources: false,
    resources: &[(
        "tracks/synthetic_track.csv",
        include_bytes!("../../../resources/tracks/synthetic_track.csv"),
    )],
};

/// A piecewise-linear reference read from CSV.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub t: Vec<f64>,
    pub angle: Vec<f64>,
}

impl Table {
    pub fn parse(name: &str, text: &str) -> Result<Table, String> {
        let rows = csv::numeric_rows::<2>(
            "reference table",
            name,
            text,
            "time, angle",
            ("time", "s"),
            |_| None,
        )?;
        Ok(Table {
            t: rows.iter().map(|(_, r)| r[0]).collect(),
            angle: rows.iter().map(|(_, r)| r[1]).collect(),
        })
    }

    /// Angle and rate at `time` (held at the ends). Binary search: no allocation.
    pub fn at(&self, time: f64) -> (f64, f64) {
        let n = self.t.len();
        if time < self.t[0] {
            return (self.angle[0], 0.0);
        }
        if time >= self.t[n - 1] {
            return (self.angle[n - 1], 0.0);
        }
        let i = self.t.partition_point(|&x| x <= time) - 1;
        let slope = (self.angle[i + 1] - self.angle[i]) / (self.t[i + 1] - self.t[i]);
        (self.angle[i] + slope * (time - self.t[i]), slope)
    }
}

enum Reference {
    Sine { amplitude: f64, omega: f64 },
    Table(Table),
}

/// Which path-following driver. Its variants differ in size (the ring buffers), but a
/// follower lives in the boxed [`Path`] anyway.
#[allow(clippy::large_enum_variant)]
enum Follower {
    TwoPoint(path::PathFollower),
    Neuromuscular(neuromuscular::NeuromuscularDriver),
}

impl Follower {
    fn torque(&self) -> f64 {
        match self {
            Follower::TwoPoint(f) => f.torque,
            Follower::Neuromuscular(f) => f.arm.torque,
        }
    }

    fn looked(&self) -> &path::Looked {
        match self {
            Follower::TwoPoint(f) => &f.eyes.looked,
            Follower::Neuromuscular(f) => &f.eyes.looked,
        }
    }
}

/// A path-following mode's sampling on its own grid.
struct Path {
    follower: Follower,
    grid: Grid,
}

pub struct Driver {
    reference: Reference,
    path: Option<Box<Path>>,
    k: f64,
    b: f64,
    time: f64,
    /// Whether the warning on a communication step longer than armStep has been given.
    warned_step: bool,
}

/// Builds an instance from validated parameters (the `models!` list calls this).
pub fn create(cfg: &Config<'_>) -> Result<Driver, String> {
    Driver::new(cfg)
}

impl Driver {
    pub fn new(cfg: &Config<'_>) -> Result<Driver, String> {
        let v = cfg.values;
        let mode = DriverMode::from_value(
            Vr::DriverModeParameter.name(),
            v[Vr::DriverModeParameter as usize],
        )?;
        let path = match mode {
            DriverMode::AngleTracking => None,
            DriverMode::PathFollowing | DriverMode::PathFollowingNeuromuscular => {
                Some(Box::new(Driver::path(cfg, mode)?))
            }
        };
        let profile = ReferenceProfile::from_value(
            Vr::ReferenceProfileParameter.name(),
            v[Vr::ReferenceProfileParameter as usize],
        )?;
        let reference = match profile {
            ReferenceProfile::Sine => Reference::Sine {
                amplitude: v[Vr::ReferenceAmplitude as usize],
                omega: 2.0 * PI / v[Vr::ReferencePeriod as usize],
            },
            ReferenceProfile::Table => {
                let name = &cfg.strings[Vr::ReferenceTable as usize];
                if name.is_empty() {
                    return Err(
                        "referenceProfile = table (2) needs referenceTable, a CSV file".into(),
                    );
                }
                let path = cfg.resource_path("referenceTable", name)?;
                let text = std::fs::read_to_string(&path)
                    .map_err(|e| format!("reference table {}: cannot read: {e}", path.display()))?;
                Reference::Table(Table::parse(&path.display().to_string(), &text)?)
            }
        };
        Ok(Driver {
            reference,
            path,
            k: v[Vr::ArmStiffness as usize],
            b: v[Vr::ArmDamping as usize],
            time: v[0],
            warned_step: false,
        })
    }

    fn path(cfg: &Config<'_>, mode: DriverMode) -> Result<Path, String> {
        let v = cfg.values;
        let g = |vr: Vr| v[vr as usize];
        let name = &cfg.strings[Vr::TrackFile as usize];
        if name.is_empty() {
            return Err(format!(
                "driverMode = {} ({}) needs trackFile, a CSV file",
                mode as i32,
                mode.name()
            ));
        }
        let file = cfg.resource_path("trackFile", name)?;
        let text = std::fs::read_to_string(&file).map_err(|e| {
            format!(
                "trackFile = '{name}': cannot read {}: {e}; it must be a CSV of rows 'arcLength, curvature, speed'",
                file.display()
            )
        })?;
        let track = track::Track::parse(&file.display().to_string(), &text)?;
        let ts = g(Vr::DriverStep);
        if mode == DriverMode::PathFollowingNeuromuscular {
            let preview = preview::PreviewSettings {
                near_time: g(Vr::PreviewNearTime),
                far_time: g(Vr::PreviewFarTime),
                points: g(Vr::PreviewPoints) as usize,
                steering_ratio: g(Vr::SteeringRatio),
                wheelbase: g(Vr::Wheelbase),
                understeer: g(Vr::UndersteerGradient),
            };
            if preview.far_time < preview.near_time {
                return Err(format!(
                    "previewFarTime = {} s is before previewNearTime = {} s; it must not be",
                    preview.far_time, preview.near_time
                ));
            }
            let arm = arm::ArmSettings {
                muscle_stiffness: g(Vr::MuscleStiffness),
                reflex_stiffness: g(Vr::ReflexStiffness),
                reflex_delay: g(Vr::ReflexDelay),
                activation_time: g(Vr::MuscleActivationTime),
                inertia: g(Vr::ArmInertia),
                damping: g(Vr::ArmViscousDamping),
                grip_stiffness: g(Vr::GripStiffness),
                grip_damping: g(Vr::GripDamping),
                torque_limit: g(Vr::MuscleTorqueLimit),
            };
            let driver = neuromuscular::NeuromuscularDriver::new(
                track,
                preview,
                arm,
                g(Vr::ReactionDelay),
                ts,
                g(Vr::ArmStep),
            )?;
            return Ok(Path {
                follower: Follower::Neuromuscular(driver),
                grid: Grid::new(ts),
            });
        }
        let gains = path::Gains {
            far: g(Vr::FarGain),
            near: g(Vr::NearGain),
            lead: g(Vr::LeadTime),
            lag: g(Vr::LagTime),
            delay: g(Vr::ReactionDelay),
            neuromuscular: g(Vr::NeuromuscularLag),
            kinesthetic: g(Vr::KinestheticGain),
            near_distance: g(Vr::NearPointDistance),
            far_time: g(Vr::FarPointTime),
        };
        Ok(Path {
            follower: Follower::TwoPoint(path::PathFollower::new(track, gains, ts)?),
            grid: Grid::new(ts),
        })
    }

    pub fn reference(&self, t: f64) -> (f64, f64) {
        match &self.reference {
            Reference::Sine { amplitude, omega } => {
                let (s, c) = (omega * t).sin_cos();
                (amplitude * s, amplitude * omega * c)
            }
            Reference::Table(table) => table.at(t),
        }
    }
}

/// The arm's samples due in the step from `t` to `t + h` (those before `before` only), on
/// the wheel as it was at `t`, carried on at its speed.
fn arm_samples(
    f: &mut neuromuscular::NeuromuscularDriver,
    v: &[f64],
    t: f64,
    h: f64,
    before: Option<f64>,
) {
    let (theta, omega) = (
        v[Vr::SteeringWheelAngle as usize],
        v[Vr::SteeringWheelSpeed as usize],
    );
    loop {
        let g = &mut f.arm_grid;
        if !g.due(t, h) {
            return;
        }
        let at = g.start.unwrap_or(t) + g.k as f64 * g.period;
        if before.is_some_and(|b| at > b - 1e-6 * g.period) {
            return;
        }
        g.k += 1;
        let ahead = at - t;
        f.arm.sample(f.demand, theta + omega * ahead, omega);
    }
}

impl Model for Driver {
    fn step(&mut self, v: &mut [f64], t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError> {
        self.time = t + h;
        if let Some(p) = self.path.as_mut() {
            if let Follower::Neuromuscular(f) = &p.follower
                && h > 1.5 * f.arm_grid.period
                && !self.warned_step
            {
                self.warned_step = true;
                log.log(
                    Severity::Warning,
                    format_args!(
                        "pathFollowingNeuromuscular: the communication step {h} s is longer than armStep = {} s; the arm holds the wheel and sees it only once per step, which lets the grip mode (about 16 Hz) grow: step the Driver at armStep",
                        f.arm_grid.period
                    ),
                );
            }
            let g = |vr: Vr| v[vr as usize];
            while p.grid.due(t, h) {
                let (x, y, psi, u) = (
                    g(Vr::PositionX),
                    g(Vr::PositionY),
                    g(Vr::YawAngle),
                    g(Vr::LongitudinalSpeed),
                );
                match &mut p.follower {
                    Follower::TwoPoint(f) => {
                        f.sample(x, y, psi, u, g(Vr::SteeringWheelAngle));
                    }
                    Follower::Neuromuscular(f) => {
                        // the arm's samples up to this look come before it
                        let look = p.grid.start.unwrap_or(t) + p.grid.k as f64 * p.grid.period;
                        arm_samples(f, v, t, h, Some(look));
                        f.look(x, y, psi, u);
                    }
                }
                p.grid.k += 1;
            }
            if let Follower::Neuromuscular(f) = &mut p.follower {
                arm_samples(f, v, t, h, None);
            }
        }
        self.update_outputs(v);
        Ok(())
    }

    fn update_outputs(&self, v: &mut [f64]) {
        if let Some(p) = &self.path {
            let f = &p.follower;
            let looked = f.looked();
            v[Vr::DriverTorque as usize] = f.torque();
            v[Vr::LongitudinalSpeedReference as usize] = looked.speed_reference;
            v[Vr::LateralError as usize] = looked.lateral_error;
            v[Vr::HeadingError as usize] = looked.heading_error;
            v[Vr::TrackDistance as usize] = looked.distance;
            if let Follower::Neuromuscular(n) = f {
                v[Vr::SteeringWheelAngleReference as usize] = n.demand;
                v[Vr::SteeringWheelSpeedReference as usize] = n.demand_rate;
            }
            return;
        }
        let (r, rd) = self.reference(self.time);
        let theta = v[Vr::SteeringWheelAngle as usize];
        let speed = v[Vr::SteeringWheelSpeed as usize];
        v[Vr::DriverTorque as usize] = self.k * (r - theta) + self.b * (rd - speed);
        v[Vr::SteeringWheelAngleReference as usize] = r;
        v[Vr::SteeringWheelSpeedReference as usize] = rd;
    }

    fn save_state(&self, out: &mut Vec<f64>) {
        out.push(self.time);
        if let Some(p) = &self.path {
            out.extend_from_slice(&p.grid.save());
            match &p.follower {
                Follower::TwoPoint(f) => f.save(out),
                Follower::Neuromuscular(f) => f.save(out),
            }
        }
    }

    fn restore_state(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        self.time = saved.value()?;
        if let Some(p) = self.path.as_mut() {
            p.grid.restore(saved)?;
            match &mut p.follower {
                Follower::TwoPoint(f) => f.restore(saved)?,
                Follower::Neuromuscular(f) => f.restore(saved)?,
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_interpolates_and_holds() {
        let t = Table::parse("t.csv", "time,angle\n0, 0\n1, 2 # ramp\n3; 2\n").unwrap();
        assert_eq!(t.at(0.5), (1.0, 2.0));
        assert_eq!(t.at(0.0), (0.0, 2.0));
        assert_eq!(t.at(2.0), (2.0, 0.0));
        assert_eq!(t.at(-1.0), (0.0, 0.0));
        assert_eq!(t.at(9.0), (2.0, 0.0));
    }

    #[test]
    fn bad_tables_are_reported() {
        let e = Table::parse("t.csv", "0,0\n1,x\n").unwrap_err();
        assert!(e.contains("t.csv, line 2") && e.contains("'1,x'"), "{e}");
        let e = Table::parse("t.csv", "0,0\n0,1\n").unwrap_err();
        assert!(e.contains("not after"), "{e}");
        let e = Table::parse("t.csv", "0,0\n").unwrap_err();
        assert!(e.contains("at least two rows"), "{e}");
        let e = Table::parse("t.csv", "0,0,3\n1,1\n").unwrap_err();
        assert!(e.contains("two finite numbers"), "{e}");
    }

    struct NoLog;
    impl Log for NoLog {
        fn log(&mut self, _: super::super::contract::Severity, _: std::fmt::Arguments<'_>) {}
    }

    fn path_driver(mode: DriverMode) -> (Driver, Vec<f64>) {
        let mut v = MODEL_TYPE.start_values();
        v[Vr::DriverModeParameter as usize] = mode.value();
        let strings = MODEL_TYPE.start_strings();
        let res = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources");
        let cfg = Config {
            values: &v,
            strings: &strings,
            resources: Some(&res),
        };
        (Driver::new(&cfg).unwrap(), v)
    }

    /// What a run along the synthetic track gave.
    #[derive(Debug)]
    struct Drive {
        distance: f64,
        worst: f64,
        rms: f64,
        td_max: f64,
        td_rms: f64,
        theta_max: f64,
    }

    /// DOMAIN.md §5.2's closed-loop check: EpsPlant (eq 20, set A) steering a bicycle model
    /// (m 1600 kg, Iz 2770 kg·m², lf/lr 1.371/1.389 m, axle cornering stiffnesses 139/160
    /// kN/rad with tanh saturation at the axle loads, steer ratio 7.7 rad/m of rack, rack
    /// load from a 0.05 m trail on the front force), at the track's speed, Euler at 1 ms,
    /// the driver stepped every `every` ms, along the whole synthetic track. `boost`: an
    /// assist of `boost` times the torsion-bar torque (a linear law on an ideal sensor, one
    /// sample late); errors from 2 s on.
    fn drive(mode: DriverMode, every: usize, boost: f64) -> Drive {
        use crate::models::eps_plant::{self, EpsPlant, RackLoad};
        let (mut driver, mut dv) = path_driver(mode);
        let mut pv = eps_plant::MODEL_TYPE.start_values();
        pv[eps_plant::Vr::RackLoad as usize] = RackLoad::External.value();
        let per_amp = pv[eps_plant::Vr::AssistGearRatio as usize]
            * pv[eps_plant::Vr::AssistMotorTorqueConstant as usize];
        let mut plant = EpsPlant::new(&pv).unwrap();
        plant.update_outputs(&mut pv);
        let (m, iz, lf, lr, cf, cr) = (1600.0, 2770.0, 1.371, 1.389, 139e3, 160e3);
        let (fzf, fzr) = (m * 9.81 * lr / (lf + lr), m * 9.81 * lf / (lf + lr));
        let tyre = |c: f64, fz: f64, alpha: f64| -fz * (c * alpha / fz).tanh();
        let (mut x, mut y, mut psi, mut vy, mut r) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let mut u = 25.0;
        let h = 1e-3;
        let (mut worst, mut sum2, mut n) = (0.0f64, 0.0, 0);
        let (mut td_max, mut td2, mut theta_max) = (0.0f64, 0.0, 0.0f64);
        let mut t = 0.0;
        let mut fy_front = 0.0;
        let mut ia = 0.0;
        for k in 0..130_000 {
            let ur = pv[eps_plant::Vr::RackPosition as usize];
            let theta = pv[eps_plant::Vr::SteeringWheelAngle as usize];
            if k % every == 0 {
                dv[Vr::PositionX as usize] = x;
                dv[Vr::PositionY as usize] = y;
                dv[Vr::YawAngle as usize] = psi;
                dv[Vr::LongitudinalSpeed as usize] = u;
                dv[Vr::SteeringWheelAngle as usize] = theta;
                dv[Vr::SteeringWheelSpeed as usize] =
                    pv[eps_plant::Vr::SteeringWheelSpeed as usize];
                driver
                    .step(&mut dv, t, every as f64 * h, &mut NoLog)
                    .unwrap();
                u = dv[Vr::LongitudinalSpeedReference as usize];
                if dv[Vr::TrackDistance as usize] >= 2049.0 {
                    break;
                }
                if t > 2.0 {
                    let e = dv[Vr::LateralError as usize];
                    worst = worst.max(e.abs());
                    sum2 += e * e;
                    n += 1;
                    td2 += dv[Vr::DriverTorque as usize].powi(2);
                }
            }
            // positive rack position steers right: the left-positive steer angle is −7.7·ur
            let delta = -7.7 * ur;
            // the trail's aligning moment returns the wheels: Fr = −7.7·0.05·Fy,front
            pv[eps_plant::Vr::DriverTorque as usize] = dv[Vr::DriverTorque as usize];
            pv[eps_plant::Vr::RackForceExternal as usize] = -7.7 * 0.05 * fy_front;
            pv[eps_plant::Vr::AssistCurrent as usize] = ia;
            plant.step(&mut pv, t, h, &mut NoLog).unwrap();
            ia = boost * pv[eps_plant::Vr::TorsionBarTorque as usize] / per_amp;
            let af = ((vy + lf * r) / u).atan() - delta;
            let ar = ((vy - lr * r) / u).atan();
            fy_front = tyre(cf, fzf, af);
            let fy_rear = tyre(cr, fzr, ar);
            let vy_d = (fy_front * delta.cos() + fy_rear) / m - u * r;
            let r_d = (lf * fy_front * delta.cos() - lr * fy_rear) / iz;
            x += h * (u * psi.cos() - vy * psi.sin());
            y += h * (u * psi.sin() + vy * psi.cos());
            psi += h * r;
            vy += h * vy_d;
            r += h * r_d;
            t += h;
            td_max = td_max.max(dv[Vr::DriverTorque as usize].abs());
            theta_max = theta_max.max(theta.abs());
        }
        Drive {
            distance: dv[Vr::TrackDistance as usize],
            worst,
            rms: (sum2 / n as f64).sqrt(),
            td_max,
            td_rms: (td2 / n as f64).sqrt(),
            theta_max: theta_max.to_degrees(),
        }
    }

    /// DOMAIN.md reached |e_y| ≤ 0.54 m, rms 0.22 m, |Td| ≤ 8.1 N·m, |θc| ≤ 86° with a 1 ms
    /// continuous-form driver.
    #[test]
    fn the_path_driver_follows_the_synthetic_track() {
        let d = drive(DriverMode::PathFollowing, 10, 0.0);
        println!("path driver on the synthetic track: {d:?}");
        assert!(d.distance >= 2049.0, "did not finish: {d:?}");
        assert!(d.worst <= 0.6 && d.rms <= 0.3, "{d:?}");
        assert!(d.td_max <= 10.0 && d.theta_max <= 100.0, "{d:?}");
    }

    /// The neuromuscular driver with its one parameter set under boosts of 0, 1 and 3: the
    /// track is taken each time within the same path bounds, and the driver's torque falls
    /// about as 1/(1 + G) (the arm's angle error shrinks with it; the demand does not
    /// change).
    #[test]
    fn the_neuromuscular_driver_takes_the_track_under_any_boost() {
        let runs: Vec<(f64, Drive)> = [0.0, 1.0, 3.0]
            .into_iter()
            .map(|g| (g, drive(DriverMode::PathFollowingNeuromuscular, 1, g)))
            .collect();
        for (g, d) in &runs {
            println!("neuromuscular driver, boost {g}: {d:?}");
            assert!(d.distance >= 2049.0, "boost {g}: did not finish: {d:?}");
            assert!(d.worst <= 0.5 && d.rms <= 0.2, "boost {g}: {d:?}");
        }
        let base = runs[0].1.td_rms;
        for (g, d) in &runs[1..] {
            let ratio = d.td_rms * (1.0 + g) / base;
            assert!(
                (ratio - 1.0).abs() < 0.15,
                "boost {g}: rms Td·(1 + G)/rms Td(0) = {ratio}"
            );
        }
    }

    #[test]
    fn sine_reference_and_impedance() {
        let v = MODEL_TYPE.start_values();
        let strings = MODEL_TYPE.start_strings();
        let cfg = Config {
            values: &v,
            strings: &strings,
            resources: None,
        };
        let d = Driver::new(&cfg).unwrap();
        let (r, rd) = d.reference(3.0);
        assert!((r - 3.0 * PI).abs() < 1e-12 && rd.abs() < 1e-9);
        let mut w = v.clone();
        w[Vr::SteeringWheelAngle as usize] = 0.1;
        w[Vr::SteeringWheelSpeed as usize] = -0.2;
        d.update_outputs(&mut w);
        let (r0, rd0) = d.reference(0.0);
        let want = 300.0 * (r0 - 0.1) + 4.0 * (rd0 + 0.2);
        assert!((w[Vr::DriverTorque as usize] - want).abs() < 1e-12);
    }
}
