use super::*;

struct Quiet;
impl Log for Quiet {
    fn log(&mut self, _: Severity, _: std::fmt::Arguments<'_>) {}
}

/// Pinion torque per ampere of the defaults, written out: Na·kt,a.
const TORQUE_PER_AMP: f64 = 15.93369 * 0.05;

fn values(changes: &[(Vr, f64)]) -> Vec<f64> {
    let mut v = MODEL_TYPE.start_values();
    for &(k, x) in changes {
        v[k as usize] = x;
    }
    v
}

fn shipped(changes: &[(Vr, f64)]) -> AssistController {
    let res = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources");
    let v = values(changes);
    let strings: Vec<String> = VARIABLES
        .iter()
        .map(|x| x.start_string.to_string())
        .collect();
    AssistController::new(&Config {
        values: &v,
        strings: &strings,
        resources: Some(&res),
    })
    .unwrap()
}

/// Filter off, no fade, no damping: the boost curve alone.
const PLAIN: &[(Vr, f64)] = &[
    (Vr::CompensationFilter, 0.0),
    (Vr::AssistFadeTime, 0.0),
    (Vr::DampingGain, 0.0),
];

#[test]
fn the_current_is_the_boost_curve_over_the_motor_gain() {
    let mut c = shipped(PLAIN);
    let mut v = values(PLAIN);
    for (t, speed, table) in [
        (1.0, 0.0, 8.0),
        (-1.5, 0.0, -20.0),
        (2.0, 15.0, 4.5),
        (0.2, 0.0, 0.0),
    ] {
        v[Vr::TorsionBarTorqueMeasured as usize] = t;
        v[Vr::LongitudinalSpeed as usize] = speed;
        // several samples: the rate limit lets 20 A through per sample
        let mut ia = 0.0;
        for _ in 0..3 {
            ia = c.sample(&v);
        }
        assert!(
            (ia - table / TORQUE_PER_AMP).abs() < 1e-12,
            "{t} N·m at {speed} m/s: {ia} A"
        );
    }
    // the source switch: the estimate, not the sensor
    let mut e = shipped(&[PLAIN, &[(Vr::TorqueSourceParameter, 2.0)]].concat());
    v[Vr::TorsionBarTorqueMeasured as usize] = 0.0;
    v[Vr::DriverTorqueEstimated as usize] = 1.0;
    v[Vr::LongitudinalSpeed as usize] = 0.0;
    let ia = (0..3).map(|_| e.sample(&v)).last().unwrap();
    assert!((ia - 8.0 / TORQUE_PER_AMP).abs() < 1e-12);
}

#[test]
fn damping_and_active_return_take_torque_off_with_their_signs() {
    let kd = 0.2;
    let kr = 1.5;
    let ch = [PLAIN, &[(Vr::DampingGain, kd), (Vr::ActiveReturnGain, kr)]].concat();
    let mut c = shipped(&ch);
    let mut v = values(&ch);
    v[Vr::SteeringWheelSpeedMeasured as usize] = 3.0;
    v[Vr::SteeringWheelAngleMeasured as usize] = 0.4;
    // in parking the return is off: only the damping, against the speed
    let ia = c.sample(&v);
    assert!((ia + kd * 3.0 / TORQUE_PER_AMP).abs() < 1e-12, "{ia}");
    // at half the return speed, half the return gain; from u_r on, all of it
    v[Vr::LongitudinalSpeed as usize] = 2.5;
    let ia = c.sample(&v);
    assert!(
        (ia + (kd * 3.0 + 0.5 * kr * 0.4) / TORQUE_PER_AMP).abs() < 1e-12,
        "{ia}"
    );
    v[Vr::LongitudinalSpeed as usize] = -20.0;
    let ia = c.sample(&v);
    assert!(
        (ia + (kd * 3.0 + kr * 0.4) / TORQUE_PER_AMP).abs() < 1e-12,
        "{ia}"
    );
}

#[test]
fn current_and_rate_limits() {
    let ch = [
        PLAIN,
        &[(Vr::CurrentRateLimit, 1000.0), (Vr::CurrentLimit, 25.0)],
    ]
    .concat();
    let mut c = shipped(&ch);
    let mut v = values(&ch);
    v[Vr::TorsionBarTorqueMeasured as usize] = 5.0; // 24 N·m: 30.1 A wanted
    let mut out = Vec::new();
    for _ in 0..40 {
        out.push(c.sample(&v));
    }
    // 1 A per 1 ms sample up to the 25 A limit, then held there
    for (k, ia) in out.iter().enumerate() {
        let want = ((k + 1) as f64).min(25.0);
        assert!((ia - want).abs() < 1e-9, "sample {k}: {ia}");
    }
    assert!(c.limited);
    v[Vr::TorsionBarTorqueMeasured as usize] = -5.0;
    assert!((c.sample(&v) - 24.0).abs() < 1e-9);
}

#[test]
fn the_fade_follows_the_switch_with_a_smoothstep() {
    let ch = [PLAIN, &[(Vr::AssistFadeTime, 0.1)]].concat();
    let mut c = shipped(&ch);
    let mut v = values(&ch);
    v[Vr::TorsionBarTorqueMeasured as usize] = 1.0;
    let full = 8.0 / TORQUE_PER_AMP;
    let w: Vec<f64> = (0..100).map(|_| c.sample(&v) / full).collect();
    // from 0 at the start; sample k has progress (k+1)/100: smoothstep, written out
    for (k, x) in w.iter().enumerate() {
        let p = (k + 1) as f64 / 100.0;
        assert!((x - p * p * (3.0 - 2.0 * p)).abs() < 1e-12, "{k}: {x}");
    }
    assert!((w[49] - 0.5).abs() < 1e-12);
    // switched off: back to 0 in the same time, never negative
    v[Vr::AssistEnabled as usize] = 0.0;
    let off: Vec<f64> = (0..100).map(|_| c.sample(&v) / full).collect();
    assert!(off.windows(2).all(|p| p[1] <= p[0]) && off[99] == 0.0 && off[49] > 0.0);
}

/// The lead filter against the continuous (1 + jω/ωz)/(1 + jω/ωp): the Tustin transform
/// maps the discrete frequency ω to the analogue ωa = (2/T)·tan(ωT/2), so the discrete
/// filter's steady response to a sine of ω is the continuous one at ωa. Gain and phase
/// are fitted from the simulated output by least squares.
#[test]
fn lead_filter_matches_the_continuous_response_at_the_warped_frequency() {
    let t = 1e-3;
    let (fz, fp) = (15.0, 60.0);
    for f in [1.0, 10.0, 30.0, 100.0, 300.0] {
        let mut lead = Lead::new(fz, fp, t);
        let w = 2.0 * std::f64::consts::PI * f;
        let n = 20_000;
        let (mut ss, mut sc, mut ys, mut yc, mut cs) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for k in 0..n {
            let x = (w * k as f64 * t).sin();
            let y = lead.apply(x);
            if k >= n / 2 {
                let (s, c) = ((w * k as f64 * t).sin(), (w * k as f64 * t).cos());
                ss += s * s;
                sc += c * c;
                cs += s * c;
                ys += y * s;
                yc += y * c;
            }
        }
        // y ≈ a·sin + b·cos: solve the 2×2 normal equations
        let det = ss * sc - cs * cs;
        let a = (ys * sc - yc * cs) / det;
        let b = (yc * ss - ys * cs) / det;
        let (gain, phase) = ((a * a + b * b).sqrt(), b.atan2(a));
        let wa = 2.0 / t * (w * t / 2.0).tan();
        let (wz, wp) = (
            2.0 * std::f64::consts::PI * fz,
            2.0 * std::f64::consts::PI * fp,
        );
        let g = ((1.0 + (wa / wz).powi(2)) / (1.0 + (wa / wp).powi(2))).sqrt();
        let ph = (wa / wz).atan() - (wa / wp).atan();
        assert!((gain / g - 1.0).abs() < 1e-6, "{f} Hz: gain {gain} vs {g}");
        assert!((phase - ph).abs() < 1e-6, "{f} Hz: phase {phase} vs {ph}");
    }
    // the most lead, asin((fp − fz)/(fp + fz)) = 36.9°, at √(fz·fp) = 30 Hz (analogue)
    let ph_max = ((fp - fz) / (fp + fz)).asin().to_degrees();
    assert!((ph_max - 36.87).abs() < 0.01);
    // at rest on a constant: no kick, gain 1
    let mut lead = Lead::new(fz, fp, t);
    assert!((0..10).all(|_| (lead.apply(2.5) - 2.5).abs() < 1e-12));
}

#[test]
fn one_sample_per_step_and_a_restored_state_replays() {
    let mut c = shipped(&[]);
    let mut v = values(&[]);
    let mut log = Quiet;
    let drive = |k: usize| 2.0 * (k as f64 * 0.013).sin();
    let mut t = 0.0;
    let mut saved = Vec::new();
    let mut first = Vec::new();
    for k in 0..2000 {
        v[Vr::TorsionBarTorqueMeasured as usize] = drive(k);
        c.step(&mut v, t, 1e-3, &mut log).unwrap();
        assert_eq!(c.grid.k, k as u64 + 1);
        if k == 999 {
            c.save_state(&mut saved);
        }
        if k >= 1000 {
            first.push(v[Vr::AssistCurrentReference as usize]);
        }
        t += 1e-3;
    }
    let mut d = shipped(&[]);
    let mut reader = StateReader::new(&saved);
    d.restore_state(&mut reader).unwrap();
    reader.finish().unwrap();
    let mut t = 1.0;
    for (i, k) in (1000..2000).enumerate() {
        v[Vr::TorsionBarTorqueMeasured as usize] = drive(k);
        d.step(&mut v, t, 1e-3, &mut log).unwrap();
        assert_eq!(
            v[Vr::AssistCurrentReference as usize].to_bits(),
            first[i].to_bits()
        );
        t += 1e-3;
    }
}

#[test]
fn settings_it_cannot_use_are_refused_with_what_is_allowed() {
    let curve = BoostCurve::parse("t", "x, 0\n0, 0\n1, 1\n").unwrap();
    let e = AssistController::with_curve(&values(&[(Vr::LeadPoleFrequency, 10.0)]), curve.clone())
        .err()
        .unwrap();
    assert!(e.contains("fz < fp < 500 Hz"), "{e}");
    let e = AssistController::with_curve(&values(&[(Vr::LeadPoleFrequency, 600.0)]), curve.clone())
        .err()
        .unwrap();
    assert!(e.contains("leadPoleFrequency = 600 Hz"), "{e}");
    let e = AssistController::with_curve(&values(&[(Vr::TorqueSourceParameter, 4.0)]), curve)
        .err()
        .unwrap();
    assert!(
        e.contains("torqueSource = 4 is not allowed")
            && e.contains(
                "1 (torqueSensor), 2 (driverTorqueEstimate), 3 (torsionBarTorqueEstimate)"
            ),
        "{e}"
    );
    let res = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources");
    let v = values(&[]);
    let mut strings: Vec<String> = VARIABLES
        .iter()
        .map(|x| x.start_string.to_string())
        .collect();
    strings[Vr::BoostTable as usize] = "assist/missing.csv".into();
    let e = AssistController::new(&Config {
        values: &v,
        strings: &strings,
        resources: Some(&res),
    })
    .err()
    .unwrap();
    assert!(e.contains("missing.csv: cannot read"), "{e}");
}
