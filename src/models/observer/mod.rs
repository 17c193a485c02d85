//! `Observer`: the higher-order sliding-mode observer of paper §IV, eqs (25)–(29), as
//! corrected in DOMAIN.md §6.2. From the measured column angle and rack position (and the
//! known assist current) it estimates the four states of eq (20) and the unknown inputs
//! ζ = [Td, Fr] (driver torque and rack force).
//!
//! * Linear part (25): `ż = A z + B ia + L (y − C z)`, integrated exactly over the internal
//!   step τ with y and ia held (zero-order hold of `Ã = A − LC`).
//! * Per output i a third-order Levant differentiator (28) of the output error
//!   `e_y,i = y_i − C_i z`, explicit Euler at τ (the right-hand side is discontinuous).
//! * Reconstruction with `P̃ = [C1; C1Ã; C2; C2Ã]` (not A: DOMAIN.md §6.2):
//!   `x̂ = z + P̃⁻¹ω`, `ω = [v1,1, v1,2, v2,1, v2,2]`, and the unknown inputs
//!   `ζ̂ = Q̃⁻¹(α − W̃ P̃⁻¹ω)`, `α = [v1,3, v2,3]`, `Q̃ = [C1ÃD; C2ÃD]`, `W̃ = [C1Ã²; C2Ã²]`.
//! * L by decoupling pole placement: the column–rack coupling terms of A are cancelled
//!   (`L[0,1] = A[0,3]`, `L[2,0] = A[2,1]`), and each second-order block gets its two poles.
//!
//! The model parameters have EpsPlant's names and defaults.

use nalgebra::{Matrix2, SMatrix, SVector};

use super::eps_plant::{
    ASSIST_GEAR_RATIO, ASSIST_MOTOR_DAMPING, ASSIST_MOTOR_INERTIA, ASSIST_MOTOR_TORQUE_CONSTANT,
    COLUMN_DAMPING, COLUMN_INERTIA, PINION_RADIUS, Params, RACK_DAMPING, RACK_MASS,
    TORSION_BAR_STIFFNESS, zoh,
};
use super::contract::units::*;
use super::contract::{Config, Grid, Log, Model, ModelType, StateReader, StepError, Var};

const NO_FEEDTHROUGH: &[&str] = &[];

crate::declare_variables! {
    Time = Var::time(),
    // inputs
    SteeringWheelAngleMeasured = Var::input("steeringWheelAngleMeasured", 0.0, "Measured steering-wheel (column) angle y1 = θc").unit(&RAD).display("deg"),
    RackPositionMeasured = Var::input("rackPositionMeasured", 0.0, "Measured rack position y2 = ur").unit(&M).display("mm"),
    AssistCurrent = Var::input("assistCurrent", 0.0, "Assist motor current ia (known input of eq 20)").unit(&A),
    // outputs (sampled at the internal step: no direct feedthrough)
    SteeringWheelSpeedEstimated = Var::output("steeringWheelSpeedEstimated", "Estimated steering-wheel speed").unit(&RAD_PER_S).display("deg/s").depends_on(NO_FEEDTHROUGH),
    SteeringWheelAngleEstimated = Var::output("steeringWheelAngleEstimated", "Estimated steering-wheel angle").unit(&RAD).display("deg").depends_on(NO_FEEDTHROUGH),
    RackSpeedEstimated = Var::output("rackSpeedEstimated", "Estimated rack speed").unit(&M_PER_S).display("mm/s").depends_on(NO_FEEDTHROUGH),
    RackPositionEstimated = Var::output("rackPositionEstimated", "Estimated rack position").unit(&M).display("mm").depends_on(NO_FEEDTHROUGH),
    DriverTorqueEstimated = Var::output("driverTorqueEstimated", "Estimated driver torque Td (unknown input, eq 29)").unit(&N_M).depends_on(NO_FEEDTHROUGH),
    RackForceEstimated = Var::output("rackForceEstimated", "Estimated rack force Fr (unknown input, eq 29), positive resisting +rackPosition").unit(&N).display("kN").depends_on(NO_FEEDTHROUGH),
    // model parameters: EpsPlant's names and defaults (eq 20)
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
    // observer tuning (DOMAIN.md §6.4)
    ColumnPole1 = Var::parameter("columnPole1", -8.0, "First pole of A − LC assigned to the column block (θ̇c, θc)").unit(&PER_S).range(-1e4, -1e-3),
    ColumnPole2 = Var::parameter("columnPole2", -10.0, "Second pole of the column block").unit(&PER_S).range(-1e4, -1e-3),
    RackPole1 = Var::parameter("rackPole1", -8.0, "First pole of A − LC assigned to the rack block (u̇r, ur)").unit(&PER_S).range(-1e4, -1e-3),
    RackPole2 = Var::parameter("rackPole2", -12.0, "Second pole of the rack block").unit(&PER_S).range(-1e4, -1e-3),
    DifferentiatorGainAngle = Var::parameter("differentiatorGainAngle", 2e4, "Levant differentiator gain M1 of the angle channel (bound of the 4th derivative of the output error)").unit(&RAD_PER_S4).range(1e-6, 1e12),
    DifferentiatorGainRack = Var::parameter("differentiatorGainRack", 20.0, "Levant differentiator gain M2 of the rack channel").unit(&M_PER_S4).range(1e-9, 1e9),
    ObserverStep = Var::parameter("observerStep", 5e-3, "Internal step τ of the observer (paper: 5 ms); updates happen on the grid k·τ from the start time").unit(&S).display("ms").range(1e-5, 0.1),
    SteeringWheelSpeedInitialEstimate = Var::parameter("steeringWheelSpeedInitialEstimate", 0.0, "Initial estimate of the steering-wheel speed (paper x0)").unit(&RAD_PER_S).range(-100.0, 100.0),
    SteeringWheelAngleInitialEstimate = Var::parameter("steeringWheelAngleInitialEstimate", 0.5, "Initial estimate of the steering-wheel angle (paper x0 = 0.5 rad)").unit(&RAD).display("deg").range(-20.0, 20.0),
    RackSpeedInitialEstimate = Var::parameter("rackSpeedInitialEstimate", 0.0, "Initial estimate of the rack speed (paper x0)").unit(&M_PER_S).range(-2.0, 2.0),
    RackPositionInitialEstimate = Var::parameter("rackPositionInitialEstimate", 0.005, "Initial estimate of the rack position (paper x0 = 5 mm)").unit(&M).display("mm").range(-0.2, 0.2),
    // declared after the others, so that their value references stay
    TorsionBarTorqueEstimated = Var::output("torsionBarTorqueEstimated", "Virtual torque sensor: the torsion-bar torque of the state estimate, Kc·(θ̂c − ûr/rp) (eq 16); unlike T̂d it holds no column inertia or damping torque").unit(&N_M).depends_on(NO_FEEDTHROUGH),
}

pub static MODEL_TYPE: ModelType = ModelType {
    name: "Observer",
    description: "Higher-order sliding-mode observer (Nehaoua et al. 2013, section IV, eqs 25-29, corrected): states, driver torque and rack force from the measured column angle and rack position",
    variables: VARIABLES,
    default_experiment: (0.0, 12.0, 5e-3),
    documentation: "<p>Linear observer z' = Az + B ia + L(y − Cz) with L placed by decoupling \
        pole placement, a third-order Levant differentiator per output error, and the \
        reconstruction x̂ = z + P̃⁻¹ω, ζ̂ = Q̃⁻¹(α − W̃P̃⁻¹ω) built with Ã = A − LC (docs/sources.md \
        §6.2 corrects eqs 26 and 29). The outputs change at the internal step \
        <code>observerStep</code>.</p>",
    defaults_need_resources: false,
    resources: &[],
};

type Mat4 = SMatrix<f64, 4, 4>;
type Mat42 = SMatrix<f64, 4, 2>;
type Mat43 = SMatrix<f64, 4, 3>;
type Mat24 = SMatrix<f64, 2, 4>;
type Vec4 = SVector<f64, 4>;

fn c_matrix() -> Mat24 {
    Mat24::new(0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
}

/// L placing the poles of A − LC at `column` (θ̇c, θc block) and `rack` (u̇r, ur block).
pub fn decoupling_gain(a: &Mat4, column: [f64; 2], rack: [f64; 2]) -> Mat42 {
    let mut l = Mat42::zeros();
    // cancel the couplings: ur in the column row, θc in the rack row
    l[(0, 1)] = a[(0, 3)];
    l[(2, 0)] = a[(2, 1)];
    // block [[a00, a01 − l00], [1, −l10]]: s² + (−a00 + l10)s + (−a00·l10 − a01 + l00)
    let block = |a00: f64, a01: f64, p: [f64; 2]| {
        let sum = p[0] + p[1];
        let prod = p[0] * p[1];
        let l10 = -sum + a00;
        let l00 = prod + a00 * l10 + a01;
        (l00, l10)
    };
    let (l00, l10) = block(a[(0, 0)], a[(0, 1)], column);
    let (l21, l31) = block(a[(2, 2)], a[(2, 3)], rack);
    l[(0, 0)] = l00;
    l[(1, 0)] = l10;
    l[(2, 1)] = l21;
    l[(3, 1)] = l31;
    l
}

/// P̃, Q̃, W̃ of DOMAIN.md §6.2 with the strong-observability check: rank P̃ = 4 and Q̃
/// invertible (relative to its scale).
pub fn reconstruction(a_tilde: &Mat4, d: &Mat42) -> Result<(Mat4, Matrix2<f64>, Mat24), String> {
    let c = c_matrix();
    let c1 = c.row(0).into_owned();
    let c2 = c.row(1).into_owned();
    let mut p = Mat4::zeros();
    p.set_row(0, &c1);
    p.set_row(1, &(c1 * a_tilde));
    p.set_row(2, &c2);
    p.set_row(3, &(c2 * a_tilde));
    let a2 = a_tilde * a_tilde;
    let mut w = Mat24::zeros();
    w.set_row(0, &(c1 * a2));
    w.set_row(1, &(c2 * a2));
    let mut q = Matrix2::zeros();
    q.set_row(0, &(c1 * a_tilde * d));
    q.set_row(1, &(c2 * a_tilde * d));
    let sv = p.singular_values();
    let rank = sv.iter().filter(|&&s| s > 1e-10 * sv.max()).count();
    if rank < 4 {
        return Err(format!(
            "the system is not strongly observable: rank P̃ = {rank} < 4 (singular values {sv:?})"
        ));
    }
    let qs = q.singular_values();
    if qs.min() <= 1e-12 * qs.max() || !qs.min().is_finite() {
        return Err(format!(
            "the unknown inputs are not reconstructible: Q̃ = [C1ÃD; C2ÃD] is singular (singular values {qs:?})"
        ));
    }
    Ok((p, q, w))
}

/// Levant's third-order recursive differentiator (28), explicit Euler.
#[derive(Clone, Copy, Debug, Default)]
struct Levant {
    v: [f64; 4],
    /// The gains of (28) for bound M: −3 M^¼, −2 M^⅓, −1.5 M^½, −1.1 M, computed once
    /// (the same products as written out in each step, so the same bits).
    k: [f64; 4],
}

fn spow(x: f64, p: f64) -> f64 {
    x.abs().powf(p) * x.signum()
}

impl Levant {
    fn new(m: f64) -> Levant {
        Levant {
            v: [0.0; 4],
            k: [
                -3.0 * m.powf(0.25),
                -2.0 * m.powf(1.0 / 3.0),
                -1.5 * m.sqrt(),
                -1.1 * m,
            ],
        }
    }

    fn step(&mut self, f: f64, tau: f64) {
        let (v, k) = (&mut self.v, &self.k);
        let w1 = k[0] * spow(v[0] - f, 0.75) + v[1];
        let w2 = k[1] * spow(v[1] - w1, 2.0 / 3.0) + v[2];
        let w3 = k[2] * spow(v[2] - w2, 0.5) + v[3];
        let w4 = k[3] * (v[3] - w3).signum();
        v[0] += tau * w1;
        v[1] += tau * w2;
        v[2] += tau * w3;
        v[3] += tau * w4;
    }
}

pub struct Observer {
    /// ZOH of z' = Ã z + [L B] [y1, y2, ia]
    phi: Mat4,
    gamma: Mat43,
    c: Mat24,
    p_inv: Mat4,
    q_inv: Matrix2<f64>,
    w: Mat24,
    z: Vec4,
    diff: [Levant; 2],
    /// Updates happen on the grid start + k·τ, start = the first communication point.
    grid: Grid,
    estimate: [f64; 6],
    pub gain: Mat42,
    /// Kc and rp, for the torsion-bar torque of the estimate.
    kc: f64,
    rp: f64,
}

/// Builds an instance from validated parameters (the `models!` list calls this).
pub fn create(cfg: &Config<'_>) -> Result<Observer, String> {
    Observer::new(cfg.values)
}

impl Observer {
    /// From a value vector of this model.
    pub fn new(v: &[f64]) -> Result<Observer, String> {
        let params = Params::from_named(&MODEL_TYPE, v);
        let (a, b, d) = params.matrices_eq20();
        let g = |vr: Vr| v[vr as usize];
        let gain = decoupling_gain(
            &a,
            [g(Vr::ColumnPole1), g(Vr::ColumnPole2)],
            [g(Vr::RackPole1), g(Vr::RackPole2)],
        );
        let c = c_matrix();
        let a_tilde = a - gain * c;
        let (p, q, w) = reconstruction(&a_tilde, &d)?;
        let p_inv = p.try_inverse().ok_or("P̃ is not invertible")?;
        let q_inv = q.try_inverse().ok_or("Q̃ is not invertible")?;
        let tau = g(Vr::ObserverStep);
        let mut bu = Mat43::zeros();
        bu.set_column(0, &gain.column(0));
        bu.set_column(1, &gain.column(1));
        bu.set_column(2, &b);
        let (phi, gamma) = zoh(&a_tilde, &bu, tau);
        let z = Vec4::new(
            g(Vr::SteeringWheelSpeedInitialEstimate),
            g(Vr::SteeringWheelAngleInitialEstimate),
            g(Vr::RackSpeedInitialEstimate),
            g(Vr::RackPositionInitialEstimate),
        );
        let mut obs = Observer {
            phi,
            gamma,
            c,
            p_inv,
            q_inv,
            w,
            z,
            diff: [
                Levant::new(g(Vr::DifferentiatorGainAngle)),
                Levant::new(g(Vr::DifferentiatorGainRack)),
            ],
            grid: Grid::new(tau),
            estimate: [0.0; 6],
            gain,
            kc: params.kc,
            rp: params.rp,
        };
        obs.reconstruct();
        Ok(obs)
    }

    fn reconstruct(&mut self) {
        let omega = Vec4::new(
            self.diff[0].v[0],
            self.diff[0].v[1],
            self.diff[1].v[0],
            self.diff[1].v[1],
        );
        let e = self.p_inv * omega;
        let x = self.z + e;
        let alpha = nalgebra::Vector2::new(self.diff[0].v[2], self.diff[1].v[2]);
        let zeta = self.q_inv * (alpha - self.w * e);
        self.estimate = [x[0], x[1], x[2], x[3], zeta[0], zeta[1]];
    }

    /// One observer update from the held measurements.
    fn update(&mut self, y: [f64; 2], ia: f64) {
        let ey = nalgebra::Vector2::new(y[0], y[1]) - self.c * self.z;
        if self.grid.k == 0 {
            // start the differentiators on the first output error (no initial mismatch)
            for i in 0..2 {
                self.diff[i].v[0] = ey[i];
            }
        }
        for i in 0..2 {
            self.diff[i].step(ey[i], self.grid.period);
        }
        self.z = self.phi * self.z + self.gamma * nalgebra::Vector3::new(y[0], y[1], ia);
        self.reconstruct();
    }

    pub fn estimate(&self) -> [f64; 6] {
        self.estimate
    }
}

impl Model for Observer {
    fn step(&mut self, v: &mut [f64], t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError> {
        let y = [
            v[Vr::SteeringWheelAngleMeasured as usize],
            v[Vr::RackPositionMeasured as usize],
        ];
        let ia = v[Vr::AssistCurrent as usize];
        let end = t + h;
        // updates at start + k·τ within [t, t + h), each with the held inputs
        while self.grid.due(t, h) {
            self.update(y, ia);
            self.grid.k += 1;
        }
        if !self.estimate.iter().all(|x| x.is_finite()) {
            log.log(
                super::contract::Severity::Error,
                format_args!("the observer diverged (non-finite estimate) at t = {end} s"),
            );
            return Err(StepError::Error);
        }
        self.update_outputs(v);
        Ok(())
    }

    fn update_outputs(&self, v: &mut [f64]) {
        let e = &self.estimate;
        v[Vr::SteeringWheelSpeedEstimated as usize] = e[0];
        v[Vr::SteeringWheelAngleEstimated as usize] = e[1];
        v[Vr::RackSpeedEstimated as usize] = e[2];
        v[Vr::RackPositionEstimated as usize] = e[3];
        v[Vr::DriverTorqueEstimated as usize] = e[4];
        v[Vr::RackForceEstimated as usize] = e[5];
        // eq (16) on the estimated states
        v[Vr::TorsionBarTorqueEstimated as usize] = self.kc * (e[1] - e[3] / self.rp);
    }

    fn save_state(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(self.z.as_slice());
        for d in &self.diff {
            out.extend_from_slice(&d.v);
        }
        out.extend_from_slice(&self.estimate);
        out.extend_from_slice(&self.grid.save());
    }

    fn restore_state(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        // the estimates and the differentiators' states; then the grid (whose start is NaN
        // before the first sample)
        let s = saved.slice(18)?;
        if s.iter().any(|x| !x.is_finite()) {
            return Err("state holds non-finite values".into());
        }
        self.z = Vec4::from_column_slice(&s[0..4]);
        self.diff[0].v.copy_from_slice(&s[4..8]);
        self.diff[1].v.copy_from_slice(&s[8..12]);
        self.estimate.copy_from_slice(&s[12..18]);
        self.grid.restore(saved)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::Severity;

    struct NoLog;
    impl Log for NoLog {
        fn log(&mut self, _: Severity, _: std::fmt::Arguments<'_>) {}
    }

    #[test]
    fn gain_places_the_poles() {
        let v = MODEL_TYPE.start_values();
        let obs = Observer::new(&v).unwrap();
        let (a, _, _) = Params::defaults().matrices_eq20();
        let mut poles: Vec<f64> = (a - obs.gain * c_matrix())
            .complex_eigenvalues()
            .iter()
            .map(|c| {
                assert!(c.im.abs() < 1e-9);
                c.re
            })
            .collect();
        poles.sort_by(|a, b| a.partial_cmp(b).unwrap());
        for (got, want) in poles.iter().zip([-12.0, -10.0, -8.0, -8.0]) {
            assert!((got - want).abs() < 1e-9, "{poles:?}");
        }
    }

    #[test]
    fn gain_is_close_to_domain_6_4() {
        // DOMAIN.md §6.4 placed {−8, −10, −12, −14} with a general pole-placement routine;
        // the decoupling design gives nearly the same gain.
        let (a, _, _) = Params::defaults().matrices_eq20();
        let l = decoupling_gain(&a, [-10.0, -14.0], [-8.0, -12.0]);
        assert!((l[(0, 1)] - 6.05634e5).abs() < 1e-5 * 6.05634e5);
        assert!((l[(0, 0)] - (-4.29515e3)).abs() < 0.01 * 4.29515e3, "{l}");
        assert!((l[(2, 1)] - (-1.48167e3)).abs() < 0.01 * 1.48167e3, "{l}");
        assert!((l[(1, 0)] - 14.9748).abs() < 0.01 * 14.9748, "{l}");
        assert!((l[(3, 1)] - 12.6224).abs() < 0.01 * 12.6224, "{l}");
    }

    #[test]
    fn q_tilde_is_diag_of_domain_6_2() {
        let p = Params::defaults();
        let (a, _, d) = p.matrices_eq20();
        let l = decoupling_gain(&a, [-10.0, -14.0], [-8.0, -12.0]);
        let (_, q, _) = reconstruction(&(a - l * c_matrix()), &d).unwrap();
        assert!((q[(0, 0)] - 25.0).abs() < 1e-12);
        assert!((q[(1, 1)] - (-4.3509e-4)).abs() < 1e-7);
        assert!(q[(0, 1)].abs() < 1e-15 && q[(1, 0)].abs() < 1e-15);
    }

    #[test]
    fn broken_observability_is_refused() {
        let p = Params::defaults();
        let (a, _, d) = p.matrices_eq20();
        let a_tilde = a - decoupling_gain(&a, [-10.0, -14.0], [-8.0, -12.0]) * c_matrix();
        // an unknown input that acts on a measured state directly: Q̃ loses a column
        let mut d_bad = d;
        d_bad[(0, 1)] = 0.0;
        d_bad[(2, 1)] = 0.0;
        let e = reconstruction(&a_tilde, &d_bad).unwrap_err();
        assert!(e.contains("Q̃") && e.contains("singular"), "{e}");
        // outputs that do not see the rack: P̃ loses rank
        let mut a_bad = a_tilde;
        a_bad.set_row(3, &SMatrix::<f64, 1, 4>::zeros());
        a_bad[(3, 1)] = 1.0;
        let e = reconstruction(&a_bad, &d).unwrap_err();
        assert!(e.contains("rank"), "{e}");
    }

    /// The internal step is the observer's own: 1 ms or 5 ms communication steps (inputs
    /// held over 5 ms) give the same estimates on the 5 ms grid.
    #[test]
    fn estimates_do_not_depend_on_the_communication_step() {
        let v = MODEL_TYPE.start_values();
        let mut a = Observer::new(&v).unwrap();
        let mut b = Observer::new(&v).unwrap();
        let (mut va, mut vb) = (v.clone(), v.clone());
        for k in 0..400 {
            let t = k as f64 * 5e-3;
            for w in [&mut va, &mut vb] {
                w[Vr::SteeringWheelAngleMeasured as usize] = (t * 0.7).sin();
                w[Vr::RackPositionMeasured as usize] = 0.01 * (t * 0.7).sin();
            }
            a.step(&mut va, t, 5e-3, &mut NoLog).unwrap();
            for j in 0..5 {
                b.step(&mut vb, t + j as f64 * 1e-3, 1e-3, &mut NoLog)
                    .unwrap();
            }
            assert_eq!(a.estimate(), b.estimate(), "t = {t}");
        }
    }

    /// On the linear plant alone (eq 20, exact ZOH at 1 ms) with known Td(t), Fr(t), the
    /// estimates converge to the truth.
    #[test]
    fn estimates_converge_on_the_linear_plant() {
        let p = Params::defaults();
        let (a, b, d) = p.matrices_eq20();
        let mut bu = Mat43::zeros();
        bu.set_column(0, &b);
        bu.set_column(1, &d.column(0));
        bu.set_column(2, &d.column(1));
        let (phi, gam) = zoh(&a, &bu, 1e-3);
        let v = MODEL_TYPE.start_values();
        let mut obs = Observer::new(&v).unwrap();
        let mut vals = v.clone();
        let mut x = Vec4::zeros();
        let truth = |t: f64| {
            (
                10.0 * (2.0 * std::f64::consts::PI * t / 4.0).sin(),
                1500.0 * (2.0 * std::f64::consts::PI * t / 6.0).sin() + 300.0,
            )
        };
        let (mut etd, mut efr, mut n) = (0.0, 0.0, 0);
        let mut state_err: f64 = 0.0;
        let mut pending: Option<[f64; 6]> = None;
        for k in 0..6000 {
            let t = k as f64 * 1e-3;
            let (td, fr) = truth(t);
            if k % 5 == 0 {
                // the estimate computed at t − τ is the estimate at t
                if let Some(est) = pending.filter(|_| t > 1.0) {
                    etd += (est[4] - td).powi(2);
                    efr += (est[5] - fr).powi(2);
                    state_err = state_err.max((est[3] - x[3]).abs());
                    n += 1;
                }
                vals[Vr::SteeringWheelAngleMeasured as usize] = x[1];
                vals[Vr::RackPositionMeasured as usize] = x[3];
                obs.step(&mut vals, t, 5e-3, &mut NoLog).unwrap();
                pending = Some(obs.estimate());
            }
            x = phi * x + gam * nalgebra::Vector3::new(0.0, td, fr);
        }
        let (rtd, rfr) = ((etd / n as f64).sqrt(), (efr / n as f64).sqrt());
        assert!(
            rtd < 0.2 && rfr < 50.0,
            "rms errors Td {rtd} N.m, Fr {rfr} N"
        );
        assert!(state_err < 1e-4, "rack position error {state_err}");
    }
}
