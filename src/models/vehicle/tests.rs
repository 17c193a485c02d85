use std::path::PathBuf;

use super::*;
use crate::models::tire::{Pac2002, TireFile};

struct NoLog;
impl Log for NoLog {
    fn log(&mut self, _: Severity, _: std::fmt::Arguments<'_>) {}
}

fn resources() -> PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources")
}

fn try_vehicle(overrides: &[(Vr, f64)]) -> (Result<Vehicle, String>, Vec<f64>) {
    let mut v = MODEL_TYPE.start_values();
    for &(vr, x) in overrides {
        v[vr as usize] = x;
    }
    let s = MODEL_TYPE.start_strings();
    let res = resources();
    let cfg = Config {
        values: &v,
        strings: &s,
        resources: Some(&res),
    };
    (Vehicle::new(&cfg), v)
}

fn vehicle(overrides: &[(Vr, f64)]) -> (Vehicle, Vec<f64>) {
    let (car, v) = try_vehicle(overrides);
    (car.unwrap(), v)
}

fn get(v: &[f64], vr: Vr) -> f64 {
    v[vr as usize]
}

/// The same tyre file as the vehicle's, for the front wheels of a test harness.
fn front_tyre() -> Pac2002 {
    Pac2002::new(&TireFile::read(&resources().join("tires/Sedan_Pac02Tire.tir")).unwrap())
}

/// Front wrench [fx, fy, mz] per wheel in body axes, both wheels steered by `delta`, free
/// rolling: what FrontAssembly gives, without its kinematics (the closed loop of the tests).
fn front_wrench(t: &Pac2002, p: &Params, v: &[f64], delta: f64) -> [[f64; 3]; 2] {
    let (u, vy, r) = (
        get(v, Vr::LongitudinalSpeed),
        get(v, Vr::LateralSpeed),
        get(v, Vr::YawRate),
    );
    let loads = [
        get(v, Vr::WheelLoadFrontLeft),
        get(v, Vr::WheelLoadFrontRight),
    ];
    let mut out = [[0.0; 3]; 2];
    for (i, left) in [true, false].into_iter().enumerate() {
        let y = if left { p.tf / 2.0 } else { -p.tf / 2.0 };
        let (vx, vyc) = (u - y * r, vy + p.lf * r);
        let (s, c) = delta.sin_cos();
        let (vxw, vyw) = (c * vx + s * vyc, -s * vx + c * vyc);
        let alpha = vyw.atan2(vxw.abs().max(t.vxlow));
        let mirror = t.mirror(left);
        let f = t.tire.forces(loads[i], 0.0, mirror * alpha, 0.0);
        let (fy_w, mz) = (mirror * f.fy, mirror * f.mz);
        out[i] = [-s * fy_w, c * fy_w, mz];
    }
    out
}

fn set_front(v: &mut [f64], w: &[[f64; 3]; 2]) {
    v[Vr::TyreForceXFrontLeft as usize] = w[0][0];
    v[Vr::TyreForceYFrontLeft as usize] = w[0][1];
    v[Vr::TyreMomentZFrontLeft as usize] = w[0][2];
    v[Vr::TyreForceXFrontRight as usize] = w[1][0];
    v[Vr::TyreForceYFrontRight as usize] = w[1][1];
    v[Vr::TyreMomentZFrontRight as usize] = w[1][2];
}

#[test]
fn at_rest_it_stays_at_rest_for_60_s() {
    let (mut car, mut v) = vehicle(&[]);
    let mut t = 0.0;
    for _ in 0..6000 {
        car.step(&mut v, t, 0.01, &mut NoLog).unwrap();
        t += 0.01;
    }
    for vr in [
        Vr::LongitudinalSpeed,
        Vr::LateralSpeed,
        Vr::YawRate,
        Vr::PositionX,
        Vr::PositionY,
        Vr::YawAngle,
        Vr::RollAngle,
        Vr::PitchAngle,
        Vr::DriveForce,
    ] {
        assert_eq!(get(&v, vr), 0.0, "{vr:?}");
    }
    // the static loads, m g l/(2L)
    let w = 1600.0 * 9.81 / (2.0 * 2.76);
    assert!((get(&v, Vr::WheelLoadFrontLeft) - w * 1.389).abs() < 1e-9);
    assert!((get(&v, Vr::WheelLoadRearRight) - w * 1.371).abs() < 1e-9);
}

#[test]
fn coast_down_follows_drag_and_rolling_resistance() {
    // m u̇ = −c u² − F0 (u > 0): u(t) = √(F0/c)·tan(atan(u0·√(c/F0)) − t·√(c F0)/m)
    let u0 = 30.0;
    let (mut car, mut v) = vehicle(&[(Vr::SpeedControl, 0.0), (Vr::LongitudinalSpeedInitial, u0)]);
    let (m, c, f0): (f64, f64, f64) = (1600.0, 0.38, 1600.0 * 9.81 * 0.012);
    let analytic =
        |t: f64| (f0 / c).sqrt() * ((u0 * (c / f0).sqrt()).atan() - t * (c * f0).sqrt() / m).tan();
    let mut t = 0.0;
    let mut worst: f64 = 0.0;
    for k in 1..=6000 {
        car.step(&mut v, t, 0.01, &mut NoLog).unwrap();
        t += 0.01;
        if k % 500 == 0 {
            let want = analytic(t);
            let got = get(&v, Vr::LongitudinalSpeed);
            worst = worst.max((got - want).abs() / want);
            assert!(
                (got - want).abs() <= 2e-3 * want,
                "t = {t}: {got} vs {want}"
            );
        }
    }
    // it went straight, and braking pitched the nose down (θ > 0), the rear lost load
    assert_eq!(get(&v, Vr::LateralSpeed), 0.0);
    assert_eq!(get(&v, Vr::YawAngle), 0.0);
    assert!(get(&v, Vr::PitchAngle) > 0.0);
    assert!(get(&v, Vr::WheelLoadRearLeft) < 1600.0 * 9.81 * 1.371 / (2.0 * 2.76));
    println!("coast-down: largest relative difference to the analytic speed {worst:.2e}");
}

#[test]
fn roll_per_lateral_acceleration_matches_the_roll_stiffness() {
    // a steady lateral force at the front, its yaw moment cancelled by the front moments:
    // the body slides sideways at a_y = F/m without yawing and rolls to the steady angle
    let (mut car, mut v) = vehicle(&[]);
    let ay = 0.3 * 9.81;
    let fy = 1600.0 * ay / 2.0;
    let mz = -1.371 * fy;
    set_front(&mut v, &[[0.0, fy, mz], [0.0, fy, mz]]);
    let mut t = 0.0;
    for _ in 0..500 {
        car.step(&mut v, t, 0.01, &mut NoLog).unwrap();
        t += 0.01;
    }
    assert!((get(&v, Vr::LateralAcceleration) - ay).abs() < 1e-9 * ay);
    assert_eq!(get(&v, Vr::YawRate), 0.0);
    let phi = get(&v, Vr::RollAngle);
    let want = roll_gradient(1442.1, 0.44, 75000.0) * ay;
    assert!((phi - want).abs() < 1e-6 * want, "{phi} vs {want}");
    // ≈ 5°/g (DOMAIN.md §5.1), leaning right (outward) in a left push
    let per_g = phi.to_degrees() / 0.3;
    assert!((4.5..5.5).contains(&per_g), "{per_g} deg/g");
    // the right wheels carry the transfer: Kφ,f φ/tf + m a_y h_rc,f lr/(L tf) at the front
    let df = 0.6 * 75000.0 * phi / 1.5 + 1600.0 * ay * 0.08 * 1.389 / (2.76 * 1.5);
    let fz = get(&v, Vr::WheelLoadFrontRight) - get(&v, Vr::WheelLoadFrontLeft);
    assert!((fz - 2.0 * df).abs() < 1e-6 * df, "{fz} vs {}", 2.0 * df);
}

/// Runs the car at `speed` with both front wheels steered by `delta` until steady; returns
/// (yaw rate, lateral acceleration).
fn steady_cornering(speed: f64, delta: f64) -> (f64, f64) {
    let (mut car, mut v) = vehicle(&[
        (Vr::LongitudinalSpeedInitial, speed),
        (Vr::LongitudinalSpeedReference, speed),
    ]);
    car.update_outputs(&mut v);
    let tyre = front_tyre();
    let p = car.p.clone();
    let mut t = 0.0;
    for _ in 0..3000 {
        let w = front_wrench(&tyre, &p, &v, delta);
        set_front(&mut v, &w);
        car.step(&mut v, t, 0.01, &mut NoLog).unwrap();
        t += 0.01;
    }
    (get(&v, Vr::YawRate), get(&v, Vr::LateralAcceleration))
}

/// Pneumatic trail t = −Mz/Fy of the tyre at small slip and load `fz` (ISO: Mz opposes
/// the lateral force).
fn pneumatic_trail(t: &Pac2002, fz: f64) -> f64 {
    let f = t.tire.forces(fz, 0.0, 1e-4, 0.0);
    let f0 = t.tire.forces(fz, 0.0, 0.0, 0.0);
    -(f.mz - f0.mz) / (f.fy - f0.fy)
}

/// Steady cornering of a bicycle model at lateral acceleration `ay` with the tyre file's
/// axles at the cornering loads (static ∓ the lateral transfer of DOMAIN.md §5.1 at the
/// steady roll angle): the slip angles (αf, αr) that satisfy the lateral balance
/// Fyf + Fyr = m a_y and the yaw balance lf Fyf − lr Fyr + Mzf + Mzr = 0. With
/// `secant = false` each axle is linear, F = C·α, Mz = −t·C·α with the cornering stiffness
/// C and pneumatic trail t at zero slip; otherwise the tyre's own curves are used.
fn bicycle_slip_angles(ay: f64, secant: bool) -> (f64, f64) {
    let t = front_tyre();
    let (lf, lr, l, m, tf, tr) = (1.371, 1.389, 2.76, 1600.0, 1.5, 1.51);
    let w = m * 9.81 / (2.0 * l);
    let phi = roll_gradient(1442.1, 0.44, 75000.0) * ay;
    let dzf = 0.6 * 75000.0 * phi / tf + m * ay * 0.08 * lr / (l * tf);
    let dzr = 0.4 * 75000.0 * phi / tr + m * ay * 0.12 * lf / (l * tr);
    let axles = [(w * lr, dzf), (w * lf, dzr)];
    // axle lateral force (positive for a positive slip magnitude) and aligning moment
    let axle = |i: usize, a: f64| -> (f64, f64) {
        let (fz, dz) = axles[i];
        let mut f = (0.0, 0.0);
        for z in [fz - dz, fz + dz] {
            if secant {
                let x = t.tire.forces(z, 0.0, -a, 0.0);
                let x0 = t.tire.forces(z, 0.0, 0.0, 0.0);
                f.0 += x.fy - x0.fy;
                f.1 += x.mz - x0.mz;
            } else {
                let k = t.tire.stiffness(z, 0.0).0.abs();
                f.0 += k * a;
                f.1 -= pneumatic_trail(&t, z) * k * a;
            }
        }
        f
    };
    // Newton on the two balances
    let (mut af, mut ar) = (0.01, 0.01);
    for _ in 0..50 {
        let res = |af: f64, ar: f64| {
            let ((ff, mf), (fr, mr)) = (axle(0, af), axle(1, ar));
            (ff + fr - m * ay, lf * ff - lr * fr + mf + mr)
        };
        let (r1, r2) = res(af, ar);
        let e = 1e-7;
        let (a1, a2) = res(af + e, ar);
        let (b1, b2) = res(af, ar + e);
        let j = [
            [(a1 - r1) / e, (b1 - r1) / e],
            [(a2 - r2) / e, (b2 - r2) / e],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        af -= (j[1][1] * r1 - j[0][1] * r2) / det;
        ar -= (j[0][0] * r2 - j[1][0] * r1) / det;
    }
    (af, ar)
}

#[test]
fn steady_cornering_gives_the_bicycle_model_understeer_gradient() {
    // δ = L/R + K a_y with K = (αf − αr)/a_y of the bicycle models above; the vehicle runs
    // at 20 m/s with both front wheels at the bicycle's δ for 0.3 g
    let (l, u, ay) = (2.76, 20.0, 0.3 * 9.81);
    let (af, ar) = bicycle_slip_angles(ay, true);
    let k_bicycle = (af - ar) / ay;
    let (lf_, lr_) = bicycle_slip_angles(ay, false);
    let k_linear = (lf_ - lr_) / ay;
    let delta = l * ay / (u * u) + k_bicycle * ay;
    let (r, ay_sim) = steady_cornering(u, delta);
    let k_sim = (delta - l * r / u) / ay_sim;
    let per_g = |k: f64| k.to_degrees() * 9.81;
    println!(
        "understeer gradient at {:.3} g: vehicle {:.4} deg/g, bicycle with the tyre curves {:.4} deg/g, linear axles {:.4} deg/g (slip angles {:.3}/{:.3} deg)",
        ay_sim / 9.81,
        per_g(k_sim),
        per_g(k_bicycle),
        per_g(k_linear),
        af.to_degrees(),
        ar.to_degrees()
    );
    assert!((ay_sim / 9.81 - 0.3).abs() < 0.01, "{} g", ay_sim / 9.81);
    assert!(k_bicycle > 0.0, "the parameter set understeers");
    assert!(
        (k_sim - k_bicycle).abs() <= 0.05 * k_bicycle,
        "K {} vs bicycle {} deg/g",
        per_g(k_sim),
        per_g(k_bicycle)
    );
}

#[test]
fn the_speed_controller_tracks_its_reference() {
    let (mut car, mut v) = vehicle(&[]);
    v[Vr::LongitudinalSpeedReference as usize] = 15.0;
    let mut t = 0.0;
    for _ in 0..3000 {
        car.step(&mut v, t, 0.01, &mut NoLog).unwrap();
        t += 0.01;
    }
    let u = get(&v, Vr::LongitudinalSpeed);
    assert!((u - 15.0).abs() < 0.01, "{u}");
    // at steady speed the drive balances drag and rolling resistance
    let want = 0.38 * 15.0 * 15.0 + 1600.0 * 9.81 * 0.012;
    assert!((get(&v, Vr::DriveForce) - want).abs() < 0.01 * want);
}

#[test]
fn communication_step_is_split_into_internal_steps() {
    // one 50 ms step equals five of 10 ms (the same RK4 steps, inputs held)
    let (mut a, mut va) = vehicle(&[(Vr::LongitudinalSpeedInitial, 10.0)]);
    let (mut b, mut vb) = vehicle(&[(Vr::LongitudinalSpeedInitial, 10.0)]);
    va[Vr::TyreForceYFrontLeft as usize] = 500.0;
    vb[Vr::TyreForceYFrontLeft as usize] = 500.0;
    a.step(&mut va, 0.0, 0.05, &mut NoLog).unwrap();
    for k in 0..5 {
        b.step(&mut vb, k as f64 * 0.01, 0.01, &mut NoLog).unwrap();
    }
    assert_eq!(a.state(), b.state());
}

#[test]
fn sprung_mass_above_total_is_refused() {
    let e = try_vehicle(&[(Vr::SprungMass, 2000.0)]).0.err().unwrap();
    assert!(
        e.contains("sprungMass = 2000") && e.contains("mass = 1600"),
        "{e}"
    );
}
