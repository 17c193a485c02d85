//! `FrontAssembly`: rack position → wheel steer and camber of both front wheels, the
//! Pacejka tyre wrench, the standstill (parking) torque with hysteresis, and the reference
//! rack force by virtual power (paper §III-B, C, D; DOMAIN.md §2–§4).
//!
//! Per wheel i (left i = 0, right i = 1):
//! * kinematics (eqs 1–8, 14): kingpin rotation δ_i(ur), road-plane steer δe_i, camber γ_i,
//!   steering-gear ratio ∂δ_i/∂ur (front_geometry.rs);
//! * rolling tyre (eq 9): PAC2002 pure slip from the slip angle of the contact point,
//!   `α = atan(V_y,w / max(|V_x,w|, VXLOW))` in wheel axes (ISO signs: Fy < 0 for α > 0);
//! * standstill (DOMAIN.md §4.2): Dahl bore-torque state `dz/dδ = 1 − sgn(δ̇)·z/ψ0`,
//!   `ψ0 = Mmax/kψ`, `Mmax = (2/3)·μ·Fz·Rc`, `M_bore = −kψ·z`. The Dahl model is rate
//!   independent, so it is integrated exactly along the rack path between communication
//!   points (`z⁺ = sψ0 + (z − sψ0)·exp(−|Δδ|/ψ0)`, s = sgn Δδ): the result does not depend
//!   on the communication step;
//! * blending: rolling forces × w, bore torque × (1 − w), `w = smoothstep(|V_x,w|/v_blend)`;
//!   the vertical load always acts (kingpin "jacking" moment);
//! * reference rack force (eqs 10–14): `Fr = −Σ (∂δ_i/∂ur)·e_i·(r_QC,i × F_i + M_i)` with
//!   the road-on-tyre wrench (F_i, M_i) at the contact point carried by the knuckle, plus
//!   rack/column friction `Fc·tanh(u̇r/v_s)`. Fr is positive when it resists +ur, the
//!   convention of EpsPlant's `rackForce` (DOMAIN.md §1.1).
//!
//! There is no time integration (the state is the Dahl twist, updated along the path), so
//! there is no internal step parameter.

use super::front_geometry::{HardPoints, Pose, Side, V3};
use super::tire::{Pac2002, SHIPPED_TYRE, TireFile};
use super::contract::units::*;
use super::contract::{Config, Log, Model, ModelType, Severity, StateReader, StepError, Var, smoothstep};

const ALL_INPUTS: &[&str] = &[
    "rackPosition",
    "rackSpeed",
    "longitudinalSpeed",
    "lateralSpeed",
    "yawRate",
    "wheelLoadFrontLeft",
    "wheelLoadFrontRight",
    "roadFriction",
    "slipRatioFrontLeft",
    "slipRatioFrontRight",
];
const RACK: &[&str] = &["rackPosition"];
const WHEEL: &[&str] = &[
    "rackPosition",
    "longitudinalSpeed",
    "lateralSpeed",
    "yawRate",
    "wheelLoadFrontLeft",
    "wheelLoadFrontRight",
    "roadFriction",
    "slipRatioFrontLeft",
    "slipRatioFrontRight",
];

crate::declare_variables! {
    Time = Var::time(),
    // inputs
    RackPosition = Var::input("rackPosition", 0.0, "Rack position ur, positive towards the vehicle's left (steers right)").unit(&M).display("mm"),
    RackSpeed = Var::input("rackSpeed", 0.0, "Rack speed dur/dt (rack friction)").unit(&M_PER_S).display("mm/s"),
    LongitudinalSpeed = Var::input("longitudinalSpeed", 0.0, "Vehicle longitudinal speed u at the centre of gravity, body axes").unit(&M_PER_S).display("km/h"),
    LateralSpeed = Var::input("lateralSpeed", 0.0, "Vehicle lateral speed v at the centre of gravity, body axes (positive to the left)").unit(&M_PER_S),
    YawRate = Var::input("yawRate", 0.0, "Vehicle yaw rate r (positive turning left)").unit(&RAD_PER_S).display("deg/s"),
    WheelLoadFrontLeft = Var::input("wheelLoadFrontLeft", 4000.0, "Vertical load Fz of the front-left tyre (road on tyre, positive up)").unit(&N).display("kN"),
    WheelLoadFrontRight = Var::input("wheelLoadFrontRight", 4000.0, "Vertical load Fz of the front-right tyre").unit(&N).display("kN"),
    RoadFriction = Var::input("roadFriction", 1.0, "Road friction factor: scales the tyre's peak friction (LMUX, LMUY) and the standstill friction").range(0.05, 2.0),
    SlipRatioFrontLeft = Var::input("slipRatioFrontLeft", 0.0, "Longitudinal slip ratio κ of the front-left tyre (0 = free rolling)").range(-1.0, 1.0),
    SlipRatioFrontRight = Var::input("slipRatioFrontRight", 0.0, "Longitudinal slip ratio κ of the front-right tyre").range(-1.0, 1.0),
    // outputs
    SteerAngleFrontLeft = Var::output("steerAngleFrontLeft", "Road-plane steer angle δe of the front-left wheel (positive = left)").unit(&RAD).display("deg").depends_on(RACK),
    SteerAngleFrontRight = Var::output("steerAngleFrontRight", "Road-plane steer angle δe of the front-right wheel").unit(&RAD).display("deg").depends_on(RACK),
    CamberFrontLeft = Var::output("camberFrontLeft", "Camber γ of the front-left wheel, positive = top leaning outboard").unit(&RAD).display("deg").depends_on(RACK),
    CamberFrontRight = Var::output("camberFrontRight", "Camber γ of the front-right wheel, positive = top leaning outboard").unit(&RAD).display("deg").depends_on(RACK),
    KingpinAngleFrontLeft = Var::output("kingpinAngleFrontLeft", "Rotation δ of the front-left knuckle about its kingpin axis (positive = left)").unit(&RAD).display("deg").depends_on(RACK),
    KingpinAngleFrontRight = Var::output("kingpinAngleFrontRight", "Rotation δ of the front-right knuckle about its kingpin axis").unit(&RAD).display("deg").depends_on(RACK),
    SteeringGearRatioFrontLeft = Var::output("steeringGearRatioFrontLeft", "∂δ/∂ur of the front-left wheel (eq 14)").unit(&RAD_PER_M).depends_on(RACK),
    SteeringGearRatioFrontRight = Var::output("steeringGearRatioFrontRight", "∂δ/∂ur of the front-right wheel (eq 14)").unit(&RAD_PER_M).depends_on(RACK),
    SlipAngleFrontLeft = Var::output("slipAngleFrontLeft", "Slip angle α of the front-left tyre (ISO: Fy < 0 for α > 0)").unit(&RAD).display("deg").depends_on(WHEEL),
    SlipAngleFrontRight = Var::output("slipAngleFrontRight", "Slip angle α of the front-right tyre").unit(&RAD).display("deg").depends_on(WHEEL),
    TyreForceXFrontLeft = Var::output("tyreForceXFrontLeft", "Road-on-tyre force of the front-left wheel along the vehicle x axis (forward)").unit(&N).display("kN").depends_on(WHEEL),
    TyreForceYFrontLeft = Var::output("tyreForceYFrontLeft", "Road-on-tyre force of the front-left wheel along the vehicle y axis (left)").unit(&N).display("kN").depends_on(WHEEL),
    TyreMomentZFrontLeft = Var::output("tyreMomentZFrontLeft", "Road-on-tyre moment of the front-left wheel about the vertical: aligning moment (rolling) and bore torque (standstill)").unit(&N_M).depends_on(WHEEL),
    TyreForceXFrontRight = Var::output("tyreForceXFrontRight", "Road-on-tyre force of the front-right wheel along the vehicle x axis").unit(&N).display("kN").depends_on(WHEEL),
    TyreForceYFrontRight = Var::output("tyreForceYFrontRight", "Road-on-tyre force of the front-right wheel along the vehicle y axis").unit(&N).display("kN").depends_on(WHEEL),
    TyreMomentZFrontRight = Var::output("tyreMomentZFrontRight", "Road-on-tyre moment of the front-right wheel about the vertical").unit(&N_M).depends_on(WHEEL),
    BoreTorqueFrontLeft = Var::output("boreTorqueFrontLeft", "Standstill (Dahl) bore torque of the front-left tyre before blending, −kψ·z").unit(&N_M).depends_on(WHEEL),
    BoreTorqueFrontRight = Var::output("boreTorqueFrontRight", "Standstill (Dahl) bore torque of the front-right tyre before blending").unit(&N_M).depends_on(WHEEL),
    KingpinMomentFrontLeft = Var::output("kingpinMomentFrontLeft", "Moment of the front-left road-on-tyre wrench about the kingpin axis").unit(&N_M).depends_on(WHEEL),
    KingpinMomentFrontRight = Var::output("kingpinMomentFrontRight", "Moment of the front-right road-on-tyre wrench about the kingpin axis").unit(&N_M).depends_on(WHEEL),
    RackForceReference = Var::output("rackForceReference", "Reference rack force Fr by virtual power (eqs 10-14) plus rack friction; positive when it resists +rackPosition").unit(&N).display("kN").depends_on(ALL_INPUTS),
    // parameters: hard points of the left wheel (DOMAIN.md §2.3), the right one mirrored
    LowerBallJointX = Var::parameter("lowerBallJointX", 0.0105, "Lower ball joint Q of the left wheel, x (forward)").unit(&M).range(-1.0, 1.0),
    LowerBallJointY = Var::parameter("lowerBallJointY", 0.7131, "Lower ball joint Q of the left wheel, y (left)").unit(&M).range(0.0, 2.0),
    LowerBallJointZ = Var::parameter("lowerBallJointZ", 0.16, "Lower ball joint Q of the left wheel, z (up from the ground)").unit(&M).range(-0.5, 2.0),
    StrutTopX = Var::parameter("strutTopX", -0.0399, "Strut top mount C of the left wheel, x").unit(&M).range(-1.0, 1.0),
    StrutTopY = Var::parameter("strutTopY", 0.5468, "Strut top mount C of the left wheel, y").unit(&M).range(0.0, 2.0),
    StrutTopZ = Var::parameter("strutTopZ", 0.88, "Strut top mount C of the left wheel, z").unit(&M).range(-0.5, 2.0),
    TieRodOuterX = Var::parameter("tieRodOuterX", -0.1295, "Tie-rod outer point F (steering-arm end) of the left wheel, x").unit(&M).range(-1.0, 1.0),
    TieRodOuterY = Var::parameter("tieRodOuterY", 0.6735, "Tie-rod outer point F of the left wheel, y").unit(&M).range(0.0, 2.0),
    TieRodOuterZ = Var::parameter("tieRodOuterZ", 0.25, "Tie-rod outer point F of the left wheel, z").unit(&M).range(-0.5, 2.0),
    TieRodInnerX = Var::parameter("tieRodInnerX", -0.1295, "Tie-rod inner point W0 of the left wheel at rackPosition = 0, x").unit(&M).range(-1.0, 1.0),
    TieRodInnerY = Var::parameter("tieRodInnerY", 0.36, "Tie-rod inner point W0 of the left wheel at rackPosition = 0, y").unit(&M).range(0.0, 2.0),
    TieRodInnerZ = Var::parameter("tieRodInnerZ", 0.25, "Tie-rod inner point W0 of the left wheel at rackPosition = 0, z").unit(&M).range(-0.5, 2.0),
    ContactPointX = Var::parameter("contactPointX", 0.0, "Tyre contact point of the left wheel at rackPosition = 0, x").unit(&M).range(-1.0, 1.0),
    ContactPointY = Var::parameter("contactPointY", 0.76, "Tyre contact point of the left wheel at rackPosition = 0, y (half track)").unit(&M).range(0.0, 2.0),
    ContactPointZ = Var::parameter("contactPointZ", 0.0, "Tyre contact point of the left wheel at rackPosition = 0, z").unit(&M).range(-0.5, 0.5),
    FrontAxleDistance = Var::parameter("frontAxleDistance", 1.371, "Distance lf from the centre of gravity forward to the front axle (slip kinematics)").unit(&M).range(0.0, 5.0),
    TyreFile = Var::string_parameter("tyreFile", "tires/Sedan_Pac02Tire.tir", "PAC2002 (MF 5.2) tyre property file: a path relative to the FMU's resources folder, or absolute"),
    ParkingFriction = Var::parameter("parkingFriction", 0.9, "Friction coefficient μ of the non-rolling tyre (bore torque limit)").range(0.0, 3.0),
    ContactPatchRadius = Var::parameter("contactPatchRadius", 0.085, "Radius Rc of the circular contact patch: Mmax = (2/3)·μ·Fz·Rc").unit(&M).display("mm").range(0.0, 0.5),
    BoreStiffness = Var::parameter("boreStiffness", 3000.0, "Dahl bore stiffness kψ of the non-rolling tyre").unit(&N_M_PER_RAD).range(1.0, 1e6),
    RackFriction = Var::parameter("rackFriction", 300.0, "Rack and column Coulomb friction Fc, referred to the rack").unit(&N).range(0.0, 1e4),
    RackFrictionSpeed = Var::parameter("rackFrictionSpeed", 0.002, "Smoothing speed v_s of the rack friction Fc·tanh(u̇r/v_s)").unit(&M_PER_S).display("mm/s").range(1e-6, 1.0),
    StandstillBlendSpeed = Var::parameter("standstillBlendSpeed", 0.0, "Wheel speed above which the rolling tyre fully replaces the standstill model; 0 = the tyre file's VXLOW").unit(&M_PER_S).range(0.0, 20.0),
    RackTravelLimit = Var::parameter("rackTravelLimit", 0.08, "|rackPosition| beyond this logs a warning (the kinematics still hold up to the mechanism's reach)").unit(&M).display("mm").range(1e-3, 1.0),
}

pub static MODEL_TYPE: ModelType = ModelType {
    name: "FrontAssembly",
    description: "Front assembly (Nehaoua et al. 2013, section III-B to D): McPherson steering kinematics of both front wheels, PAC2002 tyres, standstill torque with hysteresis, reference rack force by virtual power",
    variables: VARIABLES,
    default_experiment: (0.0, 12.0, 1e-2),
    documentation: "<p>Rack position to steer and camber of both wheels (eqs 1-8, 14), tyre \
        wrench (PAC2002 pure slip from the .tir file in <code>tyreFile</code>), Dahl \
        standstill bore torque with hysteresis, and <code>rackForceReference</code> by \
        virtual power (eqs 10-14), positive when it resists +rackPosition. The tyre file \
        shipped in resources/tires is Project Chrono's Sedan_Pac02Tire.tir (BSD-3, licence \
        beside it).</p>",
    // the default tyreFile is a file of the resources folder
    defaults_need_resources: true,
    resources: SHIPPED_TYRE,
};

/// Warnings reported once per excursion (bit flags).
const W_TRAVEL: u32 = 1;
const W_REACH: u32 = 2;
const W_FZ: u32 = 4;
const W_SLIP: u32 = 8;
const W_CAMBER: u32 = 16;

/// Standstill (parking) model parameters.
#[derive(Clone, Debug)]
struct Parking {
    mu: f64,
    patch_radius: f64,
    stiffness: f64,
    rack_friction: f64,
    friction_speed: f64,
    blend_speed: f64,
}

/// Everything computed from the inputs at one instant.
#[derive(Clone, Copy, Debug, Default)]
struct Eval {
    poses: [Option<Pose>; 2],
    z: [f64; 2],
    alpha: [f64; 2],
    force: [V3; 2],
    moment_z: [f64; 2],
    bore: [f64; 2],
    kingpin_moment: [f64; 2],
    rack_force: f64,
    warnings: u32,
}

pub struct FrontAssembly {
    sides: [Side; 2],
    tyre_model: Pac2002,
    parking: Parking,
    lf: f64,
    travel_limit: f64,
    /// Dahl twist per wheel and the kingpin angle it was last committed at.
    z: [f64; 2],
    delta: [f64; 2],
    warned: u32,
}

/// Builds an instance from validated parameters (the `models!` list calls this).
pub fn create(cfg: &Config<'_>) -> Result<FrontAssembly, String> {
    FrontAssembly::new(cfg)
}

impl FrontAssembly {
    pub fn new(cfg: &Config<'_>) -> Result<FrontAssembly, String> {
        let v = cfg.values;
        let p3 = |x: Vr, y: Vr, z: Vr| V3::new(v[x as usize], v[y as usize], v[z as usize]);
        let points = HardPoints {
            lower_ball_joint: p3(
                Vr::LowerBallJointX,
                Vr::LowerBallJointY,
                Vr::LowerBallJointZ,
            ),
            strut_top: p3(Vr::StrutTopX, Vr::StrutTopY, Vr::StrutTopZ),
            tie_rod_outer: p3(Vr::TieRodOuterX, Vr::TieRodOuterY, Vr::TieRodOuterZ),
            tie_rod_inner: p3(Vr::TieRodInnerX, Vr::TieRodInnerY, Vr::TieRodInnerZ),
            contact_point: p3(Vr::ContactPointX, Vr::ContactPointY, Vr::ContactPointZ),
        };
        let sides = [
            Side::new(&points, true).map_err(|e| format!("hard points: {e}"))?,
            Side::new(&points, false).map_err(|e| format!("hard points: {e}"))?,
        ];
        let file_name = &cfg.strings[Vr::TyreFile as usize];
        let path = cfg.resource_path("tyreFile", file_name)?;
        let file = TireFile::read(&path)?;
        let tyre_model = Pac2002::new(&file);
        let blend = v[Vr::StandstillBlendSpeed as usize];
        let parking = Parking {
            mu: v[Vr::ParkingFriction as usize],
            patch_radius: v[Vr::ContactPatchRadius as usize],
            stiffness: v[Vr::BoreStiffness as usize],
            rack_friction: v[Vr::RackFriction as usize],
            friction_speed: v[Vr::RackFrictionSpeed as usize],
            blend_speed: if blend > 0.0 { blend } else { tyre_model.vxlow },
        };
        if parking.blend_speed <= 0.0 {
            return Err(format!(
                "the tyre file's VXLOW = {} is not > 0; set standstillBlendSpeed",
                tyre_model.vxlow
            ));
        }
        let mut fa = FrontAssembly {
            sides,
            tyre_model,
            parking,
            lf: v[Vr::FrontAxleDistance as usize],
            travel_limit: v[Vr::RackTravelLimit as usize],
            z: [0.0; 2],
            delta: [0.0; 2],
            warned: 0,
        };
        let e = fa.evaluate(v);
        for i in 0..2 {
            fa.delta[i] = e.poses[i].map_or(0.0, |p| p.kingpin_angle);
        }
        Ok(fa)
    }

    pub fn sides(&self) -> &[Side; 2] {
        &self.sides
    }

    /// The Dahl twist after moving the kingpin from the committed angle to `delta`.
    fn dahl(&self, i: usize, delta: f64, psi0: f64) -> f64 {
        if psi0 <= 0.0 {
            return 0.0;
        }
        let z = self.z[i].clamp(-psi0, psi0);
        let d = delta - self.delta[i];
        if d == 0.0 {
            return z;
        }
        let s = d.signum();
        s * psi0 + (z - s * psi0) * (-d.abs() / psi0).exp()
    }

    fn evaluate(&self, v: &[f64]) -> Eval {
        let mut out = Eval::default();
        let ur_in = v[Vr::RackPosition as usize];
        if ur_in.abs() > self.travel_limit {
            out.warnings |= W_TRAVEL;
        }
        let u = v[Vr::LongitudinalSpeed as usize];
        let vy = v[Vr::LateralSpeed as usize];
        let r = v[Vr::YawRate as usize];
        let mu_road = v[Vr::RoadFriction as usize];
        let tyre = self.tyre_model.tire.with_friction_scale(mu_road);
        let m = &self.tyre_model;
        let fz_in = [
            v[Vr::WheelLoadFrontLeft as usize],
            v[Vr::WheelLoadFrontRight as usize],
        ];
        let kappa_in = [
            v[Vr::SlipRatioFrontLeft as usize],
            v[Vr::SlipRatioFrontRight as usize],
        ];
        let mut fr = 0.0;
        for (i, side) in self.sides.iter().enumerate() {
            let (lo, hi) = side.reach;
            let ur = ur_in.clamp(lo, hi);
            if ur != ur_in {
                out.warnings |= W_REACH;
            }
            let pose = side.pose(ur).expect("clamped into the reach");
            out.poses[i] = Some(pose);
            let fz = fz_in[i];
            if fz <= 0.0 {
                // wheel off the ground: no wrench
                continue;
            }
            // contact-point velocity, vehicle then wheel axes
            let c = pose.contact;
            let vx = u - c.y * r;
            let vyc = vy + (self.lf + c.x) * r;
            let (sd, cd) = pose.steer_angle.sin_cos();
            let vxw = cd * vx + sd * vyc;
            let vyw = -sd * vx + cd * vyc;
            let alpha = vyw.atan2(vxw.abs().max(m.vxlow));
            let mirror = m.mirror(side.sign > 0.0);
            let gamma_iso = -side.sign * pose.camber;
            let (fz_c, c1) = m.fz_range.clamp(fz);
            let (a_c, c2) = m.alpha_range.clamp(mirror * alpha);
            let (k_c, c3) = m.kappa_range.clamp(kappa_in[i]);
            let (g_c, c4) = m.gamma_range.clamp(mirror * gamma_iso);
            if c1 {
                out.warnings |= W_FZ;
            }
            if c2 || c3 {
                out.warnings |= W_SLIP;
            }
            if c4 {
                out.warnings |= W_CAMBER;
            }
            // the rolling tyre's share; at standstill it is nil and the tyre is not evaluated
            let w = smoothstep(vxw.abs() / self.parking.blend_speed);
            let (fx_t, fy_t, mz_t) = if w > 0.0 {
                let f = tyre.forces(fz_c, k_c, a_c, g_c);
                (f.fx, mirror * f.fy, mirror * f.mz)
            } else {
                (0.0, 0.0, 0.0)
            };
            // standstill bore torque (Dahl), exact along the path
            let mmax = (2.0 / 3.0) * self.parking.mu * mu_road * fz * self.parking.patch_radius;
            let psi0 = mmax / self.parking.stiffness;
            let z = self.dahl(i, pose.kingpin_angle, psi0);
            let bore = -self.parking.stiffness * z;
            let force = V3::new(w * (cd * fx_t - sd * fy_t), w * (sd * fx_t + cd * fy_t), fz);
            let mz = w * mz_t + (1.0 - w) * bore;
            let kp = side.kingpin_moment(&pose.contact, &force, &V3::new(0.0, 0.0, mz));
            fr -= pose.gear_ratio * kp;
            out.z[i] = z;
            out.alpha[i] = alpha;
            out.force[i] = force;
            out.moment_z[i] = mz;
            out.bore[i] = bore;
            out.kingpin_moment[i] = kp;
        }
        let p = &self.parking;
        fr += p.rack_friction * (v[Vr::RackSpeed as usize] / p.friction_speed).tanh();
        out.rack_force = fr;
        out
    }

    fn write(e: &Eval, v: &mut [f64]) {
        let put = |v: &mut [f64], l: Vr, r: Vr, x: [f64; 2]| {
            v[l as usize] = x[0];
            v[r as usize] = x[1];
        };
        let pose = |i: usize| e.poses[i].expect("both sides evaluated");
        let (pl, pr) = (pose(0), pose(1));
        put(
            v,
            Vr::SteerAngleFrontLeft,
            Vr::SteerAngleFrontRight,
            [pl.steer_angle, pr.steer_angle],
        );
        put(
            v,
            Vr::CamberFrontLeft,
            Vr::CamberFrontRight,
            [pl.camber, pr.camber],
        );
        put(
            v,
            Vr::KingpinAngleFrontLeft,
            Vr::KingpinAngleFrontRight,
            [pl.kingpin_angle, pr.kingpin_angle],
        );
        put(
            v,
            Vr::SteeringGearRatioFrontLeft,
            Vr::SteeringGearRatioFrontRight,
            [pl.gear_ratio, pr.gear_ratio],
        );
        put(v, Vr::SlipAngleFrontLeft, Vr::SlipAngleFrontRight, e.alpha);
        put(
            v,
            Vr::TyreForceXFrontLeft,
            Vr::TyreForceXFrontRight,
            [e.force[0].x, e.force[1].x],
        );
        put(
            v,
            Vr::TyreForceYFrontLeft,
            Vr::TyreForceYFrontRight,
            [e.force[0].y, e.force[1].y],
        );
        put(
            v,
            Vr::TyreMomentZFrontLeft,
            Vr::TyreMomentZFrontRight,
            e.moment_z,
        );
        put(v, Vr::BoreTorqueFrontLeft, Vr::BoreTorqueFrontRight, e.bore);
        put(
            v,
            Vr::KingpinMomentFrontLeft,
            Vr::KingpinMomentFrontRight,
            e.kingpin_moment,
        );
        v[Vr::RackForceReference as usize] = e.rack_force;
    }

    fn report(&mut self, e: &Eval, v: &[f64], t: f64, log: &mut dyn Log) {
        let new = e.warnings & !self.warned;
        let ur = v[Vr::RackPosition as usize];
        if new & W_TRAVEL != 0 {
            log.log(
                Severity::Warning,
                format_args!(
                    "rackPosition = {ur} m exceeds rackTravelLimit = {} m at t = {t} s",
                    self.travel_limit
                ),
            );
        }
        if new & W_REACH != 0 {
            let (lo, hi) = (
                self.sides[0].reach.0.max(self.sides[1].reach.0),
                self.sides[0].reach.1.min(self.sides[1].reach.1),
            );
            log.log(Severity::Warning, format_args!(
                "rackPosition = {ur} m is outside the steering mechanism's reach [{lo:.4}, {hi:.4}] m at t = {t} s; the kinematics are clamped"));
        }
        let m = &self.tyre_model;
        if new & W_FZ != 0 {
            log.log(Severity::Warning, format_args!(
                "wheel load ({}, {}) N outside the tyre file's [FZMIN, FZMAX] = [{}, {}] N at t = {t} s; clamped for the tyre forces",
                v[Vr::WheelLoadFrontLeft as usize], v[Vr::WheelLoadFrontRight as usize], m.fz_range.min, m.fz_range.max));
        }
        if new & W_SLIP != 0 {
            log.log(Severity::Warning, format_args!(
                "slip outside the tyre file's ranges (slip angles ({:.4}, {:.4}) rad vs [ALPMIN, ALPMAX] = [{}, {}], slip ratios vs [KPUMIN, KPUMAX] = [{}, {}]) at t = {t} s; clamped",
                e.alpha[0], e.alpha[1], m.alpha_range.min, m.alpha_range.max, m.kappa_range.min, m.kappa_range.max));
        }
        if new & W_CAMBER != 0 {
            log.log(Severity::Warning, format_args!(
                "camber outside the tyre file's [CAMMIN, CAMMAX] = [{}, {}] rad at t = {t} s; clamped for the tyre forces",
                m.gamma_range.min, m.gamma_range.max));
        }
        self.warned = e.warnings;
    }
}

impl Model for FrontAssembly {
    /// Commits the Dahl state at the communication point (the path up to the current
    /// inputs); the inputs are then held, so nothing moves during the step.
    fn step(
        &mut self,
        values: &mut [f64],
        t: f64,
        _h: f64,
        log: &mut dyn Log,
    ) -> Result<(), StepError> {
        let e = self.evaluate(values);
        if !e.rack_force.is_finite() {
            log.log(
                Severity::Error,
                format_args!("rackForceReference is not finite at t = {t} s"),
            );
            return Err(StepError::Error);
        }
        self.report(&e, values, t, log);
        for i in 0..2 {
            if let Some(p) = e.poses[i] {
                self.z[i] = e.z[i];
                self.delta[i] = p.kingpin_angle;
            }
        }
        Self::write(&e, values);
        Ok(())
    }

    fn update_outputs(&self, values: &mut [f64]) {
        let e = self.evaluate(values);
        Self::write(&e, values);
    }

    fn save_state(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&self.z);
        out.extend_from_slice(&self.delta);
        out.push(f64::from(self.warned));
    }

    fn restore_state(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        let data = saved.slice(5)?;
        if data.iter().any(|x| !x.is_finite()) {
            return Err("state holds non-finite values".into());
        }
        self.z = [data[0], data[1]];
        self.delta = [data[2], data[3]];
        self.warned = data[4] as u32;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::front_geometry::rack_force;

    struct NoLog;
    impl Log for NoLog {
        fn log(&mut self, _: Severity, _: std::fmt::Arguments<'_>) {}
    }

    fn resources() -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources")
    }

    fn model_with(values: &[f64]) -> FrontAssembly {
        let strings = MODEL_TYPE.start_strings();
        let res = resources();
        let cfg = Config {
            values,
            strings: &strings,
            resources: Some(&res),
        };
        FrontAssembly::new(&cfg).unwrap()
    }

    /// Virtual power (eq 10) with finite displacements, independent of eq (14): for random
    /// rack positions and wrenches, Fr·Δur = −(virtual work of both wrenches).
    #[test]
    fn virtual_power_holds_with_finite_displacements() {
        let fa = model_with(&MODEL_TYPE.start_values());
        let sides = fa.sides();
        let mut seed = 0x1234_5678_9abc_def0u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..200 {
            let ur = 0.075 * rnd();
            let forces = [
                V3::new(3e3 * rnd(), 4e3 * rnd(), 4e3 + 1e3 * rnd()),
                V3::new(3e3 * rnd(), 4e3 * rnd(), 4e3 + 1e3 * rnd()),
            ];
            let moments = [
                V3::new(0.0, 0.0, 200.0 * rnd()),
                V3::new(50.0 * rnd(), 30.0 * rnd(), 200.0 * rnd()),
            ];
            let poses = [sides[0].pose(ur).unwrap(), sides[1].pose(ur).unwrap()];
            let fr = rack_force(&poses, sides, &forces, &moments);
            // virtual work of both wrenches for the finite rack displacement ±h, per
            // unit of displacement; Richardson extrapolation removes the O(h²) term
            let work_rate = |h: f64| {
                let mut work = 0.0;
                for i in 0..2 {
                    let s = &sides[i];
                    let d1 = s.kingpin_angle(ur - h).unwrap();
                    let d2 = s.kingpin_angle(ur + h).unwrap();
                    // the wrench acts at the contact point carried by the knuckle
                    let c1 = s.contact_at(d1);
                    let c2 = s.contact_at(d2);
                    work += forces[i].dot(&(c2 - c1)) + moments[i].dot(&(s.e * (d2 - d1)));
                }
                work / (2.0 * h)
            };
            let h = 1e-4;
            let rate = (4.0 * work_rate(h / 2.0) - work_rate(h)) / 3.0;
            assert!(
                (fr + rate).abs() <= 1e-9 * fr.abs().max(rate.abs()),
                "Fr = {fr}, work per Δur = {rate}"
            );
        }
    }

    #[test]
    fn jacking_alone_centres_the_rack() {
        // vertical loads only (no bore friction, no rack friction): restoring everywhere
        let mut v = MODEL_TYPE.start_values();
        v[Vr::ParkingFriction as usize] = 0.0;
        v[Vr::RackFriction as usize] = 0.0;
        let fa = model_with(&v);
        for ur in [-0.06, -0.02, 0.02, 0.06] {
            v[Vr::RackPosition as usize] = ur;
            let e = fa.evaluate(&v);
            assert!(e.rack_force * ur > 0.0, "ur {ur}: Fr {}", e.rack_force);
        }
    }

    #[test]
    fn dahl_is_exact_along_the_path() {
        // the same path in 1 or 100 commits gives the same twist
        let v = MODEL_TYPE.start_values();
        let mut a = model_with(&v);
        let mut b = model_with(&v);
        let mut vv = v.clone();
        vv[Vr::RackPosition as usize] = -0.01;
        a.step(&mut vv, 0.0, 1.0, &mut NoLog).unwrap();
        for k in 1..=100 {
            let mut w = v.clone();
            w[Vr::RackPosition as usize] = -0.01 * k as f64 / 100.0;
            b.step(&mut w, 0.0, 0.01, &mut NoLog).unwrap();
        }
        assert!((a.z[0] - b.z[0]).abs() < 1e-12 && (a.z[1] - b.z[1]).abs() < 1e-12);
        assert!(a.z[0] > 0.0);
    }
}
