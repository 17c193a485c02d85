//! `EpsPlant`: the EPS simulator dynamics of paper §III-E, eqs (15)–(24).
//!
//! State `x = [θ̇c, θc, u̇r, ur]` (column speed and angle, rack speed and position).
//! Two load configurations (`rackLoad`):
//! * `loadMotor` (default, eq 24): the load motor drives the rack through belt and ball
//!   screw; inputs `[Td, ia, il]`, the rack force `Fr` is an output computed from the
//!   screw side of eq (22).
//! * `external` (eq 20): no load motor; `Fr` is the input `rackForceExternal`.
//!
//! Corrections of DOMAIN.md §1.1 are applied: `B = [0, 0, +Na·kt,a/(rp·meq), 0]ᵀ`, and
//! `m′eq = p·meq/(2πη) + (2π/p)(Js + Nl²Jl)`, `β′eq = p·βeq/(2πη) + (2π/p)(βs + Nl²βl)`.
//!
//! Sign conventions: `Fr` is the load on the rack, positive when it resists +ur (it enters
//! eq 18 as `−Fr`); a positive `loadCurrent` pushes the rack towards +ur and so produces a
//! negative `Fr` (quasi-statically `Fr ≈ −(2πη·Nl·kt,l/p)·il`).
//!
//! Integration: by default the exact zero-order-hold discretisation
//! `[Φ Γ; 0 I] = exp([A B; 0 0]·h)` (the inputs are piecewise constant between
//! communication points, so the result does not depend on the internal step); RK4 (the
//! paper's integrator) is available for comparison.

use std::f64::consts::PI;

use nalgebra::{SMatrix, SVector};

use super::contract::units::*;
use super::load_drive::{BELT_RATIO, SCREW_LEAD};
use super::contract::{Config, Log, Model, ModelType, Severity, StateReader, StepError, Var};

crate::declare_enum! {
    pub enum RackLoad as RACK_LOAD = "RackLoad" {
        LoadMotor = 1, "loadMotor", "Load motor, belt and ball screw on the rack (eq 24); rackForce is computed";
        External = 2, "external", "No load motor; the rack load is the input rackForceExternal (eq 20)";
    }
}

crate::declare_enum! {
    pub enum IntegrationMethod as INTEGRATION_METHOD = "IntegrationMethod" {
        ExactZeroOrderHold = 1, "exactZeroOrderHold", "Exact discretisation for inputs held over the step (matrix exponential)";
        RungeKutta4 = 2, "rungeKutta4", "Classical Runge-Kutta 4 at integrationStep, as in the paper";
    }
}


/// Parameters of the column and rack side (DOMAIN.md §1.4 set A), shared by the models of
/// eq (20) (EpsPlant, Observer) so that a master can set both from one parameter set.
pub const COLUMN_INERTIA: Var = Var::parameter(
    "columnInertia",
    0.04,
    "Steering wheel and column inertia Jc",
)
.unit(&KG_M2)
.range(1e-5, 10.0);
pub const COLUMN_DAMPING: Var =
    Var::parameter("columnDamping", 0.361001, "Column viscous damping βc")
        .unit(&N_M_S_PER_RAD)
        .range(0.0, 100.0);
pub const TORSION_BAR_STIFFNESS: Var =
    Var::parameter("torsionBarStiffness", 172.0, "Torsion-bar stiffness Kc")
        .unit(&N_M_PER_RAD)
        .range(1.0, 1e5);
pub const PINION_RADIUS: Var = Var::parameter("pinionRadius", 0.0071, "Pinion radius rp")
    .unit(&M)
    .display("mm")
    .range(1e-3, 0.05);
pub const RACK_MASS: Var = Var::parameter("rackMass", 32.0, "Rack mass with reflected wheels mr")
    .unit(&KG)
    .range(0.1, 1000.0);
pub const RACK_DAMPING: Var = Var::parameter("rackDamping", 3820.0, "Rack viscous damping βr")
    .unit(&N_S_PER_M)
    .range(0.0, 1e6);
pub const ASSIST_MOTOR_INERTIA: Var =
    Var::parameter("assistMotorInertia", 4.5e-4, "Assist motor inertia Ja")
        .unit(&KG_M2)
        .range(0.0, 1.0);
pub const ASSIST_MOTOR_DAMPING: Var = Var::parameter(
    "assistMotorDamping",
    2.608437e-3,
    "Assist motor viscous damping βa",
)
.unit(&N_M_S_PER_RAD)
.range(0.0, 10.0);
pub const ASSIST_GEAR_RATIO: Var = Var::parameter(
    "assistGearRatio",
    15.93369,
    "Assist motor to pinion reduction ratio Na",
)
.range(0.1, 1000.0);
pub const ASSIST_MOTOR_TORQUE_CONSTANT: Var = Var::parameter(
    "assistMotorTorqueConstant",
    0.05,
    "Assist motor torque constant kt,a",
)
.unit(&N_M_PER_A)
.range(0.0, 10.0);

crate::declare_variables! {
    Time = Var::time(),
    // inputs
    DriverTorque = Var::input("driverTorque", 0.0, "Driver torque Td on the steering wheel (eq 15)").unit(&N_M),
    AssistCurrent = Var::input("assistCurrent", 0.0, "Assist motor current ia (eq 17)").unit(&A),
    LoadCurrent = Var::input("loadCurrent", 0.0, "Load motor current il (eq 22); positive pushes the rack towards +rackPosition").unit(&A),
    RackForceExternal = Var::input("rackForceExternal", 0.0, "Rack load Fr when rackLoad = external (eq 20), positive resisting +rackPosition; ignored otherwise").unit(&N).display("kN"),
    // outputs
    SteeringWheelAngle = Var::output("steeringWheelAngle", "Steering-wheel (column) angle θc").unit(&RAD).display("deg"),
    SteeringWheelSpeed = Var::output("steeringWheelSpeed", "Steering-wheel (column) speed dθc/dt").unit(&RAD_PER_S).display("deg/s"),
    RackPosition = Var::output("rackPosition", "Rack position ur, positive towards the vehicle's left (steers right)").unit(&M).display("mm"),
    RackSpeed = Var::output("rackSpeed", "Rack speed dur/dt").unit(&M_PER_S).display("mm/s"),
    TorsionBarTorque = Var::output("torsionBarTorque", "Torsion-bar (torque-sensor) torque Tcc = Kc (θc − ur/rp) (eq 16)").unit(&N_M),
    RackForce = Var::output("rackForce", "Load force on the rack Fr, positive resisting +rackPosition (eqs 18-22); from the screw side with rackLoad = loadMotor, equal to rackForceExternal otherwise").unit(&N).display("kN").depends_on(&["assistCurrent", "loadCurrent", "rackForceExternal"]),
    RackAcceleration = Var::output("rackAcceleration", "Rack acceleration d²ur/dt²").unit(&M_PER_S2).depends_on(&["assistCurrent", "loadCurrent", "rackForceExternal"]),
    AssistMotorAngle = Var::output("assistMotorAngle", "Assist motor angle θa = (Na/rp) ur (eq 17)").unit(&RAD).display("deg"),
    AssistMotorSpeed = Var::output("assistMotorSpeed", "Assist motor speed dθa/dt").unit(&RAD_PER_S).display("rpm"),
    LoadMotorAngle = Var::output("loadMotorAngle", "Load motor angle θl = Nl (2π/p) ur (eq 22)").unit(&RAD).display("deg"),
    LoadMotorSpeed = Var::output("loadMotorSpeed", "Load motor speed dθl/dt").unit(&RAD_PER_S).display("rpm"),
    RackEndStopReached = Var::bool_output("rackEndStopReached", "True while |rackPosition| exceeds rackTravelLimit (a warning is logged when it starts)"),
    // calculated from the parameters
    LoadForceGain = Var::calculated_parameter("loadForceGain", "Quasi-static rack force per load-motor current, dFr/dil = −2πη·Nl·kt,l/p (negative: a positive current pushes the rack towards +rackPosition)").unit(&N_PER_A),
    RackEquivalentMass = Var::calculated_parameter("rackEquivalentMass", "meq = mr + Na²·Ja/rp² (eq 19)").unit(&KG),
    RackEquivalentDamping = Var::calculated_parameter("rackEquivalentDamping", "βeq = βr + Na²·βa/rp² (eq 19)").unit(&N_S_PER_M),
    // parameters: DOMAIN.md §1.4 set A and §1.5
    ColumnInertia = COLUMN_INERTIA,
    ColumnDamping = COLUMN_DAMPING,
    TorsionBarStiffness = TORSION_BAR_STIFFNESS,
    PinionRadius = PINION_RADIUS,
    RackMass = RACK_MASS,
    RackDamping = RACK_DAMPING,
    AssistMotorInertia = ASSIST_MOTOR_INERTIA,
    AssistMotorDamping = ASSIST_MOTOR_DAMPING,
    AssistGearRatio = ASSIST_GEAR_RATIO,
    AssistMotorTorqueConstant = ASSIST_MOTOR_TORQUE_CONSTANT,
    LoadMotorInertia = Var::parameter("loadMotorInertia", 1.5e-4, "Load motor inertia Jl").unit(&KG_M2).range(0.0, 1.0),
    LoadMotorDamping = Var::parameter("loadMotorDamping", 1e-3, "Load motor viscous damping βl").unit(&N_M_S_PER_RAD).range(0.0, 10.0),
    ScrewInertia = Var::parameter("screwInertia", 1.5e-4, "Ball-screw inertia Js").unit(&KG_M2).range(0.0, 1.0),
    ScrewDamping = Var::parameter("screwDamping", 1e-3, "Ball-screw viscous damping βs").unit(&N_M_S_PER_RAD).range(0.0, 10.0),
    BeltRatio = BELT_RATIO,
    ScrewLead = SCREW_LEAD,
    ScrewEfficiency = Var::parameter("screwEfficiency", 0.9, "Ball-screw efficiency η").range(0.1, 1.0),
    LoadMotorTorqueConstant = Var::parameter("loadMotorTorqueConstant", 0.8, "Load motor torque constant kt,l").unit(&N_M_PER_A).range(0.0, 100.0),
    RackTravelLimit = Var::parameter("rackTravelLimit", 0.08, "Rack end stop: |rackPosition| beyond this raises rackEndStopReached and a warning").unit(&M).display("mm").range(1e-3, 1.0),
    SteeringWheelAngleInitial = Var::parameter("steeringWheelAngleInitial", 0.0, "Initial steering-wheel angle").unit(&RAD).display("deg").range(-20.0, 20.0),
    SteeringWheelSpeedInitial = Var::parameter("steeringWheelSpeedInitial", 0.0, "Initial steering-wheel speed").unit(&RAD_PER_S).display("deg/s").range(-100.0, 100.0),
    RackPositionInitial = Var::parameter("rackPositionInitial", 0.0, "Initial rack position").unit(&M).display("mm").range(-0.2, 0.2),
    RackSpeedInitial = Var::parameter("rackSpeedInitial", 0.0, "Initial rack speed").unit(&M_PER_S).display("mm/s").range(-2.0, 2.0),
    RackLoad = Var::enum_parameter("rackLoad", &RACK_LOAD, 1, "What loads the rack: the load motor (eq 24) or an external force (eq 20)"),
    IntegrationMethod = Var::enum_parameter("integrationMethod", &INTEGRATION_METHOD, 1, "Internal integrator: exact zero-order hold (default; exact for inputs held over a step) or RK4"),
    IntegrationStep = Var::parameter("integrationStep", 1e-3, "Internal integration step; communication steps are split into steps of this length and a shorter remainder").unit(&S).display("ms").range(1e-6, 1.0),
    LoadSideMass = Var::calculated_parameter("loadSideMass", "Load-side inertia at the rack, ml = (2π/p)²·η·(Js + Nl²·Jl): the screw side of eq (22) is Fr = ml·ür + bl·u̇r + loadForceGain·il").unit(&KG),
    LoadSideDamping = Var::calculated_parameter("loadSideDamping", "Load-side damping at the rack, bl = (2π/p)²·η·(βs + Nl²·βl)").unit(&N_S_PER_M),
}

pub static MODEL_TYPE: ModelType = ModelType {
    name: "EpsPlant",
    description: "Electric power steering simulator dynamics (Nehaoua et al. 2013, eqs 15-24): column, torsion bar, assist motor, rack, ball screw, belt and load motor",
    variables: VARIABLES,
    default_experiment: (0.0, 2.0, 1e-3),
    documentation: "<p>State x = [θ̇c, θc, u̇r, ur]. With <code>rackLoad = loadMotor</code> the \
        inputs are driverTorque, assistCurrent and loadCurrent (eq 24) and rackForce is \
        computed from the screw side of eq 22; with <code>rackLoad = external</code> the \
        rack load is the input rackForceExternal (eq 20).</p>\
        <p>rackForce is positive when it resists +rackPosition; a positive loadCurrent \
        pushes the rack towards +rackPosition (negative rackForce).</p>",
    defaults_need_resources: false,
    resources: &[],
};

const N_X: usize = 4;
const N_U: usize = 3;
type Mat4 = SMatrix<f64, N_X, N_X>;
type Mat43 = SMatrix<f64, N_X, N_U>;
type Vec4 = SVector<f64, N_X>;
type Vec3 = SVector<f64, N_U>;

/// Physical parameters of eqs (15)–(24).
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    pub jc: f64,
    pub bc: f64,
    pub kc: f64,
    pub rp: f64,
    pub mr: f64,
    pub br: f64,
    pub ja: f64,
    pub ba: f64,
    pub na: f64,
    pub kta: f64,
    pub jl: f64,
    pub bl: f64,
    pub js: f64,
    pub bs: f64,
    pub nl: f64,
    pub p: f64,
    pub eta: f64,
    pub ktl: f64,
}

impl Params {
    pub fn from_values(v: &[f64]) -> Params {
        let g = |vr: Vr| v[vr as usize];
        Params {
            jc: g(Vr::ColumnInertia),
            bc: g(Vr::ColumnDamping),
            kc: g(Vr::TorsionBarStiffness),
            rp: g(Vr::PinionRadius),
            mr: g(Vr::RackMass),
            br: g(Vr::RackDamping),
            ja: g(Vr::AssistMotorInertia),
            ba: g(Vr::AssistMotorDamping),
            na: g(Vr::AssistGearRatio),
            kta: g(Vr::AssistMotorTorqueConstant),
            jl: g(Vr::LoadMotorInertia),
            bl: g(Vr::LoadMotorDamping),
            js: g(Vr::ScrewInertia),
            bs: g(Vr::ScrewDamping),
            nl: g(Vr::BeltRatio),
            p: g(Vr::ScrewLead),
            eta: g(Vr::ScrewEfficiency),
            ktl: g(Vr::LoadMotorTorqueConstant),
        }
    }

    /// From any model that declares (some of) these parameters by EpsPlant's names; the
    /// others take EpsPlant's defaults.
    pub fn from_named(model: &ModelType, v: &[f64]) -> Params {
        let mut all = MODEL_TYPE.start_values();
        for (i, var) in MODEL_TYPE.variables.iter().enumerate() {
            if let Some(j) = model.var_index(var.name) {
                all[i] = v[j];
            }
        }
        Params::from_values(&all)
    }

    pub fn defaults() -> Params {
        Params::from_values(&MODEL_TYPE.start_values())
    }

    /// meq, βeq of eq (19).
    pub fn rack_equivalent(&self) -> (f64, f64) {
        let r = self.na * self.na / (self.rp * self.rp);
        (self.mr + r * self.ja, self.br + r * self.ba)
    }

    /// Screw/belt/load-motor inertia and damping reflected to the screw angle.
    fn screw_side(&self) -> (f64, f64) {
        let n2 = self.nl * self.nl;
        (self.js + n2 * self.jl, self.bs + n2 * self.bl)
    }

    /// m′eq, β′eq of eq (23), corrected as in DOMAIN.md §1.1.
    pub fn simulator_equivalent(&self) -> (f64, f64) {
        let (meq, beq) = self.rack_equivalent();
        let (js, bs) = self.screw_side();
        let k = self.p / (2.0 * PI * self.eta);
        let g = 2.0 * PI / self.p;
        (k * meq + g * js, k * beq + g * bs)
    }

    /// Rows 1 and 2 of A (column), shared by eqs (20) and (24).
    fn column_rows(&self, a: &mut Mat4) {
        a[(0, 0)] = -self.bc / self.jc;
        a[(0, 1)] = -self.kc / self.jc;
        a[(0, 3)] = self.kc / (self.rp * self.jc);
        a[(1, 0)] = 1.0;
        a[(3, 2)] = 1.0;
    }

    /// A, B, D of eq (20): ẋ = A x + B ia + D [Td, Fr].
    pub fn matrices_eq20(&self) -> (Mat4, Vec4, SMatrix<f64, 4, 2>) {
        let (meq, beq) = self.rack_equivalent();
        let mut a = Mat4::zeros();
        self.column_rows(&mut a);
        a[(2, 1)] = self.kc / (self.rp * meq);
        a[(2, 2)] = -beq / meq;
        a[(2, 3)] = -self.kc / (self.rp * self.rp * meq);
        let mut b = Vec4::zeros();
        b[2] = self.na * self.kta / (self.rp * meq);
        let mut d = SMatrix::<f64, 4, 2>::zeros();
        d[(0, 0)] = 1.0 / self.jc;
        d[(2, 1)] = -1.0 / meq;
        (a, b, d)
    }

    /// As, Bs of eq (24): ẋ = As x + Bs [Td, ia, il].
    pub fn matrices_eq24(&self) -> (Mat4, Mat43) {
        let (m2, b2) = self.simulator_equivalent();
        let k = self.p / (2.0 * PI * self.eta);
        let mut a = Mat4::zeros();
        self.column_rows(&mut a);
        a[(2, 1)] = k * self.kc / (self.rp * m2);
        a[(2, 2)] = -b2 / m2;
        a[(2, 3)] = -k * self.kc / (self.rp * self.rp * m2);
        let mut b = Mat43::zeros();
        b[(0, 0)] = 1.0 / self.jc;
        b[(2, 1)] = k * self.na * self.kta / (self.rp * m2);
        b[(2, 2)] = self.nl * self.ktl / m2;
        (a, b)
    }

    /// Rack force from the screw side of eq (22), given rack speed, acceleration and il:
    /// `Fr = (2πη/p)·[(2π/p)(Js + Nl²Jl)·ür + (2π/p)(βs + Nl²βl)·u̇r − Nl·kt,l·il]`.
    pub fn rack_force_screw_side(&self, rack_speed: f64, rack_accel: f64, il: f64) -> f64 {
        let (js, bs) = self.screw_side();
        let g = 2.0 * PI / self.p;
        (2.0 * PI * self.eta / self.p)
            * (g * js * rack_accel + g * bs * rack_speed - self.nl * self.ktl * il)
    }
}

/// The plant with its discretisation.
pub struct EpsPlant {
    pub params: Params,
    /// External rack load (eq 20) instead of the load motor (eq 24).
    external: bool,
    rk4: bool,
    /// Continuous-time system ẋ = a x + b u; u = [Td, ia, il] or [Td, Fr, ia].
    a: Mat4,
    b: Mat43,
    h: f64,
    /// The communication step that is one ZOH step (h; NaN with RK4, never equal).
    one_zoh_step: f64,
    /// `[Φ Γ]` for one internal step.
    step: ZohColumns,
    /// Discretisation cached for the last remainder step length (variable steps).
    rem_h: f64,
    rem: ZohColumns,
    x: Vec4,
    out: OutputCoefficients,
    /// loadForceGain, meq, βeq, ml, bl (calculated parameters).
    calculated: [f64; 5],
    travel_limit: f64,
    at_end_stop: bool,
}

/// `[Φ Γ]` column by column (`[f64; 4]` each, so that two rows go in one SIMD register).
type ZohColumns = [[f64; N_X]; N_X + N_U];

fn zoh_columns(phi: &Mat4, gamma: &Mat43) -> ZohColumns {
    std::array::from_fn(|j| {
        std::array::from_fn(|i| {
            if j < N_X {
                phi[(i, j)]
            } else {
                gamma[(i, j - N_X)]
            }
        })
    })
}

/// `x`, read element by element as it was stored.
///
/// Each step loads the state the previous step stored, and the CPU forwards a load from
/// its store buffer only if the load lies within one earlier store. The compiler stores
/// the new state as two 16-byte pairs but, knowing the bytes around each element are
/// readable, would load `x₁` as the pair `[x₁, x₂]` straddling both, which waits for the
/// stores to reach the cache (a third of the step's time). Through `black_box` the
/// reference carries no such knowledge, so each element is loaded alone.
#[inline(always)]
fn load_exact(x: &Vec4) -> &Vec4 {
    std::hint::black_box(x)
}

/// `x⁺ = Φ x + Γ u` without temporaries; the sums run in the order of nalgebra's
/// `Φ * x + Γ * u` (column by column, then the two added), so the results are the same to
/// the bit.
#[inline(always)]
fn zoh_update(m: &ZohColumns, x: &Vec4, u: &Vec3) -> Vec4 {
    let axpy = |acc: &mut [f64; N_X], c: &[f64; N_X], s: f64| {
        for i in 0..N_X {
            acc[i] += c[i] * s;
        }
    };
    let mut px = m[0].map(|c| c * x[0]);
    axpy(&mut px, &m[1], x[1]);
    axpy(&mut px, &m[2], x[2]);
    axpy(&mut px, &m[3], x[3]);
    let mut gu = m[4].map(|c| c * u[0]);
    axpy(&mut gu, &m[5], u[1]);
    axpy(&mut gu, &m[6], u[2]);
    Vec4::new(px[0] + gu[0], px[1] + gu[1], px[2] + gu[2], px[3] + gu[3])
}

/// What the outputs need beyond the state, computed once from the parameters (the
/// getters then multiply and add, as a hand-written FMU does).
struct OutputCoefficients {
    kc: f64,
    rp: f64,
    /// Row 2 (the rack's) of A and B: the rack acceleration.
    a2: [f64; N_X],
    b2: [f64; N_U],
    /// rackForce of eq (22), screw side: `f·((gj·ür + gb·u̇r) − nk·il)`.
    f: f64,
    gj: f64,
    gb: f64,
    nk: f64,
    /// Rack position to assist- and load-motor angle.
    ka: f64,
    kl: f64,
}

impl OutputCoefficients {
    fn new(p: &Params, a: &Mat4, b: &Mat43) -> OutputCoefficients {
        let (js, bs) = p.screw_side();
        let g = 2.0 * PI / p.p;
        OutputCoefficients {
            kc: p.kc,
            rp: p.rp,
            a2: [a[(2, 0)], a[(2, 1)], a[(2, 2)], a[(2, 3)]],
            b2: [b[(2, 0)], b[(2, 1)], b[(2, 2)]],
            f: 2.0 * PI * p.eta / p.p,
            gj: g * js,
            gb: g * bs,
            nk: p.nl * p.ktl,
            ka: p.na / p.rp,
            kl: p.nl * 2.0 * PI / p.p,
        }
    }
}

/// `[Φ Γ] = first 4 rows of exp([A B; 0 0] h)`: the exact discretisation of
/// ẋ = A x + B u with u held over h. Static sizes: no allocation.
pub fn zoh(a: &Mat4, b: &Mat43, h: f64) -> (Mat4, Mat43) {
    let mut m = SMatrix::<f64, 7, 7>::zeros();
    m.fixed_view_mut::<4, 4>(0, 0).copy_from(&(a * h));
    m.fixed_view_mut::<4, 3>(0, 4).copy_from(&(b * h));
    let e = m.exp();
    (
        e.fixed_view::<4, 4>(0, 0).into_owned(),
        e.fixed_view::<4, 3>(0, 4).into_owned(),
    )
}

/// Builds an instance from validated parameters (the `models!` list calls this).
pub fn create(cfg: &Config<'_>) -> Result<EpsPlant, String> {
    EpsPlant::new(cfg.values)
}

impl EpsPlant {
    /// Builds the plant from a full value vector (parameters validated against their
    /// declared ranges by the caller; enumerations are checked here).
    pub fn new(v: &[f64]) -> Result<EpsPlant, String> {
        let params = Params::from_values(v);
        let load = RackLoad::from_value(Vr::RackLoad.name(), v[Vr::RackLoad as usize])?;
        let method = IntegrationMethod::from_value(
            Vr::IntegrationMethod.name(),
            v[Vr::IntegrationMethod as usize],
        )?;
        let external = load == RackLoad::External;
        let rk4 = method == IntegrationMethod::RungeKutta4;
        let (a, b) = if external {
            let (a, bia, d) = params.matrices_eq20();
            let mut b = Mat43::zeros();
            b.set_column(0, &d.column(0));
            b.set_column(1, &d.column(1));
            b.set_column(2, &bia);
            (a, b)
        } else {
            params.matrices_eq24()
        };
        let h = v[Vr::IntegrationStep as usize];
        let (phi, gamma) = zoh(&a, &b, h);
        if !(phi.iter().all(|x| x.is_finite()) && gamma.iter().all(|x| x.is_finite())) {
            return Err(format!(
                "the discretised system is not finite for integrationStep = {h} s with these parameters"
            ));
        }
        let x = Vec4::new(
            v[Vr::SteeringWheelSpeedInitial as usize],
            v[Vr::SteeringWheelAngleInitial as usize],
            v[Vr::RackSpeedInitial as usize],
            v[Vr::RackPositionInitial as usize],
        );
        let (meq, beq) = params.rack_equivalent();
        let calculated = [
            params.rack_force_screw_side(0.0, 0.0, 1.0),
            meq,
            beq,
            params.rack_force_screw_side(0.0, 1.0, 0.0),
            params.rack_force_screw_side(1.0, 0.0, 0.0),
        ];
        Ok(EpsPlant {
            calculated,
            out: OutputCoefficients::new(&params, &a, &b),
            params,
            external,
            rk4,
            a,
            b,
            h,
            one_zoh_step: if rk4 { f64::NAN } else { h },
            step: zoh_columns(&phi, &gamma),
            rem_h: f64::NAN,
            rem: [[0.0; N_X]; N_X + N_U],
            x,
            travel_limit: v[Vr::RackTravelLimit as usize],
            at_end_stop: false,
        })
    }

    pub fn state(&self) -> [f64; 4] {
        [self.x[0], self.x[1], self.x[2], self.x[3]]
    }

    /// The continuous-time matrices in use: (A, B) with u = [Td, ia, il] (load motor) or
    /// [Td, Fr, ia] (external).
    pub fn system(&self) -> (Mat4, Mat43) {
        (self.a, self.b)
    }

    #[inline(always)]
    fn input(&self, v: &[f64]) -> Vec3 {
        let v = &v[..N_VARS];
        let td = v[Vr::DriverTorque as usize];
        let ia = v[Vr::AssistCurrent as usize];
        if self.external {
            Vec3::new(td, v[Vr::RackForceExternal as usize], ia)
        } else {
            Vec3::new(td, ia, v[Vr::LoadCurrent as usize])
        }
    }

    fn rk4_step(&mut self, u: &Vec3, h: f64) {
        let f = |x: &Vec4| self.a * x + self.b * u;
        let x = self.x;
        let k1 = f(&x);
        let k2 = f(&(x + k1 * (h / 2.0)));
        let k3 = f(&(x + k2 * (h / 2.0)));
        let k4 = f(&(x + k3 * h));
        self.x = x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }

    /// Integrates over `h_total` with the input held constant (the general case: RK4,
    /// several internal steps, a remainder).
    #[inline(never)]
    fn advance(&mut self, u: &Vec3, h_total: f64) {
        // whole internal steps, then a shorter remainder
        let (full, rem) = super::contract::internal_steps(h_total, self.h);
        for _ in 0..full {
            if self.rk4 {
                self.rk4_step(u, self.h);
            } else {
                self.x = zoh_update(&self.step, &self.x, u);
            }
        }
        if let Some(rem) = rem {
            if self.rk4 {
                self.rk4_step(u, rem);
            } else {
                if rem != self.rem_h {
                    let (p, g) = zoh(&self.a, &self.b, rem);
                    self.rem = zoh_columns(&p, &g);
                    self.rem_h = rem;
                }
                self.x = zoh_update(&self.rem, &self.x, u);
            }
        }
    }
}

#[cold]
#[inline(never)]
fn not_finite(log: &mut dyn Log, t: f64) -> StepError {
    log.log(
        Severity::Error,
        format_args!("state is no longer finite at t = {t} s"),
    );
    StepError::Error
}

#[cold]
#[inline(never)]
fn end_stop_warning(log: &mut dyn Log, position: f64, limit: f64, t: f64) {
    log.log(
        Severity::Warning,
        format_args!(
            "rackPosition = {position:.6} m exceeds rackTravelLimit = {limit} m at t = {t} s (no end stop is modelled)"
        ),
    );
}

impl Model for EpsPlant {
    fn step(
        &mut self,
        values: &mut [f64],
        t: f64,
        h: f64,
        log: &mut dyn Log,
    ) -> Result<(), StepError> {
        self.step_state(values, t, h, log)?;
        self.update_outputs(values);
        Ok(())
    }

    /// The state only: the outputs follow from it (and the inputs) when read, as in a
    /// hand-written FMU. Inlined into the FMI layer's doStep.
    #[inline(always)]
    fn step_state(
        &mut self,
        values: &mut [f64],
        t: f64,
        h: f64,
        log: &mut dyn Log,
    ) -> Result<bool, StepError> {
        if h == self.one_zoh_step {
            // the usual case, one internal step per communication step
            let x = *load_exact(&self.x);
            self.x = zoh_update(&self.step, &x, &self.input(values));
        } else {
            let u = self.input(values);
            self.advance(&u, h);
        }
        // `&`, not `&&`: four compares without branches
        let x = &self.x;
        if !(x[0].is_finite() & x[1].is_finite() & x[2].is_finite() & x[3].is_finite()) {
            return Err(not_finite(log, t + h));
        }
        let beyond = self.x[3].abs() > self.travel_limit;
        if beyond && !self.at_end_stop {
            end_stop_warning(log, self.x[3], self.travel_limit, t + h);
        }
        self.at_end_stop = beyond;
        Ok(false)
    }

    #[inline(always)]
    fn update_outputs(&self, v: &mut [f64]) {
        // one length check; the constant indices below then need none
        let v = &mut v[..N_VARS];
        let c = &self.out;
        let (x0, x1, x2, x3) = (self.x[0], self.x[1], self.x[2], self.x[3]);
        let u = self.input(v);
        // only the rack's row of ẋ = A x + B u is an output (sums in nalgebra's dot order)
        let accel = ((c.a2[0] * x0 + c.a2[2] * x2) + (c.a2[1] * x1 + c.a2[3] * x3))
            + ((c.b2[0] * u[0] + c.b2[1] * u[1]) + c.b2[2] * u[2]);
        v[Vr::SteeringWheelSpeed as usize] = x0;
        v[Vr::SteeringWheelAngle as usize] = x1;
        v[Vr::RackSpeed as usize] = x2;
        v[Vr::RackPosition as usize] = x3;
        v[Vr::RackAcceleration as usize] = accel;
        v[Vr::TorsionBarTorque as usize] = c.kc * (x1 - x3 / c.rp);
        v[Vr::RackForce as usize] = if self.external {
            v[Vr::RackForceExternal as usize]
        } else {
            // eq (22), as Params::rack_force_screw_side
            c.f * ((c.gj * accel + c.gb * x2) - c.nk * v[Vr::LoadCurrent as usize])
        };
        v[Vr::AssistMotorAngle as usize] = c.ka * x3;
        v[Vr::AssistMotorSpeed as usize] = c.ka * x2;
        v[Vr::LoadMotorAngle as usize] = c.kl * x3;
        v[Vr::LoadMotorSpeed as usize] = c.kl * x2;
        v[Vr::RackEndStopReached as usize] = if self.at_end_stop { 1.0 } else { 0.0 };
        v[Vr::LoadForceGain as usize] = self.calculated[0];
        v[Vr::RackEquivalentMass as usize] = self.calculated[1];
        v[Vr::RackEquivalentDamping as usize] = self.calculated[2];
        v[Vr::LoadSideMass as usize] = self.calculated[3];
        v[Vr::LoadSideDamping as usize] = self.calculated[4];
    }

    fn save_state(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(self.x.as_slice());
        out.push(if self.at_end_stop { 1.0 } else { 0.0 });
    }

    fn restore_state(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        let x = saved.slice(4)?;
        if x.iter().any(|x| !x.is_finite()) {
            return Err("state holds non-finite values".into());
        }
        self.x = Vec4::from_column_slice(x);
        self.at_end_stop = saved.flag()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct NoLog;
    impl Log for NoLog {
        fn log(&mut self, _: Severity, _: std::fmt::Arguments<'_>) {}
    }

    fn eig_sorted(a: &Mat4) -> Vec<(f64, f64)> {
        let mut e: Vec<(f64, f64)> = a
            .complex_eigenvalues()
            .iter()
            .map(|c| (c.re, c.im))
            .collect();
        e.sort_by(|p, q| p.partial_cmp(q).unwrap());
        e
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-300)
    }

    #[test]
    fn eigenvalues_match_remark_4_2_and_domain_1_5() {
        let p = Params::defaults();
        let (a, _, _) = p.matrices_eq20();
        let e = eig_sorted(&a);
        // sorted by real part: -7.8013, -4.3008 ± 75.9311j, 0
        assert!(close(e[0].0, -7.8013, 1e-4), "{e:?}");
        assert!(close(e[1].0, -4.3008, 1e-4) && close(e[1].1.abs(), 75.9311, 1e-4));
        assert!(e[3].0.abs() < 1e-9 && e[3].1 == 0.0, "{e:?}");
        let (a_s, _) = p.matrices_eq24();
        let e = eig_sorted(&a_s);
        assert!(close(e[0].0, -7.3385, 1e-4), "{e:?}");
        assert!(close(e[1].0, -4.361, 1e-3) && close(e[1].1.abs(), 71.068, 1e-4));
        assert!(e[3].0.abs() < 1e-9, "{e:?}");
        let (m2, b2) = p.simulator_equivalent();
        assert!(
            close(m2, 3.9172, 1e-4) && close(b2, 27.560, 1e-4),
            "{m2} {b2}"
        );
    }

    /// Eq (24) must follow from eliminating Fr between eq (19) and eq (22): the rack force
    /// from the screw side equals the rack-side balance `Tcc/rp + Na kt,a ia/rp − meq ür − βeq u̇r`.
    #[test]
    fn screw_side_force_balances_rack_side() {
        let mut v = MODEL_TYPE.start_values();
        v[Vr::SteeringWheelAngleInitial as usize] = 0.3;
        v[Vr::SteeringWheelSpeedInitial as usize] = -1.2;
        v[Vr::RackPositionInitial as usize] = 0.01;
        v[Vr::RackSpeedInitial as usize] = 0.05;
        v[Vr::DriverTorque as usize] = 5.0;
        v[Vr::AssistCurrent as usize] = 7.0;
        v[Vr::LoadCurrent as usize] = -2.0;
        let plant = EpsPlant::new(&v).unwrap();
        plant.update_outputs(&mut v);
        let p = &plant.params;
        let (meq, beq) = p.rack_equivalent();
        let tcc = v[Vr::TorsionBarTorque as usize];
        let acc = v[Vr::RackAcceleration as usize];
        let spd = v[Vr::RackSpeed as usize];
        let fr_rack = tcc / p.rp + p.na * p.kta * 7.0 / p.rp - meq * acc - beq * spd;
        let fr = v[Vr::RackForce as usize];
        assert!(close(fr, fr_rack, 1e-9), "{fr} vs {fr_rack}");
    }

    #[test]
    fn quasi_static_load_gain() {
        // Held rack (Td balancing), steady state: Fr = −(2πη Nl kt,l/p) il = −2714 N/A.
        let p = Params::defaults();
        let fr = p.rack_force_screw_side(0.0, 0.0, 1.0);
        assert!(close(fr, -2714.3, 1e-4), "{fr}");
    }

    /// The load side at the rack, from the defaults by hand: (2π/p)²·η = 1.4212e6 m⁻², times
    /// Js + Nl²Jl = 1.5e-3 kg·m² and βs + Nl²βl = 1e-2 N·m·s/rad.
    #[test]
    fn load_side_mass_and_damping() {
        let mut v = MODEL_TYPE.start_values();
        let plant = EpsPlant::new(&v).unwrap();
        plant.update_outputs(&mut v);
        let k = (2.0 * PI / 0.005_f64).powi(2) * 0.9;
        assert!(close(v[Vr::LoadSideMass as usize], k * 1.5e-3, 1e-12));
        assert!(close(v[Vr::LoadSideDamping as usize], k * 1e-2, 1e-12));
        assert!(close(v[Vr::LoadSideMass as usize], 2131.8, 1e-4));
    }

    /// Step response against an independent Euler integration with a tiny step.
    #[test]
    fn zoh_and_rk4_agree_with_fine_euler() {
        for method in [
            IntegrationMethod::ExactZeroOrderHold,
            IntegrationMethod::RungeKutta4,
        ] {
            let mut v = MODEL_TYPE.start_values();
            v[Vr::IntegrationMethod as usize] = method.value();
            v[Vr::DriverTorque as usize] = 2.0;
            v[Vr::LoadCurrent as usize] = 0.5;
            let mut plant = EpsPlant::new(&v).unwrap();
            let (a, b) = plant.system();
            let u = Vec3::new(2.0, 0.0, 0.5);
            for _ in 0..100 {
                plant.step(&mut v, 0.0, 0.0037, &mut NoLog).unwrap();
            }
            let mut x = Vec4::zeros();
            let dt: f64 = 1e-7;
            for _ in 0..(0.37 / dt).round() as usize {
                x += (a * x + b * u) * dt;
            }
            let got = plant.state();
            for i in 0..4 {
                assert!(
                    (got[i] - x[i]).abs() <= 1e-4 * x[i].abs() + 1e-9,
                    "method {method:?} state {i}: {} vs {}",
                    got[i],
                    x[i]
                );
            }
        }
    }

    #[test]
    fn external_mode_uses_eq20() {
        let mut v = MODEL_TYPE.start_values();
        v[Vr::RackLoad as usize] = RackLoad::External.value();
        v[Vr::RackForceExternal as usize] = 1000.0;
        let plant = EpsPlant::new(&v).unwrap();
        plant.update_outputs(&mut v);
        assert_eq!(v[Vr::RackForce as usize], 1000.0);
        let (meq, _) = plant.params.rack_equivalent();
        assert!(close(
            v[Vr::RackAcceleration as usize],
            -1000.0 / meq,
            1e-12
        ));
    }

    struct Recorder(Vec<(Severity, String)>);
    impl Log for Recorder {
        fn log(&mut self, s: Severity, m: std::fmt::Arguments<'_>) {
            self.0.push((s, m.to_string()));
        }
    }

    #[test]
    fn end_stop_is_reported_once_per_excursion() {
        let mut v = MODEL_TYPE.start_values();
        v[Vr::RackLoad as usize] = RackLoad::External.value();
        // rack near the limit and moving outwards, column at zero twist
        v[Vr::RackPositionInitial as usize] = 0.079;
        v[Vr::RackSpeedInitial as usize] = 0.01;
        v[Vr::SteeringWheelAngleInitial as usize] = 0.079 / 0.0071;
        v[Vr::SteeringWheelSpeedInitial as usize] = 0.01 / 0.0071;
        let mut plant = EpsPlant::new(&v).unwrap();
        let mut log = Recorder(Vec::new());
        let mut t = 0.0;
        let mut reached = false;
        for _ in 0..300 {
            plant.step(&mut v, t, 1e-3, &mut log).unwrap();
            t += 1e-3;
            reached |= v[Vr::RackEndStopReached as usize] == 1.0;
        }
        assert!(reached);
        assert_eq!(log.0.len(), 1, "{:?}", log.0);
        assert_eq!(log.0[0].0, Severity::Warning);
        assert!(log.0[0].1.contains("exceeds rackTravelLimit = 0.08 m"));
        // pushed back inside: the flag clears
        v[Vr::RackForceExternal as usize] = 2000.0;
        for _ in 0..500 {
            plant.step(&mut v, t, 1e-3, &mut log).unwrap();
            t += 1e-3;
        }
        assert!(
            v[Vr::RackPosition as usize].abs() < 0.08,
            "{}",
            v[Vr::RackPosition as usize]
        );
        assert_eq!(v[Vr::RackEndStopReached as usize], 0.0);
        assert_eq!(log.0.len(), 1);
    }

    /// A small deterministic generator for test inputs (no crate needed).
    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    #[test]
    fn written_out_update_equals_the_matrix_form_to_the_bit() {
        let v = MODEL_TYPE.start_values();
        let plant = EpsPlant::new(&v).unwrap();
        let (phi, gamma) = zoh(&plant.a, &plant.b, plant.h);
        let m = zoh_columns(&phi, &gamma);
        let mut seed = 7;
        for _ in 0..1000 {
            let x = Vec4::from_fn(|_, _| lcg(&mut seed) * 10.0);
            let u = Vec3::from_fn(|_, _| lcg(&mut seed) * 50.0);
            let want = phi * x + gamma * u;
            let got = zoh_update(&m, load_exact(&x), &u);
            for i in 0..N_X {
                assert_eq!(got[i].to_bits(), want[i].to_bits(), "x = {x}, u = {u}");
            }
        }
    }

    #[test]
    fn outputs_from_precomputed_coefficients_match_the_equations() {
        let mut v = MODEL_TYPE.start_values();
        let mut seed = 11;
        for _ in 0..200 {
            let x = Vec4::from_fn(|_, _| lcg(&mut seed));
            v[Vr::SteeringWheelSpeedInitial as usize] = x[0];
            v[Vr::SteeringWheelAngleInitial as usize] = x[1];
            v[Vr::RackSpeedInitial as usize] = x[2];
            v[Vr::RackPositionInitial as usize] = x[3] * 0.1;
            v[Vr::DriverTorque as usize] = lcg(&mut seed) * 5.0;
            v[Vr::AssistCurrent as usize] = lcg(&mut seed) * 20.0;
            v[Vr::LoadCurrent as usize] = lcg(&mut seed) * 20.0;
            let plant = EpsPlant::new(&v).unwrap();
            plant.update_outputs(&mut v);
            let p = &plant.params;
            let xs = plant.state();
            let u = Vec3::new(
                v[Vr::DriverTorque as usize],
                v[Vr::AssistCurrent as usize],
                v[Vr::LoadCurrent as usize],
            );
            let accel = (plant.a * Vec4::from(xs) + plant.b * u)[2];
            let rel = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
            assert!(rel(v[Vr::RackAcceleration as usize], accel));
            assert!(rel(
                v[Vr::TorsionBarTorque as usize],
                p.kc * (xs[1] - xs[3] / p.rp)
            ));
            assert!(rel(
                v[Vr::RackForce as usize],
                p.rack_force_screw_side(xs[2], accel, u[2])
            ));
            assert!(rel(v[Vr::AssistMotorAngle as usize], xs[3] * p.na / p.rp));
            assert!(rel(
                v[Vr::LoadMotorSpeed as usize],
                xs[2] * p.nl * 2.0 * PI / p.p
            ));
        }
    }

    #[test]
    fn bad_enumeration_is_refused() {
        let mut v = MODEL_TYPE.start_values();
        v[Vr::RackLoad as usize] = 3.0;
        let e = EpsPlant::new(&v).err().unwrap();
        assert!(e.contains("rackLoad = 3") && e.contains("external"), "{e}");
    }
}
