//! `Vehicle`: the five-DOF vehicle of DOMAIN.md §5.1 (paper §V-C, Case 2, ref. [22]):
//! longitudinal, lateral, yaw, roll and pitch of a mid-size car (BMW E90 330i-like set),
//! ISO axes (x forward, y left, z up; roll φ > 0 leans the body right, pitch θ > 0 is
//! nose down; h_φ, h_θ are the heights of the centre of gravity above the roll and pitch
//! axes):
//!
//! ```text
//! m (u̇ − v r) + m_s h_θ θ̈ = ΣFx − ½ρCdA·u|u| − m g f_r·sat(u/v_r)
//! m (v̇ + u r) − m_s h_φ φ̈ = ΣFy
//! Iz ṙ = lf (Fy,fl + Fy,fr) − lr (Fy,rl + Fy,rr) + (tf/2)(Fx,fr − Fx,fl) + (tr/2)(Fx,rr − Fx,rl) + ΣMz
//! (Ixx + m_s h_φ²) φ̈ = m_s h_φ (v̇ + u r) + m_s g h_φ φ − Kφ φ − Cφ φ̇
//! (Iyy + m_s h_θ²) θ̈ = −m_s h_θ (u̇ − v r) + m_s g h_θ θ − Kθ θ − Cθ θ̇
//! Ẋ = u cos ψ − v sin ψ,  Ẏ = u sin ψ + v cos ψ,  ψ̇ = r
//! ```
//!
//! The two coupled pairs (u̇, θ̈) and (v̇, φ̈) are solved as 2 × 2 linear systems. Kθ and
//! Cθ follow from the wheel rates: Kθ = 2(k_w,f lf² + k_w,r lr²), Cθ likewise.
//!
//! * Front tyres: the road-on-tyre wrench of both front wheels in body axes, inputs from
//!   FrontAssembly (which computes them from this model's speeds and wheel loads).
//! * Rear tyres: PAC2002 from the same `.tir` file, rear steer 0, free rolling (κ = 0),
//!   slip angle `α = atan(v − lr r, max(|u ∓ (tr/2) r|, VXLOW))` at each contact point;
//!   their forces fade out below VXLOW as FrontAssembly's do (smoothstep of |V_x|/VXLOW),
//!   so that standstill is an equilibrium.
//! * Vertical loads (quasi-static transfer through the suspension states):
//!   `Fz = m g l/(2L) + ΔFz,pitch ∓ ΔFz,roll`, `ΔFz,roll,f = (Kφ,f φ + Cφ,f φ̇)/tf +
//!   m a_y h_rc,f lr/(L tf)`, `ΔFz,pitch,f = k_w,f lf θ + c_w,f lf θ̇` (rear with lf ↔ lr and
//!   a minus sign on the pitch term); a_y is the last step's, so the loads (outputs) do
//!   not depend on this step's inputs: no algebraic loop with FrontAssembly.
//! * Drive: a PI on `longitudinalSpeedReference − u`, sampled at each internal step,
//!   limited to [−brakeForceLimit, driveForceLimit] with conditional integration; the
//!   force acts at the rear contact points, half each (the E90 is rear-wheel driven).
//!   `speedControl = false` lets the car coast (no drive force).
//! * RK4 at `integrationStep` (paper: 10 ms), inputs held over a communication step,
//!   which is split into whole internal steps and a shorter remainder.

use super::tire::{Compiled, Pac2002, SHIPPED_TYRE, TireFile};
use super::contract::units::*;
use super::contract::{Config, Log, Model, ModelType, Severity, StateReader, StepError, Var, smoothstep};

#[cfg(test)]
mod tests;

const NONE: &[&str] = &[];
const G: f64 = 9.81;
/// Speed below which rolling resistance falls linearly to 0 (standstill stays at rest
/// and the coast-down comes to rest without chattering).
const ROLLING_RESISTANCE_SPEED: f64 = 0.1;

crate::declare_variables! {
    Time = Var::time(),
    // inputs: the front tyres' road-on-tyre wrench (FrontAssembly), body axes
    TyreForceXFrontLeft = Var::input("tyreForceXFrontLeft", 0.0, "Road-on-tyre force of the front-left wheel along the vehicle x axis (FrontAssembly)").unit(&N).display("kN"),
    TyreForceYFrontLeft = Var::input("tyreForceYFrontLeft", 0.0, "Road-on-tyre force of the front-left wheel along the vehicle y axis (left)").unit(&N).display("kN"),
    TyreMomentZFrontLeft = Var::input("tyreMomentZFrontLeft", 0.0, "Road-on-tyre moment of the front-left wheel about the vertical").unit(&N_M),
    TyreForceXFrontRight = Var::input("tyreForceXFrontRight", 0.0, "Road-on-tyre force of the front-right wheel along the vehicle x axis").unit(&N).display("kN"),
    TyreForceYFrontRight = Var::input("tyreForceYFrontRight", 0.0, "Road-on-tyre force of the front-right wheel along the vehicle y axis").unit(&N).display("kN"),
    TyreMomentZFrontRight = Var::input("tyreMomentZFrontRight", 0.0, "Road-on-tyre moment of the front-right wheel about the vertical").unit(&N_M),
    LongitudinalSpeedReference = Var::input("longitudinalSpeedReference", 0.0, "Speed the drive/brake controller tracks (Driver: the track's speed profile)").unit(&M_PER_S).display("km/h").range(-20.0, 100.0),
    RoadFriction = Var::input("roadFriction", 1.0, "Road friction factor of the rear tyres (scales LMUX, LMUY), as FrontAssembly's for the front").range(0.05, 2.0),
    // outputs: from the state and the last internal step (no direct feedthrough)
    LongitudinalSpeed = Var::output("longitudinalSpeed", "Longitudinal speed u at the centre of gravity, body axes").unit(&M_PER_S).display("km/h").depends_on(NONE),
    LateralSpeed = Var::output("lateralSpeed", "Lateral speed v at the centre of gravity, body axes (positive to the left)").unit(&M_PER_S).depends_on(NONE),
    YawRate = Var::output("yawRate", "Yaw rate r (positive turning left)").unit(&RAD_PER_S).display("deg/s").depends_on(NONE),
    WheelLoadFrontLeft = Var::output("wheelLoadFrontLeft", "Vertical load Fz of the front-left tyre (road on tyre, positive up)").unit(&N).display("kN").depends_on(NONE),
    WheelLoadFrontRight = Var::output("wheelLoadFrontRight", "Vertical load Fz of the front-right tyre").unit(&N).display("kN").depends_on(NONE),
    WheelLoadRearLeft = Var::output("wheelLoadRearLeft", "Vertical load Fz of the rear-left tyre").unit(&N).display("kN").depends_on(NONE),
    WheelLoadRearRight = Var::output("wheelLoadRearRight", "Vertical load Fz of the rear-right tyre").unit(&N).display("kN").depends_on(NONE),
    PositionX = Var::output("positionX", "Position X of the centre of gravity, earth axes").unit(&M).depends_on(NONE),
    PositionY = Var::output("positionY", "Position Y of the centre of gravity, earth axes").unit(&M).depends_on(NONE),
    YawAngle = Var::output("yawAngle", "Heading ψ (positive turning left from +X)").unit(&RAD).display("deg").depends_on(NONE),
    RollAngle = Var::output("rollAngle", "Body roll φ (positive: leaning right)").unit(&RAD).display("deg").depends_on(NONE),
    PitchAngle = Var::output("pitchAngle", "Body pitch θ (positive: nose down)").unit(&RAD).display("deg").depends_on(NONE),
    LongitudinalAcceleration = Var::output("longitudinalAcceleration", "a_x = u̇ − v r at the end of the last internal step").unit(&M_PER_S2).depends_on(NONE),
    LateralAcceleration = Var::output("lateralAcceleration", "a_y = v̇ + u r at the end of the last internal step (positive to the left)").unit(&M_PER_S2).depends_on(NONE),
    DriveForce = Var::output("driveForce", "Drive (positive) or brake force of the speed controller, at the rear contact points").unit(&N).display("kN").depends_on(NONE),
    SlipAngleRearLeft = Var::output("slipAngleRearLeft", "Slip angle α of the rear-left tyre (ISO: Fy < 0 for α > 0)").unit(&RAD).display("deg").depends_on(NONE),
    SlipAngleRearRight = Var::output("slipAngleRearRight", "Slip angle α of the rear-right tyre").unit(&RAD).display("deg").depends_on(NONE),
    // parameters: DOMAIN.md §5.1
    Mass = Var::parameter("mass", 1600.0, "Total mass m").unit(&KG).range(100.0, 1e5),
    SprungMass = Var::parameter("sprungMass", 1442.1, "Sprung (body) mass m_s").unit(&KG).range(10.0, 1e5),
    RollInertia = Var::parameter("rollInertia", 572.0, "Body roll inertia Ixx").unit(&KG_M2).range(1.0, 1e6),
    PitchInertia = Var::parameter("pitchInertia", 2487.0, "Body pitch inertia Iyy").unit(&KG_M2).range(1.0, 1e6),
    YawInertia = Var::parameter("yawInertia", 2768.0, "Yaw inertia Iz").unit(&KG_M2).range(1.0, 1e6),
    FrontAxleDistance = Var::parameter("frontAxleDistance", 1.371, "Distance lf from the centre of gravity forward to the front axle").unit(&M).range(0.1, 10.0),
    RearAxleDistance = Var::parameter("rearAxleDistance", 1.389, "Distance lr from the centre of gravity back to the rear axle").unit(&M).range(0.1, 10.0),
    FrontTrack = Var::parameter("frontTrack", 1.5, "Front track tf").unit(&M).range(0.3, 5.0),
    RearTrack = Var::parameter("rearTrack", 1.51, "Rear track tr").unit(&M).range(0.3, 5.0),
    RollArm = Var::parameter("rollArm", 0.44, "Height h_φ of the centre of gravity above the roll axis").unit(&M).range(0.0, 3.0),
    PitchArm = Var::parameter("pitchArm", 0.45, "Height h_θ of the centre of gravity above the pitch axis").unit(&M).range(0.0, 3.0),
    RollCentreHeightFront = Var::parameter("rollCentreHeightFront", 0.08, "Front roll-centre height h_rc,f (geometric load transfer)").unit(&M).range(-1.0, 3.0),
    RollCentreHeightRear = Var::parameter("rollCentreHeightRear", 0.12, "Rear roll-centre height h_rc,r").unit(&M).range(-1.0, 3.0),
    RollStiffness = Var::parameter("rollStiffness", 75000.0, "Total roll stiffness Kφ").unit(&N_M_PER_RAD).range(1.0, 1e8),
    RollStiffnessFrontShare = Var::parameter("rollStiffnessFrontShare", 0.6, "Front axle's share of Kφ and Cφ").range(0.0, 1.0),
    RollDamping = Var::parameter("rollDamping", 6000.0, "Total roll damping Cφ").unit(&N_M_S_PER_RAD).range(0.0, 1e7),
    WheelRateFront = Var::parameter("wheelRateFront", 26000.0, "Front wheel rate k_w,f").unit(&N_PER_M).range(1.0, 1e8),
    WheelRateRear = Var::parameter("wheelRateRear", 30000.0, "Rear wheel rate k_w,r").unit(&N_PER_M).range(1.0, 1e8),
    WheelDampingFront = Var::parameter("wheelDampingFront", 2500.0, "Front wheel damping c_w,f").unit(&N_S_PER_M).range(0.0, 1e7),
    WheelDampingRear = Var::parameter("wheelDampingRear", 2500.0, "Rear wheel damping c_w,r").unit(&N_S_PER_M).range(0.0, 1e7),
    DragCoefficient = Var::parameter("dragCoefficient", 0.38, "Aerodynamic drag ½ρ·Cd·A").unit(&KG_PER_M).range(0.0, 100.0),
    RollingResistance = Var::parameter("rollingResistance", 0.012, "Rolling resistance coefficient f_r").range(0.0, 1.0),
    TyreFile = Var::string_parameter("tyreFile", "tires/Sedan_Pac02Tire.tir", "PAC2002 (MF 5.2) tyre property file of the rear tyres: a path relative to the FMU's resources folder, or absolute"),
    SpeedControl = Var::bool_parameter("speedControl", true, "Track longitudinalSpeedReference with the drive/brake PI (false: coast, no drive force)"),
    SpeedProportionalGain = Var::parameter("speedProportionalGain", 3200.0, "Kp of the speed PI").unit(&N_S_PER_M).range(0.0, 1e7),
    SpeedIntegralGain = Var::parameter("speedIntegralGain", 800.0, "Ki of the speed PI").unit(&N_PER_M).range(0.0, 1e7),
    DriveForceLimit = Var::parameter("driveForceLimit", 6000.0, "Largest drive force").unit(&N).range(0.0, 1e6),
    BrakeForceLimit = Var::parameter("brakeForceLimit", 12000.0, "Largest brake force").unit(&N).range(0.0, 1e6),
    IntegrationStep = Var::parameter("integrationStep", 0.01, "RK4 step (paper: 10 ms); communication steps are split into steps of this length and a shorter remainder").unit(&S).display("ms").range(1e-5, 0.1),
    LongitudinalSpeedInitial = Var::parameter("longitudinalSpeedInitial", 0.0, "Initial longitudinal speed u").unit(&M_PER_S).display("km/h").range(-20.0, 100.0),
    PositionXInitial = Var::parameter("positionXInitial", 0.0, "Initial X").unit(&M).range(-1e6, 1e6),
    PositionYInitial = Var::parameter("positionYInitial", 0.0, "Initial Y").unit(&M).range(-1e6, 1e6),
    YawAngleInitial = Var::parameter("yawAngleInitial", 0.0, "Initial heading ψ").unit(&RAD).display("deg").range(-10.0, 10.0),
}

pub static MODEL_TYPE: ModelType = ModelType {
    name: "Vehicle",
    description: "Vehicle (Nehaoua et al. 2013, section V-C): five degrees of freedom (longitudinal, lateral, yaw, roll, pitch), E90-like parameters, PAC2002 rear tyres, front tyre wrench from FrontAssembly, speed PI, RK4",
    variables: VARIABLES,
    default_experiment: (0.0, 10.0, 1e-2),
    documentation: "<p>Five-DOF vehicle of docs/sources.md §5.1 (ISO axes; roll positive leaning \
        right, pitch positive nose down). The front tyres' wrench in body axes comes from \
        FrontAssembly; the rear tyres are PAC2002 from the .tir file in \
        <code>tyreFile</code> (free rolling, no rear steer), fading out below VXLOW so \
        that standstill is an equilibrium. Wheel loads by quasi-static load transfer \
        through roll and pitch (the last step's lateral acceleration: no direct \
        feedthrough). A PI on longitudinalSpeedReference drives the rear axle \
        (speedControl = false: coast). RK4 at integrationStep.</p>",
    // the default tyreFile is a file of the resources folder
    defaults_need_resources: true,
    resources: SHIPPED_TYRE,
};

/// State indices.
const U: usize = 0;
const V: usize = 1;
const R: usize = 2;
const PHI: usize = 3;
const PHI_D: usize = 4;
const THETA: usize = 5;
const THETA_D: usize = 6;
const X: usize = 7;
const Y: usize = 8;
const PSI: usize = 9;
const N_X: usize = 10;
type State = [f64; N_X];

/// Parameters in the form the equations use.
#[derive(Clone, Debug)]
struct Params {
    m: f64,
    ms: f64,
    ixx: f64,
    iyy: f64,
    iz: f64,
    lf: f64,
    lr: f64,
    tf: f64,
    tr: f64,
    h_phi: f64,
    h_theta: f64,
    hrc_f: f64,
    hrc_r: f64,
    k_phi: f64,
    k_phi_f: f64,
    c_phi: f64,
    c_phi_f: f64,
    kw_f: f64,
    kw_r: f64,
    cw_f: f64,
    cw_r: f64,
    k_theta: f64,
    c_theta: f64,
    drag: f64,
    f_r: f64,
}

impl Params {
    fn from_values(v: &[f64]) -> Params {
        let g = |vr: Vr| v[vr as usize];
        let (lf, lr) = (g(Vr::FrontAxleDistance), g(Vr::RearAxleDistance));
        let (kw_f, kw_r) = (g(Vr::WheelRateFront), g(Vr::WheelRateRear));
        let (cw_f, cw_r) = (g(Vr::WheelDampingFront), g(Vr::WheelDampingRear));
        let share = g(Vr::RollStiffnessFrontShare);
        Params {
            m: g(Vr::Mass),
            ms: g(Vr::SprungMass),
            ixx: g(Vr::RollInertia),
            iyy: g(Vr::PitchInertia),
            iz: g(Vr::YawInertia),
            lf,
            lr,
            tf: g(Vr::FrontTrack),
            tr: g(Vr::RearTrack),
            h_phi: g(Vr::RollArm),
            h_theta: g(Vr::PitchArm),
            hrc_f: g(Vr::RollCentreHeightFront),
            hrc_r: g(Vr::RollCentreHeightRear),
            k_phi: g(Vr::RollStiffness),
            k_phi_f: share * g(Vr::RollStiffness),
            c_phi: g(Vr::RollDamping),
            c_phi_f: share * g(Vr::RollDamping),
            kw_f,
            kw_r,
            cw_f,
            cw_r,
            k_theta: 2.0 * (kw_f * lf * lf + kw_r * lr * lr),
            c_theta: 2.0 * (cw_f * lf * lf + cw_r * lr * lr),
            drag: g(Vr::DragCoefficient),
            f_r: g(Vr::RollingResistance),
        }
    }

    fn wheelbase(&self) -> f64 {
        self.lf + self.lr
    }

    /// Vertical loads [FL, FR, RL, RR] for the body state and lateral acceleration `ay`.
    fn loads(&self, x: &State, ay: f64) -> [f64; 4] {
        let l = self.wheelbase();
        let w = self.m * G;
        let (phi, phi_d, th, th_d) = (x[PHI], x[PHI_D], x[THETA], x[THETA_D]);
        let roll_f = (self.k_phi_f * phi + self.c_phi_f * phi_d) / self.tf
            + self.m * ay * self.hrc_f * self.lr / (l * self.tf);
        let roll_r = ((self.k_phi - self.k_phi_f) * phi + (self.c_phi - self.c_phi_f) * phi_d)
            / self.tr
            + self.m * ay * self.hrc_r * self.lf / (l * self.tr);
        let pitch_f = self.kw_f * self.lf * th + self.cw_f * self.lf * th_d;
        let pitch_r = -(self.kw_r * self.lr * th + self.cw_r * self.lr * th_d);
        let (f0, r0) = (w * self.lr / (2.0 * l), w * self.lf / (2.0 * l));
        [
            (f0 + pitch_f - roll_f).max(0.0),
            (f0 + pitch_f + roll_f).max(0.0),
            (r0 + pitch_r - roll_r).max(0.0),
            (r0 + pitch_r + roll_r).max(0.0),
        ]
    }
}

/// What one step holds constant: the front wrench [fx, fy, mz] per wheel and the drive
/// force.
#[derive(Clone, Copy, Debug, Default)]
struct Held {
    front: [[f64; 3]; 2],
    drive: f64,
    /// Lateral acceleration for the load transfer (the last step's).
    ay: f64,
}

/// One evaluation of the equations: the derivative and what the outputs show.
#[derive(Clone, Copy, Debug, Default)]
struct Eval {
    dx: State,
    ax: f64,
    ay: f64,
    loads: [f64; 4],
    rear_slip: [f64; 2],
}

pub struct Vehicle {
    p: Params,
    tyre: Pac2002,
    /// The rear tyres on the road of the last `roadFriction` (a copy, re-scaled when it
    /// changes: no allocation).
    rear: Compiled,
    mu: f64,
    h: f64,
    speed_control: bool,
    kp: f64,
    ki: f64,
    drive_limit: f64,
    brake_limit: f64,
    x: State,
    integral: f64,
    held: Held,
    last: Eval,
}

/// Builds an instance from validated parameters (the `models!` list calls this).
pub fn create(cfg: &Config<'_>) -> Result<Vehicle, String> {
    Vehicle::new(cfg)
}

impl Vehicle {
    pub fn new(cfg: &Config<'_>) -> Result<Vehicle, String> {
        let v = cfg.values;
        let p = Params::from_values(v);
        if p.ms > p.m {
            return Err(format!(
                "sprungMass = {} kg exceeds mass = {} kg",
                p.ms, p.m
            ));
        }
        let file =
            TireFile::read(&cfg.resource_path("tyreFile", &cfg.strings[Vr::TyreFile as usize])?)?;
        let tyre = Pac2002::new(&file);
        if tyre.vxlow.is_nan() || tyre.vxlow <= 0.0 {
            return Err(format!(
                "tyreFile: VXLOW = {} is not > 0 (the rear tyres need it at low speed)",
                tyre.vxlow
            ));
        }
        let mut x = [0.0; N_X];
        x[U] = v[Vr::LongitudinalSpeedInitial as usize];
        x[X] = v[Vr::PositionXInitial as usize];
        x[Y] = v[Vr::PositionYInitial as usize];
        x[PSI] = v[Vr::YawAngleInitial as usize];
        let mut vehicle = Vehicle {
            rear: tyre.tire.clone(),
            mu: 1.0,
            tyre,
            h: v[Vr::IntegrationStep as usize],
            speed_control: v[Vr::SpeedControl as usize] != 0.0,
            kp: v[Vr::SpeedProportionalGain as usize],
            ki: v[Vr::SpeedIntegralGain as usize],
            drive_limit: v[Vr::DriveForceLimit as usize],
            brake_limit: v[Vr::BrakeForceLimit as usize],
            p,
            x,
            integral: 0.0,
            held: Held::default(),
            last: Eval::default(),
        };
        vehicle.last = vehicle.evaluate(&vehicle.x, &vehicle.held);
        Ok(vehicle)
    }

    /// The state [u, v, r, φ, φ̇, θ, θ̇, X, Y, ψ].
    pub fn state(&self) -> [f64; N_X] {
        self.x
    }

    /// Rear tyre [fx, fy, mz] at its contact point (body axes; the rear does not steer).
    fn rear_tyre(&self, left: bool, u: f64, v: f64, r: f64, fz: f64) -> ([f64; 3], f64) {
        let p = &self.p;
        let t = &self.tyre;
        let y = if left { p.tr / 2.0 } else { -p.tr / 2.0 };
        let vx = u - y * r;
        let vy = v - p.lr * r;
        let alpha = vy.atan2(vx.abs().max(t.vxlow));
        let w = smoothstep(vx.abs() / t.vxlow);
        if w == 0.0 || fz <= 0.0 {
            return ([0.0; 3], alpha);
        }
        let mirror = t.mirror(left);
        let (fz_c, _) = t.fz_range.clamp(fz);
        let (a_c, _) = t.alpha_range.clamp(mirror * alpha);
        let f = self.rear.forces(fz_c, 0.0, a_c, 0.0);
        ([0.0, w * mirror * f.fy, w * mirror * f.mz], alpha)
    }

    /// The equations of the module documentation at state `x` with `held` inputs.
    fn evaluate(&self, x: &State, held: &Held) -> Eval {
        let p = &self.p;
        let (u, v, r) = (x[U], x[V], x[R]);
        let loads = p.loads(x, held.ay);
        let (mut rl, a_l) = self.rear_tyre(true, u, v, r, loads[2]);
        let (mut rr, a_r) = self.rear_tyre(false, u, v, r, loads[3]);
        rl[0] += held.drive / 2.0;
        rr[0] += held.drive / 2.0;
        let [fl, fr] = held.front;
        let resistance = p.drag * u * u.abs()
            + p.m * G * p.f_r * (u / ROLLING_RESISTANCE_SPEED).clamp(-1.0, 1.0);
        let fx = fl[0] + fr[0] + rl[0] + rr[0] - resistance;
        let fy = fl[1] + fr[1] + rl[1] + rr[1];
        let mz = p.lf * (fl[1] + fr[1]) - p.lr * (rl[1] + rr[1])
            + p.tf / 2.0 * (fr[0] - fl[0])
            + p.tr / 2.0 * (rr[0] - rl[0])
            + (fl[2] + fr[2] + rl[2] + rr[2]);
        // [m, m_s h_θ; m_s h_θ, Iyy + m_s h_θ²]·[a_x, θ̈] = [ΣFx, M_θ]
        let (a, b) = (p.ms * p.h_theta, p.iyy + p.ms * p.h_theta * p.h_theta);
        let m_theta = (p.ms * G * p.h_theta - p.k_theta) * x[THETA] - p.c_theta * x[THETA_D];
        let det = p.m * b - a * a;
        let ax = (b * fx - a * m_theta) / det;
        let theta_dd = (p.m * m_theta - a * fx) / det;
        // [m, −m_s h_φ; −m_s h_φ, Ixx + m_s h_φ²]·[a_y, φ̈] = [ΣFy, M_φ]
        let (c, d) = (p.ms * p.h_phi, p.ixx + p.ms * p.h_phi * p.h_phi);
        let m_phi = (p.ms * G * p.h_phi - p.k_phi) * x[PHI] - p.c_phi * x[PHI_D];
        let det = p.m * d - c * c;
        let ay = (d * fy + c * m_phi) / det;
        let phi_dd = (p.m * m_phi + c * fy) / det;
        let (s, co) = x[PSI].sin_cos();
        let mut dx = [0.0; N_X];
        dx[U] = ax + v * r;
        dx[V] = ay - u * r;
        dx[R] = mz / p.iz;
        dx[PHI] = x[PHI_D];
        dx[PHI_D] = phi_dd;
        dx[THETA] = x[THETA_D];
        dx[THETA_D] = theta_dd;
        dx[X] = u * co - v * s;
        dx[Y] = u * s + v * co;
        dx[PSI] = r;
        Eval {
            dx,
            ax,
            ay,
            loads,
            rear_slip: [a_l, a_r],
        }
    }

    /// One RK4 step of length `h` with the inputs held; the speed PI is sampled first.
    fn rk4(&mut self, reference: f64, h: f64) {
        let mut held = self.held;
        held.drive = if self.speed_control {
            let e = reference - self.x[U];
            let f = self.kp * e + self.ki * (self.integral + e * h);
            let limited = f.clamp(-self.brake_limit, self.drive_limit);
            // conditional integration: not while saturated and driven further
            if limited == f || (f > limited) != (e > 0.0) {
                self.integral += e * h;
            }
            limited
        } else {
            0.0
        };
        let x = self.x;
        let add =
            |x: &State, k: &State, s: f64| -> State { std::array::from_fn(|i| x[i] + s * k[i]) };
        let k1 = self.evaluate(&x, &held).dx;
        let k2 = self.evaluate(&add(&x, &k1, h / 2.0), &held).dx;
        let k3 = self.evaluate(&add(&x, &k2, h / 2.0), &held).dx;
        let k4 = self.evaluate(&add(&x, &k3, h), &held).dx;
        self.x =
            std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        // the accelerations at the new state: outputs, and the next step's load transfer
        self.last = self.evaluate(&self.x, &held);
        held.ay = self.last.ay;
        self.held = held;
    }

    fn read_inputs(&mut self, v: &[f64]) -> f64 {
        let g = |vr: Vr| v[vr as usize];
        self.held.front = [
            [
                g(Vr::TyreForceXFrontLeft),
                g(Vr::TyreForceYFrontLeft),
                g(Vr::TyreMomentZFrontLeft),
            ],
            [
                g(Vr::TyreForceXFrontRight),
                g(Vr::TyreForceYFrontRight),
                g(Vr::TyreMomentZFrontRight),
            ],
        ];
        let mu = g(Vr::RoadFriction);
        if mu != self.mu {
            self.rear = self.tyre.tire.with_friction_scale(mu);
            self.mu = mu;
        }
        g(Vr::LongitudinalSpeedReference)
    }
}

impl Model for Vehicle {
    fn step(
        &mut self,
        values: &mut [f64],
        t: f64,
        h_total: f64,
        log: &mut dyn Log,
    ) -> Result<(), StepError> {
        let reference = self.read_inputs(values);
        // whole internal steps, then a shorter remainder
        let (full, rem) = super::contract::internal_steps(h_total, self.h);
        for _ in 0..full {
            self.rk4(reference, self.h);
        }
        if let Some(rem) = rem {
            self.rk4(reference, rem);
        }
        if !self.x.iter().all(|x| x.is_finite()) {
            log.log(
                Severity::Error,
                format_args!(
                    "the vehicle state is no longer finite at t = {} s",
                    t + h_total
                ),
            );
            return Err(StepError::Error);
        }
        self.update_outputs(values);
        Ok(())
    }

    fn update_outputs(&self, v: &mut [f64]) {
        let v = &mut v[..N_VARS];
        let (x, e) = (&self.x, &self.last);
        v[Vr::LongitudinalSpeed as usize] = x[U];
        v[Vr::LateralSpeed as usize] = x[V];
        v[Vr::YawRate as usize] = x[R];
        v[Vr::WheelLoadFrontLeft as usize] = e.loads[0];
        v[Vr::WheelLoadFrontRight as usize] = e.loads[1];
        v[Vr::WheelLoadRearLeft as usize] = e.loads[2];
        v[Vr::WheelLoadRearRight as usize] = e.loads[3];
        v[Vr::PositionX as usize] = x[X];
        v[Vr::PositionY as usize] = x[Y];
        v[Vr::YawAngle as usize] = x[PSI];
        v[Vr::RollAngle as usize] = x[PHI];
        v[Vr::PitchAngle as usize] = x[THETA];
        v[Vr::LongitudinalAcceleration as usize] = e.ax;
        v[Vr::LateralAcceleration as usize] = e.ay;
        v[Vr::DriveForce as usize] = self.held.drive;
        v[Vr::SlipAngleRearLeft as usize] = e.rear_slip[0];
        v[Vr::SlipAngleRearRight as usize] = e.rear_slip[1];
    }

    fn save_state(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&self.x);
        let e = &self.last;
        out.extend_from_slice(&[self.integral, self.held.drive, self.held.ay, e.ax, e.ay]);
        out.extend_from_slice(&e.loads);
        out.extend_from_slice(&e.rear_slip);
    }

    fn restore_state(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        let x = saved.slice(N_X)?;
        let [integral, drive, held_ay, ax, ay] = saved.array()?;
        let loads = saved.array()?;
        let rear_slip = saved.array()?;
        let scalars = [integral, drive, held_ay, ax, ay];
        let mut all = x.iter().chain(&scalars).chain(&loads).chain(&rear_slip);
        if all.any(|v| !v.is_finite()) {
            return Err("state holds non-finite values".into());
        }
        self.x.copy_from_slice(x);
        self.integral = integral;
        (self.held.drive, self.held.ay) = (drive, held_ay);
        (self.last.ax, self.last.ay) = (ax, ay);
        self.last.loads = loads;
        self.last.rear_slip = rear_slip;
        Ok(())
    }
}

/// The roll angle per lateral acceleration in steady cornering, from the roll equation:
/// φ/a_y = m_s h_φ / (Kφ − m_s g h_φ) [rad per m/s²].
pub fn roll_gradient(ms: f64, h_phi: f64, k_phi: f64) -> f64 {
    ms * h_phi / (k_phi - ms * G * h_phi)
}
