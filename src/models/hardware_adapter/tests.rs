use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use super::*;
use crate::rig::{CanFrame, Received, Reject};

const T: f64 = 1e-3;

struct Messages(Vec<(Severity, String)>);

impl Log for Messages {
    fn log(&mut self, severity: Severity, message: std::fmt::Arguments<'_>) {
        self.0.push((severity, message.to_string()));
    }
}

fn resources() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("resources")
}

fn values(changes: &[(Vr, f64)]) -> Vec<f64> {
    let mut v = MODEL_TYPE.start_values();
    for (vr, x) in changes {
        v[*vr as usize] = *x;
    }
    v
}

/// Builds with the start strings and the source tree's resources.
fn build(
    v: &[f64],
    make: impl FnOnce(&Config<'_>) -> Result<HardwareAdapter, String>,
) -> Result<HardwareAdapter, String> {
    let strings = MODEL_TYPE.start_strings();
    let res = resources();
    make(&Config {
        values: v,
        strings: &strings,
        resources: Some(&res),
    })
}

fn adapter(changes: &[(Vr, f64)]) -> (HardwareAdapter, Vec<f64>) {
    let v = values(changes);
    (build(&v, HardwareAdapter::new).unwrap(), v)
}

/// Counts of an ideal encoder, written out from the rig README (4096 per revolution,
/// nearest count), and the angle they stand for.
fn encoder(angle: f64) -> f64 {
    (angle / (2.0 * PI) * 4096.0).round() * 2.0 * PI / 4096.0
}

fn set_sensors(v: &mut [f64], column: f64, load_motor: f64, torque: f64) {
    v[Vr::SteeringWheelAngle as usize] = column;
    v[Vr::LoadMotorAngle as usize] = load_motor;
    v[Vr::TorsionBarTorque as usize] = torque;
}

#[test]
fn simulated_sensors_quantise_as_the_rig_does() {
    let (a, mut v) = adapter(&[]);
    set_sensors(&mut v, 0.1234, 123.456, 1.23456);
    a.update_outputs(&mut v);
    assert_eq!(v[Vr::SteeringWheelAngleMeasured as usize], encoder(0.1234));
    // rack from the load-motor encoder through belt (3) and screw (5 mm)
    let rack = (123.456 / (2.0 * PI) * 4096.0).round() / 4096.0 * 0.005 / 3.0;
    let got = v[Vr::RackPositionMeasured as usize];
    assert!((got - rack).abs() <= 1e-15 * rack.abs(), "{got} {rack}");
    assert_eq!(v[Vr::TorsionBarTorqueMeasured as usize], 1.23);
    // a negative torque rounds to the nearest 0.01 N·m too
    set_sensors(&mut v, -0.1234, -123.456, -1.23756);
    a.update_outputs(&mut v);
    assert_eq!(v[Vr::TorsionBarTorqueMeasured as usize], -1.24);
    assert_eq!(v[Vr::SteeringWheelAngleMeasured as usize], encoder(-0.1234));
}

#[test]
fn speeds_come_from_encoder_differences() {
    let (mut a, mut v) = adapter(&[]);
    let mut log = Messages(Vec::new());
    let angles = [0.0, 0.01, 0.025, 0.045];
    for (k, th) in angles.iter().enumerate() {
        v[0] = k as f64 * T;
        set_sensors(&mut v, *th, 50.0 * th, 0.0);
        a.update_outputs(&mut v);
        let speed = v[Vr::SteeringWheelSpeedMeasured as usize];
        let want = if k == 0 {
            0.0
        } else {
            (encoder(*th) - encoder(angles[k - 1])) / T
        };
        assert!((speed - want).abs() < 1e-9, "{k}: {speed} {want}");
        let rack_speed = v[Vr::RackSpeedMeasured as usize];
        assert!(rack_speed >= 0.0);
        a.step(&mut v, k as f64 * T, T, &mut log).unwrap();
    }
}

#[test]
fn current_loop_lag_limit_and_command_resolution() {
    let fc = 150.0;
    let (mut a, mut v) = adapter(&[(Vr::CurrentLoopBandwidth, fc), (Vr::CurrentLimit, 5.0)]);
    let mut log = Messages(Vec::new());
    let alpha = 1.0 - (-2.0 * PI * fc * T).exp();
    // 1.23456 A is sent as 1.235 A (1 mA resolution of RigCommand)
    v[Vr::LoadCurrentReference as usize] = 1.23456;
    v[Vr::AssistCurrentReference as usize] = -7.0; // beyond the 5 A limit
    let mut il = 0.0f64;
    let mut ia = 0.0f64;
    for k in 0..20 {
        v[0] = k as f64 * T;
        a.update_outputs(&mut v);
        let measured = v[Vr::LoadCurrentMeasured as usize];
        assert_eq!(measured, (il * 1000.0).round() / 1000.0, "{k}");
        il += alpha * (1.235 - il);
        ia += alpha * (-5.0 - ia);
        assert!((v[Vr::LoadCurrent as usize] - il).abs() < 1e-12, "{k}");
        assert!((v[Vr::AssistCurrent as usize] - ia).abs() < 1e-12, "{k}");
        a.step(&mut v, k as f64 * T, T, &mut log).unwrap();
    }
    assert!((il - 1.235).abs() < 1e-3 && (ia + 5.0).abs() < 2e-3);
}

#[test]
fn transport_delay_holds_the_sensors_back() {
    let (mut a, mut v) = adapter(&[(Vr::TransportDelay, 3.0)]);
    let mut log = Messages(Vec::new());
    let angle = |k: usize| 0.002 * k as f64 + 0.1;
    for k in 0..12 {
        v[0] = k as f64 * T;
        set_sensors(&mut v, angle(k), 0.0, 0.0);
        a.update_outputs(&mut v);
        let seen = if k < 3 { angle(0) } else { angle(k - 3) };
        let seen = if k == 0 { angle(0) } else { seen };
        assert_eq!(
            v[Vr::SteeringWheelAngleMeasured as usize],
            encoder(seen),
            "{k}"
        );
        a.step(&mut v, k as f64 * T, T, &mut log).unwrap();
    }
}

#[test]
fn without_quantisation_the_values_pass_exactly() {
    let (a, mut v) = adapter(&[(Vr::Quantization, 0.0), (Vr::CurrentLoopBandwidth, 1e7)]);
    set_sensors(&mut v, 0.123456789, 9.87654321, 3.25159);
    v[Vr::LoadCurrentReference as usize] = 1.2345678;
    a.update_outputs(&mut v);
    assert_eq!(v[Vr::SteeringWheelAngleMeasured as usize], 0.123456789);
    assert_eq!(v[Vr::TorsionBarTorqueMeasured as usize], 3.25159);
    assert_eq!(v[Vr::LoadCurrent as usize], 1.2345678);
    let rack = 9.87654321 * (0.005 / 3.0 / (2.0 * PI));
    assert_eq!(v[Vr::RackPositionMeasured as usize], rack);
}

#[test]
fn noise_is_seeded_and_has_its_spread() {
    let run = |seed: f64| {
        let (mut a, mut v) = adapter(&[
            (Vr::AngleNoise, 0.01),
            (Vr::NoiseSeed, seed),
            (Vr::Quantization, 0.0),
        ]);
        let mut log = Messages(Vec::new());
        let mut out = Vec::new();
        for k in 0..4000 {
            v[0] = k as f64 * T;
            a.step(&mut v, k as f64 * T, T, &mut log).unwrap();
            out.push(v[Vr::SteeringWheelAngleMeasured as usize]);
        }
        out
    };
    let (a, b, c) = (run(3.0), run(3.0), run(4.0));
    assert_eq!(a, b);
    assert_ne!(a, c);
    let rms = (a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64).sqrt();
    assert!((rms - 0.01).abs() < 0.0005, "{rms}");
}

#[test]
fn a_dbc_missing_a_signal_fails_creation_naming_it() {
    let dir = std::env::temp_dir().join(format!("eps_dbc_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("no_assist.dbc");
    let text = RIG_DBC.replace(
        " SG_ AssistCurrentMeasured : 32|16@1- (0.001,0) [-30|30] \"A\" Adapter\n",
        "",
    );
    assert_ne!(text, RIG_DBC);
    std::fs::write(&file, text).unwrap();
    let v = MODEL_TYPE.start_values();
    let mut strings = MODEL_TYPE.start_strings();
    strings[Vr::DbcFile as usize] = file.display().to_string();
    let cfg = Config {
        values: &v,
        strings: &strings,
        resources: None,
    };
    let e = HardwareAdapter::new(&cfg).err().unwrap();
    assert!(
        e.contains(&file.display().to_string())
            && e.contains("RigAnalog")
            && e.contains("AssistCurrentMeasured"),
        "{e}"
    );
    strings[Vr::DbcFile as usize] = dir.join("absent.dbc").display().to_string();
    let cfg = Config {
        values: &v,
        strings: &strings,
        resources: None,
    };
    let e = HardwareAdapter::new(&cfg).err().unwrap();
    assert!(e.contains("absent.dbc") && e.contains("cannot read"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn quantisation_off_is_refused_on_a_real_rig() {
    let v = values(&[(Vr::Quantization, 0.0), (Vr::BackendParameter, 2.0)]);
    let e = build(&v, HardwareAdapter::new).err().unwrap();
    assert!(e.contains("quantization = false"), "{e}");
}

/// An in-memory rig on the other side of a [`Link`]: answers each command at once with
/// fixed sensor values, and misbehaves on request.
#[derive(Default)]
struct Bus {
    sent: Vec<CanFrame>,
    queue: VecDeque<Received>,
    answer_until: Option<usize>,
    fault: bool,
    /// Frames put before the answer of the next command.
    inject: Vec<Received>,
    /// Nothing is received before this instant (a rig that answers late).
    silent_until: Option<Instant>,
}

struct MemoryLink {
    bus: Arc<Mutex<Bus>>,
    codec: RigCodec,
}

impl Link for MemoryLink {
    fn send(&mut self, frame: &CanFrame) -> std::io::Result<()> {
        let mut bus = self.bus.lock().unwrap();
        bus.sent.push(*frame);
        let Ok(cmd) = self.codec.decode_command(frame) else {
            return Ok(());
        };
        if !cmd.enable || bus.answer_until.is_some_and(|n| bus.sent.len() > n) {
            return Ok(());
        }
        let inject: Vec<Received> = bus.inject.drain(..).collect();
        bus.queue.extend(inject);
        let sample = Sample {
            column_angle: 0.5,
            load_motor_angle: 20.0,
            torque: 2.0,
        };
        let fault = bus.fault;
        let (frames, _) = sim::answer(
            &self.codec,
            4096.0,
            &sample,
            (cmd.load_current, cmd.assist_current),
            cmd.counter,
            fault,
        );
        bus.queue.extend(frames.map(Received::Frame));
        Ok(())
    }

    fn receive(
        &mut self,
        deadline: Instant,
        sink: &mut dyn FnMut(Received),
    ) -> std::io::Result<bool> {
        loop {
            let mut bus = self.bus.lock().unwrap();
            let silent = bus.silent_until.is_some_and(|t| Instant::now() < t);
            if let Some(r) = (!silent).then(|| bus.queue.pop_front()).flatten() {
                sink(r);
                return Ok(true);
            }
            drop(bus);
            if Instant::now() >= deadline {
                return Ok(false);
            }
            std::thread::sleep(std::time::Duration::from_micros(200));
        }
    }

    fn describe(&self) -> &str {
        "memory bus"
    }
}

fn rig_adapter(changes: &[(Vr, f64)]) -> (HardwareAdapter, Vec<f64>, Arc<Mutex<Bus>>) {
    let mut all = vec![(Vr::BackendParameter, 2.0)];
    all.extend_from_slice(changes);
    let v = values(&all);
    let bus = Arc::new(Mutex::new(Bus::default()));
    let link = MemoryLink {
        bus: bus.clone(),
        codec: RigCodec::from_dbc("eps_rig.dbc", RIG_DBC).unwrap(),
    };
    (
        build(&v, |cfg| with_link(cfg, Box::new(link))).unwrap(),
        v,
        bus,
    )
}

fn last_command(bus: &Arc<Mutex<Bus>>) -> Command {
    let codec = RigCodec::from_dbc("eps_rig.dbc", RIG_DBC).unwrap();
    codec
        .decode_command(bus.lock().unwrap().sent.last().unwrap())
        .unwrap()
}

/// With real-time pacing a late answer is covered by the last one; the first answer has
/// none before it, so it is waited for up to the watchdog, not only to the period's end.
#[test]
fn with_pacing_the_first_answer_may_come_after_the_first_deadline() {
    for (watchdog, ok) in [(0.2, true), (0.003, false)] {
        let (mut a, mut v, bus) =
            rig_adapter(&[(Vr::RealTimePacing, 1.0), (Vr::WatchdogTimeout, watchdog)]);
        let mut log = Messages(Vec::new());
        bus.lock().unwrap().silent_until =
            Some(Instant::now() + std::time::Duration::from_millis(20));
        let first = a.step(&mut v, 0.0, T, &mut log);
        assert_eq!(
            first.is_ok(),
            ok,
            "watchdog {watchdog} s: {first:?} {:?}",
            log.0
        );
        if ok {
            for k in 1..5 {
                a.step(&mut v, k as f64 * T, T, &mut log).unwrap();
            }
        }
    }
}

#[test]
fn lockstep_answers_become_the_outputs() {
    let (mut a, mut v, bus) = rig_adapter(&[]);
    let mut log = Messages(Vec::new());
    v[Vr::LoadCurrentReference as usize] = 0.75;
    for k in 0..20 {
        a.step(&mut v, k as f64 * T, T, &mut log).unwrap();
        let c = last_command(&bus);
        assert_eq!(c.counter as u64, k % 16);
        assert!(c.enable);
    }
    assert_eq!(v[Vr::SteeringWheelAngleMeasured as usize], encoder(0.5));
    assert_eq!(v[Vr::TorsionBarTorqueMeasured as usize], 2.0);
    assert_eq!(v[Vr::LoadCurrentMeasured as usize], 0.75);
    assert_eq!(v[Vr::LoadCurrent as usize], 0.75);
    assert_eq!(v[Vr::FramesRejected as usize], 0.0);
    assert!(log.0.is_empty(), "{:?}", log.0);
}

#[test]
fn watchdog_disables_the_rig_and_refuses_further_steps() {
    let (mut a, mut v, bus) = rig_adapter(&[(Vr::WatchdogTimeout, 0.005)]);
    bus.lock().unwrap().answer_until = Some(5);
    let mut log = Messages(Vec::new());
    v[Vr::LoadCurrentReference as usize] = 2.0;
    for k in 0..5 {
        a.step(&mut v, k as f64 * T, T, &mut log).unwrap();
    }
    let t0 = Instant::now();
    assert_eq!(a.step(&mut v, 5.0 * T, T, &mut log), Err(StepError::Error));
    let waited = t0.elapsed().as_secs_f64();
    assert!((0.005..0.2).contains(&waited), "{waited}");
    let c = last_command(&bus);
    assert!(
        !c.enable && c.load_current == 0.0 && c.assist_current == 0.0,
        "{c:?}"
    );
    let (_, msg) = log.0.last().unwrap();
    assert!(
        msg.contains("watchdog")
            && msg.contains("RigEncoders and RigAnalog")
            && msg.contains("Enable = 0"),
        "{msg}"
    );
    let sent = bus.lock().unwrap().sent.len();
    assert_eq!(a.step(&mut v, 6.0 * T, T, &mut log), Err(StepError::Error));
    assert_eq!(
        bus.lock().unwrap().sent.len(),
        sent,
        "a refused step sends nothing"
    );
    assert!(log.0.last().unwrap().1.contains("reset the instance"));
}

#[test]
fn bad_frames_are_counted_logged_once_and_never_used() {
    let codec = RigCodec::from_dbc("eps_rig.dbc", RIG_DBC).unwrap();
    let (mut clean, mut vc, _) = rig_adapter(&[]);
    let (mut a, mut v, bus) = rig_adapter(&[]);
    let mut log = Messages(Vec::new());
    let mut quiet = Messages(Vec::new());
    let (good, _) = sim::answer(
        &codec,
        4096.0,
        &Sample {
            column_angle: -3.0,
            load_motor_angle: 1.0,
            torque: -9.0,
        },
        (0.0, 0.0),
        0,
        false,
    );
    let mut checksum = good[0];
    checksum.data[7] ^= 1;
    let mut length = good[1];
    length.len = 7;
    let mut unknown = good[0];
    unknown.id = 0x123;
    let stale = good[1]; // counter 0, sent before the command of counter 1
    let kinds = [
        Received::Frame(checksum),
        Received::Frame(length),
        Received::Frame(unknown),
        Received::Rejected(Reject::Truncated),
        Received::Rejected(Reject::WrongSource),
    ];
    for k in 0..10 {
        if k == 1 {
            let mut b = bus.lock().unwrap();
            b.inject.extend(kinds);
            b.inject.push(Received::Frame(stale));
            b.inject.extend(kinds); // a second time: counted, not logged
        }
        a.step(&mut v, k as f64 * T, T, &mut log).unwrap();
        clean.step(&mut vc, k as f64 * T, T, &mut quiet).unwrap();
        assert_eq!(
            v[Vr::SteeringWheelAngleMeasured as usize],
            vc[Vr::SteeringWheelAngleMeasured as usize]
        );
        assert_eq!(
            v[Vr::TorsionBarTorqueMeasured as usize],
            vc[Vr::TorsionBarTorqueMeasured as usize]
        );
    }
    assert_eq!(v[Vr::FramesRejected as usize], 11.0);
    let names: Vec<&str> = log.0.iter().map(|(_, m)| m.as_str()).collect();
    for kind in [
        Reject::WrongChecksum,
        Reject::WrongLength,
        Reject::UnknownId,
        Reject::Truncated,
        Reject::WrongSource,
        Reject::StaleCounter,
    ] {
        let n = names.iter().filter(|m| m.contains(kind.name())).count();
        assert_eq!(n, 1, "{kind:?}: {names:?}");
    }
}

#[test]
fn fault_bit_stops_the_rig_or_is_reported() {
    let (mut a, mut v, bus) = rig_adapter(&[]);
    let mut log = Messages(Vec::new());
    a.step(&mut v, 0.0, T, &mut log).unwrap();
    bus.lock().unwrap().fault = true;
    assert_eq!(a.step(&mut v, T, T, &mut log), Err(StepError::Error));
    assert_eq!(v[Vr::RigFault as usize], 1.0);
    assert!(!last_command(&bus).enable);
    assert!(log.0.iter().any(|(_, m)| m.contains("stopOnRigFault")));

    let (mut a, mut v, bus) = rig_adapter(&[(Vr::StopOnRigFault, 0.0)]);
    bus.lock().unwrap().fault = true;
    let mut log = Messages(Vec::new());
    for k in 0..3 {
        a.step(&mut v, k as f64 * T, T, &mut log).unwrap();
    }
    assert_eq!(v[Vr::RigFault as usize], 1.0);
    assert!(last_command(&bus).enable);
    assert_eq!(
        log.0.len(),
        1,
        "the fault is logged when it starts: {:?}",
        log.0
    );
}

#[test]
fn terminate_and_drop_disable_the_rig() {
    let (mut a, mut v, bus) = rig_adapter(&[]);
    let mut log = Messages(Vec::new());
    v[Vr::LoadCurrentReference as usize] = 3.0;
    a.step(&mut v, 0.0, T, &mut log).unwrap();
    assert!(last_command(&bus).enable);
    a.terminate(&mut log);
    assert!(!last_command(&bus).enable);
    let (mut a, mut v, bus) = rig_adapter(&[]);
    a.step(&mut v, 0.0, T, &mut log).unwrap();
    drop(a);
    let c = last_command(&bus);
    assert!(!c.enable && c.load_current == 0.0);
    // an adapter that never talked to the rig sends nothing
    let (a, _, bus) = rig_adapter(&[]);
    drop(a);
    assert!(bus.lock().unwrap().sent.is_empty());
}

#[test]
fn fmu_state_of_the_simulated_rig_round_trips() {
    let (mut a, mut v) = adapter(&[(Vr::AngleNoise, 1e-3), (Vr::TransportDelay, 2.0)]);
    let mut log = Messages(Vec::new());
    let drive = |a: &mut HardwareAdapter, v: &mut Vec<f64>, from: usize, to: usize| {
        let mut out = Vec::new();
        let mut log = Messages(Vec::new());
        for k in from..to {
            v[0] = k as f64 * T;
            set_sensors(v, 0.01 * k as f64, 0.3 * k as f64, 0.0);
            v[Vr::LoadCurrentReference as usize] = (k as f64).sin();
            a.step(v, k as f64 * T, T, &mut log).unwrap();
            out.push((
                v[Vr::SteeringWheelAngleMeasured as usize],
                v[Vr::LoadCurrent as usize],
            ));
        }
        out
    };
    drive(&mut a, &mut v, 0, 10);
    let mut saved = Vec::new();
    a.save_state(&mut saved);
    let first = drive(&mut a, &mut v, 10, 30);
    let mut reader = StateReader::new(&saved);
    a.restore_state(&mut reader).unwrap();
    reader.finish().unwrap();
    let again = drive(&mut a, &mut v, 10, 30);
    assert_eq!(first, again);
    let _ = a.step(&mut v, 30.0 * T, T, &mut log);
}
