//! `HardwareAdapter`: the rig's I/O (paper §II-3, "low-level management"; §V-A). Between
//! the controllers and the plant, once per `adapterStep` on its own grid, it sends the
//! current references as a `RigCommand` frame and turns the rig's `RigEncoders` and
//! `RigAnalog` answers into measured signals, with the frame layouts read from a DBC
//! file (`resources/rig/eps_rig.dbc`).
//!
//! Backends (`backend`):
//! * `simulated`: an in-process rig ([`sim`]) between the controllers and `EpsPlant`:
//!   drives with current loops and limits, encoders, torque sensor, noise, delay. Values
//!   cross the frames' signals as over a real bus (scaling, rounding, limits), computed
//!   with [`RigCodec::carried_command`] and friends instead of packing bits in the same
//!   process (the same numbers, tested). Outputs have direct feedthrough:
//!   at a communication point on the adapter grid the applied currents follow from the
//!   references set there and the measurements from the plant signals set there.
//! * `udp` (cannelloni) and `socketcan`: the physical rig (or `rig-emulator`) in lockstep:
//!   each period sends one command and waits for the answers carrying its counter; the
//!   outputs after a step are the rig's answer to that step's last command. The plant
//!   inputs are ignored.
//!
//! Measured signals from the answers: θc = 2π·count/N, ur = (count/N)·screwLead/beltRatio
//! (N = encoderCountsPerRevolution), speeds from the differences of consecutive periods.
//! A missing answer (`watchdogTimeout`) or the rig's Fault bit (`stopOnRigFault`) makes
//! doStep return Error after commanding `Enable = 0`; terminate, reset and freeInstance
//! command `Enable = 0` too.

pub mod sim;

use std::cell::{Cell, RefCell};
use std::f64::consts::PI;

use super::load_drive::{BELT_RATIO, SCREW_LEAD};
use super::contract::units::*;
use super::contract::{Config, Log, Model, ModelType, Severity, StateReader, StepError, Var};
use crate::rig::codec::{Analog, Command, Encoders, RIG_DBC, RigCodec};
use crate::rig::session::{Failure, Session};
use crate::rig::{Link, socketcan, udp};
use sim::{Drive, Noise, Sample, SimRig};

crate::declare_enum! {
    pub enum BackendKind as BACKEND = "Backend" {
        Simulated = 1, "simulated", "In-process rig between the controllers and EpsPlant: current loops, encoders, torque sensor, noise, delay; values through the DBC frames' signals";
        Udp = 2, "udp", "The physical rig (or rig-emulator) over UDP in the cannelloni format, lockstep";
        SocketCan = 3, "socketcan", "The physical rig on a SocketCAN interface, lockstep";
    }
}

const LOAD_REF: &[&str] = &["loadCurrentReference"];
const ASSIST_REF: &[&str] = &["assistCurrentReference"];
const COLUMN: &[&str] = &["steeringWheelAngle"];
const LOAD_MOTOR: &[&str] = &["loadMotorAngle"];
const TORQUE: &[&str] = &["torsionBarTorque"];
const NONE: &[&str] = &[];

crate::declare_variables! {
    Time = Var::time(),
    // inputs: commands from the controllers
    LoadCurrentReference = Var::input("loadCurrentReference", 0.0, "Load-motor current reference (LoadController); positive pushes the rack towards +rackPosition").unit(&A).range(-1e3, 1e3),
    AssistCurrentReference = Var::input("assistCurrentReference", 0.0, "Assist-motor current reference (assist law)").unit(&A).range(-1e3, 1e3),
    // inputs: the plant's signals the simulated rig's sensors see (ignored by udp/socketcan)
    SteeringWheelAngle = Var::input("steeringWheelAngle", 0.0, "EpsPlant's column angle θc, seen by the column encoder (simulated backend)").unit(&RAD).display("deg").range(-1e4, 1e4),
    LoadMotorAngle = Var::input("loadMotorAngle", 0.0, "EpsPlant's load-motor angle θl, seen by the load-motor encoder (simulated backend)").unit(&RAD).display("deg").range(-1e6, 1e6),
    TorsionBarTorque = Var::input("torsionBarTorque", 0.0, "EpsPlant's torsion-bar torque Tcc, seen by the torque sensor (simulated backend)").unit(&N_M).range(-1e4, 1e4),
    // outputs
    LoadCurrent = Var::output("loadCurrent", "Load-motor current: applied to EpsPlant during the coming period (simulated), the current the rig's drive measured (udp, socketcan)").unit(&A).depends_on(LOAD_REF),
    AssistCurrent = Var::output("assistCurrent", "Assist-motor current: applied to EpsPlant during the coming period (simulated), the current the rig's drive measured (udp, socketcan)").unit(&A).depends_on(ASSIST_REF),
    SteeringWheelAngleMeasured = Var::output("steeringWheelAngleMeasured", "Column angle from the column encoder, 2π·count/N").unit(&RAD).display("deg").depends_on(COLUMN),
    SteeringWheelSpeedMeasured = Var::output("steeringWheelSpeedMeasured", "Column speed from the difference of consecutive encoder readings").unit(&RAD_PER_S).display("deg/s").depends_on(COLUMN),
    RackPositionMeasured = Var::output("rackPositionMeasured", "Rack position from the load-motor encoder, (count/N)·screwLead/beltRatio").unit(&M).display("mm").depends_on(LOAD_MOTOR),
    RackSpeedMeasured = Var::output("rackSpeedMeasured", "Rack speed from the difference of consecutive encoder readings").unit(&M_PER_S).display("mm/s").depends_on(LOAD_MOTOR),
    TorsionBarTorqueMeasured = Var::output("torsionBarTorqueMeasured", "Torque-sensor reading (0.01 N·m resolution)").unit(&N_M).depends_on(TORQUE),
    LoadCurrentMeasured = Var::output("loadCurrentMeasured", "Load-motor current the drive measures (1 mA resolution), that of the last period").unit(&A).depends_on(NONE),
    AssistCurrentMeasured = Var::output("assistCurrentMeasured", "Assist-motor current the drive measures (1 mA resolution), that of the last period").unit(&A).depends_on(NONE),
    FramesRejected = Var::int_output("framesRejected", "Frames and datagrams refused so far (wrong checksum, length, counter, id, source, version, count; truncated or oversized)"),
    RigFault = Var::bool_output("rigFault", "The rig's Fault bit in its last answer"),
    PacingJitter = Var::output("pacingJitter", "With realTimePacing: the largest lateness of a period's end behind its wall-clock deadline so far").unit(&S).display("ms"),
    // parameters
    BackendParameter = Var::enum_parameter("backend", &BACKEND, 1, "Where the rig is: simulated in-process, or the physical rig over UDP (cannelloni) or SocketCAN"),
    AdapterStep = Var::parameter("adapterStep", 1e-3, "Adapter period: one command and one answer per period (paper: 1 ms)").unit(&S).display("ms").range(1e-5, 1.0),
    DbcFile = Var::string_parameter("dbcFile", "rig/eps_rig.dbc", "DBC file of the rig's frames, relative to the FMU's resources folder, or absolute"),
    UdpRemote = Var::string_parameter("udpRemote", "127.0.0.1:20000", "udp backend: the rig's (cannelloni gateway's) address; datagrams from any other source are dropped"),
    UdpLocal = Var::string_parameter("udpLocal", "127.0.0.1:20001", "udp backend: the adapter's own address"),
    CanInterface = Var::string_parameter("canInterface", "can0", "socketcan backend: the CAN interface"),
    RealTimePacing = Var::bool_parameter("realTimePacing", false, "udp/socketcan: doStep returns no earlier than each period's wall-clock deadline, holding the last answer when one is late"),
    WatchdogTimeout = Var::parameter("watchdogTimeout", 0.02, "udp/socketcan: longest wait for a valid answer before doStep returns Error and the rig is disabled").unit(&S).display("ms").range(1e-4, 10.0),
    StopOnRigFault = Var::bool_parameter("stopOnRigFault", true, "Handle the rig's Fault bit like the watchdog: disable the rig and return Error"),
    Quantization = Var::bool_parameter("quantization", true, "simulated: round to whole encoder counts and to the frames' resolutions (false: exact values)"),
    EncoderCountsPerRevolution = Var::int_parameter("encoderCountsPerRevolution", 4096, "Counts per revolution N of both encoders").range(1.0, 4_194_304.0),
    BeltRatio = BELT_RATIO,
    ScrewLead = SCREW_LEAD,
    CurrentLoopBandwidth = Var::parameter("currentLoopBandwidth", 1000.0, "simulated: bandwidth fc of each drive's current loop (first-order lag)").unit(&HZ).range(1.0, 1e7),
    CurrentLimit = Var::parameter("currentLimit", 30.0, "simulated: |current| limit of each drive").unit(&A).range(0.0, 1e3),
    AngleNoise = Var::parameter("angleNoise", 0.0, "simulated: standard deviation of white noise on both encoder angles (before quantisation)").unit(&RAD).range(0.0, 1.0),
    TorqueNoise = Var::parameter("torqueNoise", 0.0, "simulated: standard deviation of white noise on the torque sensor").unit(&N_M).range(0.0, 100.0),
    CurrentNoise = Var::parameter("currentNoise", 0.0, "simulated: standard deviation of white noise on the measured currents").unit(&A).range(0.0, 10.0),
    NoiseSeed = Var::int_parameter("noiseSeed", 1, "simulated: seed of the noise generator (the same seed gives the same run)").range(0.0, 2_147_483_647.0),
    TransportDelay = Var::int_parameter("transportDelay", 0, "simulated: delay of the sensor signals in adapter periods").range(0.0, sim::MAX_DELAY as f64),
}

pub static MODEL_TYPE: ModelType = ModelType {
    name: "HardwareAdapter",
    description: "Hardware adapter (Nehaoua et al. 2013, section II, low-level management): the rig's CAN frames (DBC), simulated in-process or over UDP (cannelloni) or SocketCAN, with watchdog",
    variables: VARIABLES,
    default_experiment: (0.0, 2.0, 1e-3),
    documentation: "<p>Once per adapterStep: RigCommand (currents, Enable, Counter, CRC-8) to \
        the rig, RigEncoders and RigAnalog back, as described by the DBC file in \
        resources/rig. backend = simulated puts an in-process rig (current loops, \
        encoders, torque sensor, noise, delay) between the controllers and EpsPlant, with \
        direct feedthrough; udp (cannelloni format v2) and socketcan talk to the physical \
        rig in lockstep. No valid answer within watchdogTimeout, or the rig's Fault bit \
        with stopOnRigFault, disables the rig (Enable = 0) and doStep returns Error; \
        terminate, reset and freeInstance disable it too.</p>",
    // the default dbcFile is a file of the resources folder
    defaults_need_resources: true,
    resources: &[("rig/eps_rig.dbc", RIG_DBC.as_bytes())],
};

/// The outputs of one period, as numbers in value-reference order from `LoadCurrent`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Outputs {
    load_current: f64,
    assist_current: f64,
    angle: f64,
    angle_speed: f64,
    rack: f64,
    rack_speed: f64,
    torque: f64,
    load_measured: f64,
    assist_measured: f64,
    fault: bool,
}

/// Element-wise equality without a call to `memcmp` (this is on the hot path).
#[inline(always)]
fn same<const N: usize>(a: &[u64; N], b: &[u64; N]) -> bool {
    a.iter().zip(b).fold(true, |eq, (x, y)| eq & (x == y))
}

/// Valid while `key` (period, generation, inputs as bits) matches.
#[derive(Clone, Copy)]
struct SensorCache {
    key: [u64; 5],
    advance: sim::Advance,
    out: Outputs,
}

#[derive(Clone, Copy)]
struct CommandCache {
    key: [u64; 4],
    applied: (f64, f64),
}

enum Backend {
    Simulated(Box<SimRig>),
    Rig(Box<Session>),
}

pub struct HardwareAdapter {
    codec: RigCodec,
    ts: f64,
    start: f64,
    /// Periods completed.
    k: u64,
    counts_per_revolution: f64,
    /// Rack travel per load-motor radian, screwLead/beltRatio/(2π) [m/rad].
    rack_per_radian: f64,
    quantize: bool,
    stop_on_fault: bool,
    backend: Backend,
    out: Outputs,
    /// Angle and rack position of the last period, for the speeds.
    previous: Option<(f64, f64)>,
    clip_logged: bool,
    late_logged: bool,
    overrun_logged: bool,
    /// Set when a step failed: the rig is disabled and only a reset continues.
    failed: bool,
    /// The sensor and command sides of the coming period for the inputs they were
    /// computed from (see `sensor_part`, `command_part`).
    sensor_cache: RefCell<Option<SensorCache>>,
    command_cache: Cell<Option<CommandCache>>,
    /// Bumped when a restored state makes the caches stale for the same period.
    generation: u64,
}

/// Builds an instance from validated parameters (the `models!` list calls this).
pub fn create(cfg: &Config<'_>) -> Result<HardwareAdapter, String> {
    HardwareAdapter::new(cfg)
}

/// A transport built by the caller (tests put an in-memory rig here).
pub fn with_link(cfg: &Config<'_>, link: Box<dyn Link>) -> Result<HardwareAdapter, String> {
    HardwareAdapter::build(cfg, Some(link))
}

impl HardwareAdapter {
    pub fn new(cfg: &Config<'_>) -> Result<HardwareAdapter, String> {
        HardwareAdapter::build(cfg, None)
    }

    fn build(cfg: &Config<'_>, link: Option<Box<dyn Link>>) -> Result<HardwareAdapter, String> {
        let v = cfg.values;
        let s = |vr: Vr| cfg.strings[vr as usize].as_str();
        let dbc = s(Vr::DbcFile);
        if dbc.is_empty() {
            return Err("dbcFile is empty; give the rig's DBC file (default rig/eps_rig.dbc in the FMU's resources)".into());
        }
        let codec = RigCodec::load(&cfg.resource_path("dbcFile", dbc)?)?;
        let ts = v[Vr::AdapterStep as usize];
        let kind = BackendKind::from_value(
            Vr::BackendParameter.name(),
            v[Vr::BackendParameter as usize],
        )?;
        let quantize = v[Vr::Quantization as usize] != 0.0;
        if !quantize && kind != BackendKind::Simulated {
            return Err(format!(
                "quantization = false is possible only with backend = simulated ({}); a real rig's frames are quantised",
                BackendKind::Simulated as i32
            ));
        }
        let pacing = v[Vr::RealTimePacing as usize] != 0.0;
        let watchdog = v[Vr::WatchdogTimeout as usize];
        let session = |link: Box<dyn Link>| {
            Backend::Rig(Box::new(Session::new(
                link,
                codec.clone(),
                watchdog,
                ts,
                pacing,
            )))
        };
        let backend = match (kind, link) {
            (BackendKind::Simulated, None) => {
                let fc = v[Vr::CurrentLoopBandwidth as usize];
                let limit = v[Vr::CurrentLimit as usize];
                Backend::Simulated(Box::new(SimRig::new(
                    Drive::new(fc, ts, limit),
                    Drive::new(fc, ts, limit),
                    v[Vr::EncoderCountsPerRevolution as usize],
                    Noise {
                        angle: v[Vr::AngleNoise as usize],
                        torque: v[Vr::TorqueNoise as usize],
                        current: v[Vr::CurrentNoise as usize],
                    },
                    v[Vr::NoiseSeed as usize] as u64,
                    v[Vr::TransportDelay as usize] as usize,
                )))
            }
            (_, Some(link)) => session(link),
            (BackendKind::Udp, None) => {
                let remote = udp::parse_address("udpRemote", s(Vr::UdpRemote))?;
                let local = udp::parse_address("udpLocal", s(Vr::UdpLocal))?;
                session(Box::new(udp::UdpLink::open(local, remote)?))
            }
            (BackendKind::SocketCan, None) => session(Box::new(socketcan::SocketCanLink::open(
                s(Vr::CanInterface),
            )?)),
        };
        // the reading before the first period: the real rig's encoders read zero at
        // power-up (the rig starts centred); the simulated one's first reading is its own
        let previous = match backend {
            Backend::Rig(_) => Some((0.0, 0.0)),
            Backend::Simulated(_) => None,
        };
        Ok(HardwareAdapter {
            codec,
            ts,
            start: v[0],
            k: 0,
            counts_per_revolution: v[Vr::EncoderCountsPerRevolution as usize],
            rack_per_radian: v[Vr::ScrewLead as usize] / v[Vr::BeltRatio as usize] / (2.0 * PI),
            quantize,
            stop_on_fault: v[Vr::StopOnRigFault as usize] != 0.0,
            backend,
            out: Outputs::default(),
            previous,
            clip_logged: false,
            late_logged: false,
            overrun_logged: false,
            failed: false,
            sensor_cache: RefCell::new(None),
            command_cache: Cell::new(None),
            generation: 0,
        })
    }

    fn counter(&self, k: u64) -> u8 {
        // the modulus is a power of two (2^bits of the Counter signal): a mask, not a division
        (k & (self.codec.counter_modulus() - 1)) as u8
    }

    fn command(&self, v: &[f64], k: u64) -> Command {
        Command {
            load_current: v[Vr::LoadCurrentReference as usize],
            assist_current: v[Vr::AssistCurrentReference as usize],
            enable: true,
            counter: self.counter(k),
        }
    }

    fn angle(&self, counts: f64) -> f64 {
        2.0 * PI * counts / self.counts_per_revolution
    }

    /// Measured signals from the rig's answer: encoder angles [rad], torque, currents.
    fn measure(
        &self,
        (angle, load_motor_angle): (f64, f64),
        a: &Analog,
        fault: bool,
        applied: (f64, f64),
    ) -> Outputs {
        let rack = load_motor_angle * self.rack_per_radian;
        let (angle_speed, rack_speed) = match self.previous {
            Some((a0, r0)) => ((angle - a0) / self.ts, (rack - r0) / self.ts),
            None => (0.0, 0.0),
        };
        Outputs {
            load_current: applied.0,
            assist_current: applied.1,
            angle,
            angle_speed,
            rack,
            rack_speed,
            torque: a.torque,
            load_measured: a.load_current,
            assist_measured: a.assist_current,
            fault,
        }
    }

    /// The sensor side of period `k` of the simulated backend, without changing the
    /// adapter: what the adapter decodes from the rig's answer frames. Cached for the
    /// inputs it was computed from (a master reads the outputs and steps with the same).
    fn sensor_part(&self, rig: &SimRig, v: &[f64], k: u64) -> (sim::Advance, Outputs) {
        let sample = Sample {
            column_angle: v[Vr::SteeringWheelAngle as usize],
            load_motor_angle: v[Vr::LoadMotorAngle as usize],
            torque: v[Vr::TorsionBarTorque as usize],
        };
        let key = [
            k,
            self.generation,
            sample.column_angle.to_bits(),
            sample.load_motor_angle.to_bits(),
            sample.torque.to_bits(),
        ];
        if let Ok(c) = self.sensor_cache.try_borrow()
            && let Some(c) = c.as_ref()
            && same(&c.key, &key)
        {
            return (c.advance, c.out);
        }
        let p = rig.sense(k, &sample);
        let x = &p.exact;
        let (angles, analog) = if self.quantize {
            // what the adapter decodes from the rig's two answer frames (the same numbers
            // as packing and unpacking them, which the UDP backend does)
            let counter = self.counter(k);
            let cpr = rig.counts_per_revolution;
            let e = self.codec.carried_encoders(&Encoders {
                column: sim::counts(x.column_angle, cpr),
                load_motor: sim::counts(x.load_motor_angle, cpr),
                counter,
                fault: false,
            });
            let a = self.codec.carried_analog(&Analog {
                torque: x.torque,
                load_current: x.load_current,
                assist_current: x.assist_current,
                counter,
            });
            ((self.angle(e.column), self.angle(e.load_motor)), a)
        } else {
            let a = Analog {
                torque: x.torque,
                load_current: x.load_current,
                assist_current: x.assist_current,
                counter: 0,
            };
            ((x.column_angle, x.load_motor_angle), a)
        };
        let out = self.measure(angles, &analog, false, (0.0, 0.0));
        if let Ok(mut c) = self.sensor_cache.try_borrow_mut() {
            *c = Some(SensorCache {
                key,
                advance: p.advance,
                out,
            });
        }
        (p.advance, out)
    }

    /// The command side of period `k`: the command as the in-process rig decodes it,
    /// through the drives. Cached like the sensor side.
    fn command_part(&self, rig: &SimRig, v: &[f64], k: u64) -> (f64, f64) {
        let cmd = self.command(v, k);
        let key = [
            k,
            self.generation,
            cmd.load_current.to_bits(),
            cmd.assist_current.to_bits(),
        ];
        if let Some(c) = self.command_cache.get()
            && same(&c.key, &key)
        {
            return c.applied;
        }
        // what the rig decodes from the command frame
        let rx = self.codec.carried_command(&cmd);
        let commanded = if self.quantize {
            (rx.load_current, rx.assist_current)
        } else {
            (cmd.load_current, cmd.assist_current)
        };
        let applied = rig.drive(commanded);
        self.command_cache.set(Some(CommandCache { key, applied }));
        applied
    }

    /// One period of the simulated backend, without changing the adapter.
    fn simulated_period(
        &self,
        rig: &SimRig,
        v: &[f64],
        k: u64,
    ) -> (sim::Advance, (f64, f64), Outputs) {
        let (sensed, mut out) = self.sensor_part(rig, v, k);
        let applied = self.command_part(rig, v, k);
        out.load_current = applied.0;
        out.assist_current = applied.1;
        (sensed, applied, out)
    }

    /// Tolerance on grid times: a master's accumulated time drifts from k·T by far more
    /// than one rounding (1e-12 s after 8000 steps of 1 ms, seen), far less than this.
    fn grid_tolerance(&self) -> f64 {
        1e-6 * self.ts
    }

    fn on_grid(&self, t: f64) -> bool {
        (self.start + self.k as f64 * self.ts - t).abs() <= self.grid_tolerance()
    }

    /// Commands `Enable = 0` on a real transport (once the rig has been talked to).
    fn disable(&mut self) -> Option<std::io::Error> {
        let counter = self.counter(self.k);
        match &mut self.backend {
            Backend::Rig(s) if s.started() => s.disable(counter).err(),
            _ => None,
        }
    }

    fn fail(&mut self, log: &mut dyn Log, args: std::fmt::Arguments<'_>) -> StepError {
        let sent = match self.disable() {
            None => "the rig was sent Enable = 0 with zero currents",
            Some(_) => "sending Enable = 0 failed too",
        };
        self.failed = true;
        log.log(
            Severity::Error,
            format_args!("{args}; {sent}; the instance refuses further steps until reset"),
        );
        StepError::Error
    }

    fn run_period(&mut self, v: &[f64], log: &mut dyn Log) -> Result<(), StepError> {
        let k = self.k;
        let cmd = self.command(v, k);
        let clipped = self.codec.load_command.clips(cmd.load_current)
            || self.codec.assist_command.clips(cmd.assist_current);
        if clipped && !self.clip_logged {
            self.clip_logged = true;
            log.log(
                Severity::Warning,
                format_args!(
                    "current references {} A (load), {} A (assist) at t = {} s exceed the RigCommand range [{}, {}] A; sent limited (logged once)",
                    cmd.load_current,
                    cmd.assist_current,
                    self.start + k as f64 * self.ts,
                    self.codec.load_command.min,
                    self.codec.load_command.max
                ),
            );
        }
        let out = if let Backend::Simulated(rig) = &self.backend {
            let (sensed, applied, out) = self.simulated_period(rig, v, k);
            if let Backend::Simulated(rig) = &mut self.backend {
                rig.commit(k, &sensed, applied);
            }
            out
        } else {
            let Backend::Rig(session) = &mut self.backend else {
                unreachable!("simulated handled above")
            };
            let (frame, _) = self.codec.encode_command(&cmd);
            let reply = session.exchange(k, &frame, cmd.counter, log);
            match reply {
                Ok(r) => {
                    if !r.fresh && !self.late_logged {
                        self.late_logged = true;
                        log.log(
                            Severity::Warning,
                            format_args!(
                                "realTimePacing: no answer within period {k} (t = {} s); the previous answer is held until watchdogTimeout (logged once)",
                                self.start + (k + 1) as f64 * self.ts
                            ),
                        );
                    }
                    if session.overruns > 0 && !self.overrun_logged {
                        self.overrun_logged = true;
                        log.log(
                            Severity::Warning,
                            format_args!(
                                "realTimePacing: period {k} started after its deadline: the master does not keep up with the wall clock (logged once)"
                            ),
                        );
                    }
                    let currents = (r.analog.load_current, r.analog.assist_current);
                    let angles = (
                        self.angle(r.encoders.column),
                        self.angle(r.encoders.load_motor),
                    );
                    self.measure(angles, &r.analog, r.encoders.fault, currents)
                }
                Err(failure) => {
                    let name = session.describe().to_string();
                    let t = self.start + (k + 1) as f64 * self.ts;
                    return Err(match failure {
                        Failure::Watchdog { missing, waited } => self.fail(
                            log,
                            format_args!(
                                "watchdog: no valid {missing} answering RigCommand counter {} (period {k}, t = {t} s) within watchdogTimeout on {name} ({waited:.4} s since the last valid answer)",
                                cmd.counter
                            ),
                        ),
                        Failure::Io(e) => self.fail(
                            log,
                            format_args!("transport error on {name} in period {k} (t = {t} s): {e}"),
                        ),
                    });
                }
            }
        };
        if out.fault && !self.out.fault {
            log.log(
                Severity::Warning,
                format_args!(
                    "the rig reports a fault (RigEncoders.Fault = 1) at t = {} s",
                    self.start + (k + 1) as f64 * self.ts
                ),
            );
        }
        self.previous = Some((out.angle, out.rack));
        self.out = out;
        self.k += 1;
        if out.fault && self.stop_on_fault {
            return Err(self.fail(
                log,
                format_args!(
                    "stopOnRigFault: the rig reported a fault in period {k} (t = {} s)",
                    self.start + (k + 1) as f64 * self.ts
                ),
            ));
        }
        Ok(())
    }

    fn write(&self, v: &mut [f64], o: &Outputs) {
        // one length check; the constant indices below then need none
        let v = &mut v[..N_VARS];
        v[Vr::LoadCurrent as usize] = o.load_current;
        v[Vr::AssistCurrent as usize] = o.assist_current;
        v[Vr::SteeringWheelAngleMeasured as usize] = o.angle;
        v[Vr::SteeringWheelSpeedMeasured as usize] = o.angle_speed;
        v[Vr::RackPositionMeasured as usize] = o.rack;
        v[Vr::RackSpeedMeasured as usize] = o.rack_speed;
        v[Vr::TorsionBarTorqueMeasured as usize] = o.torque;
        v[Vr::LoadCurrentMeasured as usize] = o.load_measured;
        v[Vr::AssistCurrentMeasured as usize] = o.assist_measured;
        v[Vr::RigFault as usize] = if o.fault { 1.0 } else { 0.0 };
        // the simulated rig's frames are the adapter's own: nothing to refuse or pace
        let (rejected, jitter) = match &self.backend {
            Backend::Rig(s) => (s.rejections.count, s.jitter_max()),
            Backend::Simulated(_) => (0, 0.0),
        };
        v[Vr::FramesRejected as usize] = rejected as f64;
        v[Vr::PacingJitter as usize] = jitter;
    }
}

impl Model for HardwareAdapter {
    fn step(&mut self, v: &mut [f64], t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError> {
        self.step_state(v, t, h, log)?;
        self.update_outputs(v);
        Ok(())
    }

    /// The periods only; the outputs of the next one follow from the inputs set then.
    fn step_state(
        &mut self,
        v: &mut [f64],
        t: f64,
        h: f64,
        log: &mut dyn Log,
    ) -> Result<bool, StepError> {
        if self.failed {
            log.log(
                Severity::Error,
                format_args!("an earlier step failed and the rig was disabled; reset the instance to continue"),
            );
            return Err(StepError::Error);
        }
        let eps = self.grid_tolerance();
        while self.start + self.k as f64 * self.ts < t + h - eps {
            let r = self.run_period(v, log);
            // counted rejections show even when the step fails
            let o = self.out;
            self.write(v, &o);
            r?;
        }
        Ok(false)
    }

    fn update_outputs(&self, v: &mut [f64]) {
        if let Backend::Simulated(rig) = &self.backend
            && !self.failed
            && self.on_grid(v[0])
        {
            // feedthrough: the period that starts now, from the inputs set now
            let (_, _, out) = self.simulated_period(rig, v, self.k);
            self.write(v, &out);
            return;
        }
        self.write(v, &self.out);
    }

    fn save_state(&self, out: &mut Vec<f64>) {
        let (a, r) = self.previous.unwrap_or((f64::NAN, f64::NAN));
        let o = &self.out;
        out.extend_from_slice(&[
            self.k as f64,
            a,
            r,
            o.load_current,
            o.assist_current,
            o.angle,
            o.angle_speed,
            o.rack,
            o.rack_speed,
            o.torque,
            o.load_measured,
            o.assist_measured,
            f64::from(u8::from(o.fault)),
            f64::from(u8::from(self.failed)),
            // the grid's origin: a restored state is built from the saved values, whose
            // time is the time of the save, not of the start
            self.start,
            f64::from(u8::from(self.clip_logged)),
            f64::from(u8::from(self.late_logged)),
            f64::from(u8::from(self.overrun_logged)),
        ]);
        if let Backend::Simulated(rig) = &self.backend {
            rig.save(out);
        }
    }

    fn restore_refusal(&self) -> Option<String> {
        match &self.backend {
            Backend::Rig(session) => Some(format!(
                "the FMU state of a HardwareAdapter on {} cannot be restored: the physical rig cannot be rewound (getting a state is allowed; the rig was left as it is)",
                session.describe()
            )),
            Backend::Simulated(_) => None,
        }
    }

    fn restore_state(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        if let Some(why) = self.restore_refusal() {
            return Err(why);
        }
        let k = saved.count("the rig's periods")?;
        let s = saved.slice(17)?;
        // the periods' grid as a sampled block's (StateReader::next_sample)
        saved.next_sample("the rig's periods", s[13] + k as f64 * self.ts, self.ts)?;
        self.k = k;
        self.previous = (!s[0].is_nan()).then_some((s[0], s[1]));
        self.out = Outputs {
            load_current: s[2],
            assist_current: s[3],
            angle: s[4],
            angle_speed: s[5],
            rack: s[6],
            rack_speed: s[7],
            torque: s[8],
            load_measured: s[9],
            assist_measured: s[10],
            fault: s[11] != 0.0,
        };
        self.failed = s[12] != 0.0;
        self.start = s[13];
        self.clip_logged = s[14] != 0.0;
        self.late_logged = s[15] != 0.0;
        self.overrun_logged = s[16] != 0.0;
        if let Backend::Simulated(rig) = &mut self.backend {
            rig.restore(saved)?;
        }
        self.generation += 1;
        Ok(())
    }

    fn terminate(&mut self, log: &mut dyn Log) {
        if let Backend::Rig(s) = &self.backend
            && let Some(summary) = s.pacing_summary()
        {
            log.log(Severity::Info, format_args!("realTimePacing: {summary}"));
        }
        if let Some(e) = self.disable() {
            log.log(
                Severity::Warning,
                format_args!("terminate: sending Enable = 0 to the rig failed: {e}"),
            );
        }
    }
}

impl Drop for HardwareAdapter {
    /// reset and freeInstance: the rig must not keep the last currents.
    fn drop(&mut self) {
        let _ = self.disable();
    }
}

#[cfg(test)]
mod tests;
