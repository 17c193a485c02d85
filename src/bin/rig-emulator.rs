//! `rig-emulator`: plays the physical rig on a UDP port in the cannelloni format, for the
//! `HardwareAdapter`'s `udp` backend without hardware. It holds an `EpsPlant` and a
//! `Driver` (the same models as the FMUs) and the drives and sensors of the simulated rig,
//! and answers each `RigCommand` with `RigEncoders` and `RigAnalog` (one datagram) after
//! stepping its plant one period: lockstep, so runs are deterministic.
//!
//! ```text
//! rig-emulator [--listen ADDR] [--adapter ADDR] [--step S] [--driver-every N]
//!              [--record FILE.csv] [--trace FILE.csv] [--dbc FILE]
//!              [--plant NAME=VALUE]... [--driver NAME=VALUE]... [--rig NAME=VALUE]...
//!              [--stop-after T] [--fault-at T] [--corrupt-from T] [--stale-from T]
//!              [--inject KIND@T]... [--fuzz N] [--fuzz-seed S] [--idle-exit S]
//! ```
//!
//! * `--listen` (default 127.0.0.1:20000) is the rig's address, `udpRemote` of the adapter;
//!   `--adapter` (default 127.0.0.1:20001) its `udpLocal`: answers go there, and datagrams
//!   from elsewhere are ignored.
//! * `--record` writes every frame received (one CSV row each, decoded with the DBC);
//!   `--trace` writes the plant's state each period (the truth behind the measurements),
//!   after the period, and the rack force at its start with its currents (`rackForceAtStart`).
//! * `--stop-after T`: no answer to commands of periods at or after T (watchdog tests);
//!   `--fault-at T`: the Fault bit from T on; `--corrupt-from T` / `--stale-from T`: every
//!   answer from T on has a wrong checksum / the previous counter.
//! * `--inject KIND@T`: once, at the first period at or after T, a bad datagram before
//!   the good answer. KIND: checksum, length, stale, unknown-id, truncated, oversized,
//!   version, count, source (sent from another port).
//! * `--fuzz N`: N random or mutated datagrams from the rig's address, spread over the
//!   first 24 000 periods (seeded by `--fuzz-seed`), each before that period's answer;
//!   candidates that would pass as a valid answer to the current command are not sent,
//!   so the run's result must not change.
//! * `--idle-exit S` (default 30): exit when no command came for S seconds after the first.
//!
//! Only the plant and driver of the parking manoeuvre are modelled (assist current as
//! commanded, the load motor on the rack); the driver is sampled every `--driver-every`
//! periods (default 10: the paper's 10 ms).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::net::{SocketAddr, UdpSocket};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use eps_testbed::models::hardware_adapter::sim::{self, Drive, Sample};
use eps_testbed::models::{self, Config, Log, Model, ModelType, Severity};
use eps_testbed::rig::cannelloni;
use eps_testbed::rig::codec::{Command, RIG_DBC, RigCodec};
use eps_testbed::rig::{CAN_RTR_FLAG, CanFrame, retry_interrupted};

struct Quiet;
impl Log for Quiet {
    fn log(&mut self, severity: Severity, message: std::fmt::Arguments<'_>) {
        if severity >= Severity::Warning {
            eprintln!("rig-emulator: {message}");
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Inject {
    Checksum,
    Length,
    Stale,
    UnknownId,
    Truncated,
    Oversized,
    Version,
    Count,
    Source,
}

impl Inject {
    fn parse(s: &str) -> Result<Inject, String> {
        Ok(match s {
            "checksum" => Inject::Checksum,
            "length" => Inject::Length,
            "stale" => Inject::Stale,
            "unknown-id" => Inject::UnknownId,
            "truncated" => Inject::Truncated,
            "oversized" => Inject::Oversized,
            "version" => Inject::Version,
            "count" => Inject::Count,
            "source" => Inject::Source,
            _ => {
                return Err(format!(
                    "unknown --inject kind '{s}'; allowed: checksum, length, stale, unknown-id, truncated, oversized, version, count, source"
                ));
            }
        })
    }
}

struct Options {
    listen: SocketAddr,
    adapter: SocketAddr,
    step: f64,
    driver_every: u64,
    record: Option<String>,
    trace: Option<String>,
    dbc: Option<String>,
    plant: Vec<(String, f64)>,
    driver: Vec<(String, f64)>,
    rig: Vec<(String, f64)>,
    stop_after: f64,
    fault_at: f64,
    corrupt_from: f64,
    stale_from: f64,
    inject: Vec<(Inject, f64)>,
    fuzz: u64,
    fuzz_seed: u64,
    idle_exit: f64,
    /// SCHED_FIFO priority (real-time benchmarks: its answer is on the master's deadline)
    priority: Option<u8>,
}

fn usage() -> &'static str {
    "usage: rig-emulator [--listen ADDR] [--adapter ADDR] [--step S] [--driver-every N] \
     [--record FILE] [--trace FILE] [--dbc FILE] [--plant NAME=VALUE]... [--driver NAME=VALUE]... \
     [--rig NAME=VALUE]... [--stop-after T] [--fault-at T] [--corrupt-from T] [--stale-from T] \
     [--inject KIND@T]... [--fuzz N] [--fuzz-seed S] [--idle-exit S] [--priority N]"
}

fn parse_args() -> Result<Options, String> {
    let mut o = Options {
        listen: "127.0.0.1:20000".parse().expect("literal"),
        adapter: "127.0.0.1:20001".parse().expect("literal"),
        step: 1e-3,
        driver_every: 10,
        record: None,
        trace: None,
        dbc: None,
        plant: Vec::new(),
        driver: Vec::new(),
        rig: Vec::new(),
        stop_after: f64::INFINITY,
        fault_at: f64::INFINITY,
        corrupt_from: f64::INFINITY,
        stale_from: f64::INFINITY,
        inject: Vec::new(),
        fuzz: 0,
        fuzz_seed: 1,
        idle_exit: 30.0,
        priority: None,
    };
    let mut args = std::env::args().skip(1);
    let num = |flag: &str, v: Option<String>| -> Result<f64, String> {
        let v = v.ok_or(format!("{flag} needs a value"))?;
        v.parse::<f64>()
            .ok()
            .filter(|x| !x.is_nan())
            .ok_or(format!("{flag} {v}: not a number"))
    };
    let pair = |flag: &str, v: Option<String>| -> Result<(String, f64), String> {
        let v = v.ok_or(format!("{flag} needs NAME=VALUE"))?;
        let (n, x) = v
            .split_once('=')
            .ok_or(format!("{flag} {v}: expected NAME=VALUE"))?;
        let x: f64 = x
            .parse()
            .map_err(|_| format!("{flag} {v}: '{x}' is not a number"))?;
        Ok((n.to_string(), x))
    };
    let addr = |flag: &str, v: Option<String>| -> Result<SocketAddr, String> {
        let v = v.ok_or(format!("{flag} needs an address"))?;
        v.parse().map_err(|e| format!("{flag} {v}: {e}"))
    };
    while let Some(a) = args.next() {
        match a.as_str() {
            "--listen" => o.listen = addr(&a, args.next())?,
            "--adapter" => o.adapter = addr(&a, args.next())?,
            "--step" => o.step = num(&a, args.next())?,
            "--driver-every" => o.driver_every = num(&a, args.next())?.max(1.0) as u64,
            "--record" => o.record = Some(args.next().ok_or("--record needs a file")?),
            "--trace" => o.trace = Some(args.next().ok_or("--trace needs a file")?),
            "--dbc" => o.dbc = Some(args.next().ok_or("--dbc needs a file")?),
            "--plant" => o.plant.push(pair(&a, args.next())?),
            "--driver" => o.driver.push(pair(&a, args.next())?),
            "--rig" => o.rig.push(pair(&a, args.next())?),
            "--stop-after" => o.stop_after = num(&a, args.next())?,
            "--fault-at" => o.fault_at = num(&a, args.next())?,
            "--corrupt-from" => o.corrupt_from = num(&a, args.next())?,
            "--stale-from" => o.stale_from = num(&a, args.next())?,
            "--idle-exit" => o.idle_exit = num(&a, args.next())?,
            "--priority" => {
                let v = args.next().ok_or("--priority needs N")?;
                o.priority = Some(
                    v.parse()
                        .map_err(|_| format!("--priority {v}: expected 1 to 99"))?,
                );
            }
            "--fuzz" => o.fuzz = num(&a, args.next())?.max(0.0) as u64,
            "--fuzz-seed" => o.fuzz_seed = num(&a, args.next())?.max(0.0) as u64,
            "--inject" => {
                let v = args.next().ok_or("--inject needs KIND@T")?;
                let (k, t) = v
                    .split_once('@')
                    .ok_or(format!("--inject {v}: expected KIND@T"))?;
                let t: f64 = t.parse().map_err(|_| format!("--inject {v}: bad time"))?;
                o.inject.push((Inject::parse(k)?, t));
            }
            "-h" | "--help" => {
                println!("{}", usage());
                std::process::exit(0);
            }
            other => return Err(format!("unknown argument '{other}'\n{}", usage())),
        }
    }
    if !(o.step > 0.0 && o.step.is_finite()) {
        return Err(format!("--step {}: must be > 0", o.step));
    }
    Ok(o)
}

/// A model built from its start values with overrides by name, checked against the
/// declared ranges.
fn build(
    m: &'static models::Exported,
    overrides: &[(String, f64)],
) -> Result<(eps_testbed::models::AnyModel, Vec<f64>), String> {
    let mut v = m.start_values();
    for (name, x) in overrides {
        let i = m
            .var_index(name)
            .ok_or(format!("{}: no variable '{name}'", m.name))?;
        let (lo, hi) = m.variables[i].bounds();
        if !(*x >= lo && *x <= hi) {
            return Err(format!("{}: {name} = {x} out of [{lo}, {hi}]", m.name));
        }
        v[i] = *x;
    }
    let strings = m.start_strings();
    let cfg = Config {
        values: &v,
        strings: &strings,
        resources: None,
    };
    let model = (m.create)(&cfg).map_err(|e| format!("{}: {e}", m.name))?;
    Ok((model, v))
}

/// A model of the list by its name (one of this program's own).
fn exported(name: &str) -> &'static models::Exported {
    models::model_type(name).expect("a model of the list")
}

fn idx(m: &ModelType, name: &str) -> usize {
    m.var_index(name).expect("declared variable")
}

struct Rig {
    codec: RigCodec,
    plant: eps_testbed::models::AnyModel,
    pv: Vec<f64>,
    driver: eps_testbed::models::AnyModel,
    dv: Vec<f64>,
    load: Drive,
    assist: Drive,
    counts: f64,
    step: f64,
    driver_every: u64,
    /// Commands with Enable = 1 answered so far, and the plant's and driver's times.
    n: u64,
    t_plant: f64,
    t_driver: f64,
    torque: f64,
    reference: f64,
    /// The plant's rack force at the start of the last period, with its currents.
    force_at_start: f64,
}

const PLANT_TRACE: [&str; 7] = [
    "steeringWheelAngle",
    "steeringWheelSpeed",
    "rackPosition",
    "rackSpeed",
    "torsionBarTorque",
    "rackForce",
    "loadMotorAngle",
];

impl Rig {
    fn sample(&self) -> Sample {
        let p = &models::eps_plant::MODEL_TYPE;
        Sample {
            column_angle: self.pv[idx(p, "steeringWheelAngle")],
            load_motor_angle: self.pv[idx(p, "loadMotorAngle")],
            torque: self.pv[idx(p, "torsionBarTorque")],
        }
    }

    /// One period: the command's currents through the drives, the driver every
    /// `driver_every` periods, the plant one step; returns the currents applied.
    fn period(&mut self, cmd: &Command) -> Result<(f64, f64), String> {
        let p = &models::eps_plant::MODEL_TYPE;
        let d = &models::driver::MODEL_TYPE;
        let mut log = Quiet;
        if self.n.is_multiple_of(self.driver_every) {
            self.dv[idx(d, "steeringWheelAngle")] = self.pv[idx(p, "steeringWheelAngle")];
            self.dv[idx(d, "steeringWheelSpeed")] = self.pv[idx(p, "steeringWheelSpeed")];
            self.driver.update_outputs(&mut self.dv);
            self.torque = self.dv[idx(d, "driverTorque")];
            self.reference = self.dv[idx(d, "steeringWheelAngleReference")];
            let h = self.driver_every as f64 * self.step;
            self.driver
                .step(&mut self.dv, self.t_driver, h, &mut log)
                .map_err(|e| format!("driver step: {e:?}"))?;
            self.t_driver += h;
        }
        let (il, ia) = if cmd.enable {
            (
                self.load.next(cmd.load_current),
                self.assist.next(cmd.assist_current),
            )
        } else {
            (0.0, 0.0)
        };
        self.load.current = il;
        self.assist.current = ia;
        self.pv[idx(p, "driverTorque")] = self.torque;
        self.pv[idx(p, "loadCurrent")] = il;
        self.pv[idx(p, "assistCurrent")] = ia;
        // the rack force with the period's currents, at its start (it has direct
        // feedthrough from them): what a master reads after setting the currents
        self.plant.update_outputs(&mut self.pv);
        self.force_at_start = self.pv[idx(p, "rackForce")];
        self.plant
            .step(&mut self.pv, self.t_plant, self.step, &mut log)
            .map_err(|e| format!("plant step: {e:?}"))?;
        self.t_plant += self.step;
        self.n += 1;
        Ok((il, ia))
    }
}

fn hex(data: &[u8]) -> String {
    data.iter().map(|b| format!("{b:02x}")).collect()
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rig-emulator: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), String> {
    let o = parse_args()?;
    if let Some(p) = o.priority {
        pacing::realtime_priority(p).map_err(|e| format!("--priority {p}: {e}"))?;
    }
    let codec = match &o.dbc {
        Some(f) => RigCodec::load(std::path::Path::new(f))?,
        None => RigCodec::from_dbc("eps_rig.dbc (built in)", RIG_DBC)?,
    };
    let adapter_type = &models::hardware_adapter::MODEL_TYPE;
    let mut rig_params = adapter_type.start_values();
    for (name, x) in &o.rig {
        let allowed = [
            "currentLoopBandwidth",
            "currentLimit",
            "encoderCountsPerRevolution",
        ];
        if !allowed.contains(&name.as_str()) {
            return Err(format!(
                "--rig {name}: allowed names are {}",
                allowed.join(", ")
            ));
        }
        rig_params[idx(adapter_type, name)] = *x;
    }
    let fc = rig_params[idx(adapter_type, "currentLoopBandwidth")];
    let limit = rig_params[idx(adapter_type, "currentLimit")];
    let (plant, mut pv) = build(exported("EpsPlant"), &o.plant)?;
    plant.update_outputs(&mut pv);
    let (driver, dv) = build(exported("Driver"), &o.driver)?;
    let mut rig = Rig {
        codec,
        plant,
        pv,
        driver,
        dv,
        load: Drive::new(fc, o.step, limit),
        assist: Drive::new(fc, o.step, limit),
        counts: rig_params[idx(adapter_type, "encoderCountsPerRevolution")],
        step: o.step,
        driver_every: o.driver_every,
        n: 0,
        t_plant: 0.0,
        t_driver: 0.0,
        torque: 0.0,
        reference: 0.0,
        force_at_start: 0.0,
    };

    let socket = UdpSocket::bind(o.listen).map_err(|e| format!("--listen {}: {e}", o.listen))?;
    let other = UdpSocket::bind(SocketAddr::new(o.listen.ip(), 0))
        .map_err(|e| format!("second socket for --inject source: {e}"))?;
    socket
        .set_read_timeout(Some(Duration::from_millis(100)))
        .map_err(|e| e.to_string())?;
    let mut record = match &o.record {
        Some(f) => {
            let mut w = BufWriter::new(File::create(f).map_err(|e| format!("--record {f}: {e}"))?);
            writeln!(
                w,
                "index,wallTime,id,len,data,checksumValid,loadCurrentCommand,assistCurrentCommand,enable,counter"
            )
            .map_err(|e| e.to_string())?;
            Some(w)
        }
        None => None,
    };
    let mut trace = match &o.trace {
        Some(f) => {
            let mut w = BufWriter::new(File::create(f).map_err(|e| format!("--trace {f}: {e}"))?);
            writeln!(
                w,
                "period,time,counter,driverTorque,steeringWheelAngleReference,{},loadCurrent,assistCurrent,rackForceAtStart",
                PLANT_TRACE.join(",")
            )
            .map_err(|e| e.to_string())?;
            Some(w)
        }
        None => None,
    };
    println!(
        "rig-emulator: listening on {} for the adapter at {}",
        o.listen, o.adapter
    );
    std::io::stdout().flush().ok();

    let epoch = Instant::now();
    let mut last = None::<Instant>;
    let mut index = 0u64;
    let mut seq = 0u8;
    let mut injected = vec![false; o.inject.len()];
    let mut buf = [0u8; 4096];
    let mut frames = [CanFrame::default(); 64];
    let mut fuzzer = Fuzzer {
        state: o.fuzz_seed ^ 0x5DEE_CE66_D1CE_5EED,
        sent: 0,
        period: 0,
    };
    loop {
        if let Some(l) = last
            && l.elapsed().as_secs_f64() > o.idle_exit
        {
            break;
        }
        let (n, from) = match socket.recv_from(&mut buf) {
            Ok(x) => x,
            // a signal (a stop and continue, a profiler attaching) interrupts the wait; that
            // is not the adapter's fault and not an end of the run
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                if last.is_none() && epoch.elapsed().as_secs_f64() > o.idle_exit.max(60.0) {
                    break;
                }
                continue;
            }
            Err(e) => return Err(format!("receive: {e}")),
        };
        if from != o.adapter {
            continue;
        }
        last = Some(Instant::now());
        let count = match cannelloni::decode(&buf[..n], &mut frames) {
            Ok(c) => c,
            Err(r) => {
                eprintln!("rig-emulator: refused a datagram: {}", r.name());
                continue;
            }
        };
        for f in &frames[..count] {
            let cmd = rig.codec.decode_command(f);
            if let Some(w) = record.as_mut() {
                let wall = epoch.elapsed().as_secs_f64();
                let (ok, fields) = match &cmd {
                    Ok(c) => (
                        1,
                        format!(
                            "{},{},{},{}",
                            c.load_current,
                            c.assist_current,
                            u8::from(c.enable),
                            c.counter
                        ),
                    ),
                    Err(_) => (0, ",,,".to_string()),
                };
                writeln!(
                    w,
                    "{index},{wall:.6},{},{},{},{ok},{fields}",
                    f.id,
                    f.len,
                    hex(f.payload())
                )
                .and_then(|_| w.flush())
                .map_err(|e| format!("--record: {e}"))?;
            }
            index += 1;
            let Ok(cmd) = cmd else { continue };
            if !cmd.enable {
                // disabled: zero current, and nothing to answer
                rig.load.current = 0.0;
                rig.assist.current = 0.0;
                continue;
            }
            let t = rig.t_plant;
            let (il, ia) = rig.period(&cmd)?;
            if let Some(w) = trace.as_mut() {
                let p = &models::eps_plant::MODEL_TYPE;
                let vals: Vec<String> = PLANT_TRACE
                    .iter()
                    .map(|n| format!("{}", rig.pv[idx(p, n)]))
                    .collect();
                writeln!(
                    w,
                    "{},{},{},{},{},{},{il},{ia},{}",
                    rig.n - 1,
                    t + rig.step,
                    cmd.counter,
                    rig.torque,
                    rig.reference,
                    vals.join(","),
                    rig.force_at_start
                )
                .and_then(|_| w.flush())
                .map_err(|e| format!("--trace: {e}"))?;
            }
            if t >= o.stop_after - 1e-9 {
                continue;
            }
            let modulus = rig.codec.counter_modulus();
            let fault = t >= o.fault_at - 1e-9;
            let stale = ((u64::from(cmd.counter) + modulus - 1) % modulus) as u8;
            let counter = if t >= o.stale_from - 1e-9 {
                stale
            } else {
                cmd.counter
            };
            let (mut answer, _) = sim::answer(
                &rig.codec,
                rig.counts,
                &rig.sample(),
                (il, ia),
                counter,
                fault,
            );
            if t >= o.corrupt_from - 1e-9 {
                answer[0].data[7] ^= 0x5A;
                answer[1].data[7] ^= 0x5A;
            }
            for (i, (kind, at)) in o.inject.iter().enumerate() {
                if injected[i] || t < at - 1e-9 {
                    continue;
                }
                injected[i] = true;
                let mut out = [0u8; 512];
                let good = answer[0];
                let mut bad = good;
                let len = match kind {
                    Inject::Checksum => {
                        bad.data[7] ^= 0xFF;
                        cannelloni::encode(seq, &[bad], &mut out)
                    }
                    Inject::Length => {
                        bad.len = 6;
                        cannelloni::encode(seq, &[bad], &mut out)
                    }
                    Inject::Stale => {
                        let (f, _) = sim::answer(
                            &rig.codec,
                            rig.counts,
                            &rig.sample(),
                            (il, ia),
                            stale,
                            fault,
                        );
                        cannelloni::encode(seq, &f, &mut out)
                    }
                    Inject::UnknownId => {
                        bad.id = 0x3FF;
                        let n = cannelloni::encode(seq, &[bad], &mut out);
                        // and a remote frame of a known id
                        let mut rtr = good;
                        rtr.id |= CAN_RTR_FLAG;
                        let m = cannelloni::encode(seq, &[rtr], &mut out[n..]);
                        send_to(&socket, &out[n..n + m], o.adapter).map_err(|e| e.to_string())?;
                        n
                    }
                    Inject::Truncated => cannelloni::encode(seq, &[bad], &mut out) - 3,
                    Inject::Oversized => {
                        let n = cannelloni::encode(seq, &[bad], &mut out);
                        out[n] = 0xEE;
                        n + 1
                    }
                    Inject::Version => {
                        let n = cannelloni::encode(seq, &[bad], &mut out);
                        out[0] = 1;
                        n
                    }
                    Inject::Count => {
                        let n = cannelloni::encode(seq, &[bad], &mut out);
                        out[4] = 2;
                        n
                    }
                    Inject::Source => {
                        let n = cannelloni::encode(seq, &answer, &mut out);
                        send_to(&other, &out[..n], o.adapter).map_err(|e| e.to_string())?;
                        continue;
                    }
                };
                send_to(&socket, &out[..len], o.adapter).map_err(|e| e.to_string())?;
            }
            if o.fuzz > 0 {
                fuzz(&mut fuzzer, &rig.codec, &answer, cmd.counter, o.fuzz, |d| {
                    send_to(&socket, d, o.adapter)
                        .map(|_| ())
                        .map_err(|e| e.to_string())
                })?;
            }
            let mut out = [0u8; 64];
            let len = cannelloni::encode(seq, &answer, &mut out);
            seq = seq.wrapping_add(1);
            send_to(&socket, &out[..len], o.adapter).map_err(|e| format!("send: {e}"))?;
        }
    }
    Ok(())
}

/// `UdpSocket::send_to`, again when a signal interrupts it.
fn send_to(socket: &UdpSocket, data: &[u8], to: SocketAddr) -> std::io::Result<usize> {
    retry_interrupted(|| socket.send_to(data, to))
}

struct Fuzzer {
    state: u64,
    sent: u64,
    period: u64,
}

impl Fuzzer {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.state ^= self.state >> 12;
        self.state ^= self.state << 25;
        self.state ^= self.state >> 27;
        self.state.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
}

/// Before the answer of a period: with probability N/24000, one bad datagram. Half are
/// random bytes of random length; half are the period's answer datagram mutated (bytes
/// flipped, cut, extended, header fields changed). A candidate that the adapter would take
/// as a valid answer to the current command is dropped: the fuzz must not change the run.
fn fuzz(
    f: &mut Fuzzer,
    codec: &RigCodec,
    answer: &[CanFrame; 2],
    counter: u8,
    n: u64,
    mut send: impl FnMut(&[u8]) -> Result<(), String>,
) -> Result<(), String> {
    const PERIODS: u64 = 24_000;
    f.period += 1;
    // spread n datagrams over the periods: this period gets its share, rounded by chance
    let due = n * f.period / PERIODS;
    while f.sent < due.min(n) {
        f.sent += 1;
        let mut d = [0u8; 600];
        let len;
        if f.next().is_multiple_of(2) {
            len = (f.next() % 600) as usize;
            for b in d.iter_mut().take(len) {
                *b = f.next() as u8;
            }
        } else {
            let mut l = cannelloni::encode(0, answer, &mut d);
            match f.next() % 5 {
                0 => {
                    let flips = 1 + f.next() % 4;
                    for _ in 0..flips {
                        let i = (f.next() as usize) % l;
                        d[i] ^= 1 << (f.next() % 8);
                    }
                }
                1 => l = (f.next() as usize) % l,
                2 => {
                    let extra = 1 + (f.next() as usize) % 40;
                    for b in &mut d[l..l + extra] {
                        *b = f.next() as u8;
                    }
                    l += extra;
                }
                3 => d[(f.next() % 5) as usize] = f.next() as u8,
                _ => {
                    // a frame's length byte
                    let i = if f.next().is_multiple_of(2) {
                        9
                    } else {
                        9 + 13
                    };
                    d[i] = f.next() as u8;
                }
            }
            len = l;
        }
        let mut frames = [CanFrame::default(); 64];
        // harmful: a frame the adapter would accept for this command that is not one of
        // the true answer's (an exact copy is used as the answer itself: harmless)
        let harmful = cannelloni::decode(&d[..len], &mut frames).is_ok_and(|c| {
            frames[..c].iter().any(|fr| {
                let current = match codec.decode_answer(fr) {
                    Ok(eps_testbed::rig::codec::Answer::Encoders(e)) => e.counter == counter,
                    Ok(eps_testbed::rig::codec::Answer::Analog(a)) => a.counter == counter,
                    Err(_) => false,
                };
                current && !answer.contains(fr)
            })
        });
        if !harmful {
            send(&d[..len])?;
        }
    }
    Ok(())
}
