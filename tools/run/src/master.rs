//! One run of a rig: instantiate every FMU, initialise each with its values, then step
//! the plan (Gauss-Seidel or Jacobi) to the stop time, recording the chosen outputs,
//! watching the limits and the stop condition, optionally paced to the wall clock.
//!
//! A run never panics on what an FMU does: an Error or Fatal status ends it with the time,
//! the component and the function ([`End::Failed`]); a limit crossed ends it as diverged.
//! Whatever was recorded up to the end is kept.

use std::fs::File;
use std::os::unix::fs::FileExt;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use eps_system::Value;
use pacing::{Lateness, Pacer};

use crate::fmu::{Call, CallFailed, Instance, Message};
use crate::plan::{self, Signal};
use crate::rig::{Port, Rig, Values, put};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scheme {
    GaussSeidel,
    Jacobi,
}

/// A bound on |signal| or on |signal − minus|.
#[derive(Clone, Debug)]
pub struct Limit {
    pub signal: Port,
    pub minus: Option<Port>,
    pub bound: f64,
}

/// Ends the run at the first base step where the signal is at least (or at most) `value`.
#[derive(Clone, Debug)]
pub struct Until {
    pub signal: Port,
    pub at_least: bool,
    pub value: f64,
}

pub struct Setup {
    pub values: Values,
    /// (target parameter, source variable): the target takes the source's value as read
    /// after the source's initialisation, over the set's value (a given value wins)
    pub param_from: Vec<(Port, Port)>,
    pub stop: f64,
    pub scheme: Scheme,
    pub record: Vec<Port>,
    /// record every `sample` base steps
    pub sample: usize,
    pub limits: Vec<Limit>,
    pub limits_from: f64,
    /// check the limits every `limits_every` base steps
    pub limits_every: usize,
    pub until: Option<Until>,
    pub realtime: bool,
    /// with `realtime`: sleep, then spin (true), or only sleep
    pub spin: bool,
    pub logging_on: bool,
    /// before each FMU call, the component, the call and the step are written here (one
    /// line, rewritten in place): after a crash it names the component that was called
    pub trace: Option<PathBuf>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum End {
    /// ran to the stop time
    Completed { time: f64 },
    /// the stop condition held
    Until { time: f64 },
    /// limit `limit` was crossed: the signal's value then
    Diverged { time: f64, limit: usize, value: f64 },
    /// an FMU call returned Error, Fatal (or Discard); `time` is None before the first step
    Failed {
        time: Option<f64>,
        component: usize,
        function: &'static str,
        status: u32,
        /// what the call was doing, where the function does not say ("rackMass = -1")
        detail: Option<String>,
    },
    /// an FMU asked to end the simulation (FMI 3 terminateSimulation)
    Terminated { time: f64, component: usize },
}

pub struct Outcome {
    pub end: End,
    /// "time", then "component.variable" per recorded signal
    pub columns: Vec<String>,
    /// the recorded rows, flat
    pub rows: Vec<f64>,
    /// instantiation and initialisation
    pub setup_wall: Duration,
    /// the steps
    pub loop_wall: Duration,
    /// with `realtime`: how late each base step started, how long each took, and whether
    /// the pacer spun after sleeping
    pub lateness: Option<Lateness>,
    pub busy: Option<Lateness>,
    pub spun: bool,
}

impl Outcome {
    pub fn row_count(&self) -> usize {
        self.rows.len() / self.columns.len().max(1)
    }
}

/// The trace codes of the FMI calls (`Setup::trace`), named by `CALLS`.
pub const CALLS: [&str; 8] = [
    "instantiate",
    "enterInitializationMode",
    "set (a parameter)",
    "exitInitializationMode",
    "get",
    "set",
    "doStep",
    "terminate",
];
const INSTANTIATE: u32 = 0;
const ENTER: u32 = 1;
const PARAMETER: u32 = 2;
const EXIT: u32 = 3;
const GET: u32 = 4;
const SET: u32 = 5;
const STEP: u32 = 6;
const TERMINATE: u32 = 7;

/// The trace of the FMU calls: one line of text, rewritten in place before each call, so
/// that after a crash it holds the last call made: "COMPONENT CALL STEP" as numbers (the
/// component's index, CALLS' index, the base step), then the same in words.
struct Tracer {
    file: Option<File>,
    names: Vec<String>,
}

/// The trace line's length, newline included: one write of a fixed size overwrites the
/// last line whole.
const TRACE_LINE: usize = 160;

impl Tracer {
    fn new(path: Option<&PathBuf>, names: Vec<String>) -> Tracer {
        Tracer {
            file: path.and_then(|p| File::create(p).ok()),
            names,
        }
    }

    #[inline]
    fn note(&self, component: usize, call: u32, step: u64) {
        if let Some(f) = &self.file {
            let mut line = format!(
                "{component} {call} {step}  {} {} at base step {step}",
                self.names.get(component).map_or("?", String::as_str),
                CALLS.get(call as usize).unwrap_or(&"?")
            );
            line.truncate(TRACE_LINE - 1);
            while line.len() < TRACE_LINE - 1 {
                line.push(' ');
            }
            line.push('\n');
            let _ = f.write_all_at(line.as_bytes(), 0);
        }
    }
}

/// Python's round(): halves to even, as the fmpy masters count steps.
fn round(x: f64) -> usize {
    x.round_ties_even().max(0.0) as usize
}

/// The instances of a run and the messages they log, passed on as they come.
struct Instances<'m> {
    list: Vec<Instance>,
    on_message: &'m mut dyn FnMut(usize, &Message),
}

impl Instances<'_> {
    /// Passes on component c's new messages (one load when there are none).
    #[inline]
    fn drain(&mut self, c: usize) {
        if self.list[c].inbox().has_new() {
            self.pass_on(c);
        }
    }

    #[cold]
    #[inline(never)]
    fn pass_on(&mut self, c: usize) {
        for m in self.list[c].inbox().take() {
            (self.on_message)(c, &m);
        }
    }

    /// A call of component c that returned `status` (above Warning) at `time`, its
    /// messages passed on first.
    fn failed(&mut self, c: usize, call: Call, status: u32, time: f64) -> End {
        self.drain(c);
        End::Failed {
            time: Some(time),
            component: c,
            function: self.list[c].function(call),
            status,
            detail: None,
        }
    }

    fn drain_all(&mut self) {
        for c in 0..self.list.len() {
            self.drain(c);
        }
    }
}

/// The outputs a run reads beyond the connected ones: the recorded and the watched.
fn extra(setup: &Setup) -> Vec<Signal> {
    setup
        .record
        .iter()
        .chain(
            setup
                .limits
                .iter()
                .flat_map(|l| std::iter::once(&l.signal).chain(&l.minus)),
        )
        .chain(setup.until.iter().map(|u| &u.signal))
        .map(|p| (p.component, p.index))
        .collect()
}

/// Runs the rig once; `on_message(component, message)` receives every message an FMU
/// logs, in the order they come. Errs (before any FMU is instantiated) only where the
/// schedule cannot be built: an algebraic loop.
pub fn run(
    rig: &Rig,
    setup: &Setup,
    on_message: &mut dyn FnMut(usize, &Message),
) -> Result<Outcome, String> {
    run_into(rig, setup, on_message, Vec::new())
}

/// `run`, recording into `rows` (cleared first): a server that hands back the last run's
/// rows reuses their memory, which a new allocation of megabytes would first have to
/// fault in page by page.
pub fn run_into(
    rig: &Rig,
    setup: &Setup,
    on_message: &mut dyn FnMut(usize, &Message),
    mut rows: Vec<f64>,
) -> Result<Outcome, String> {
    rows.clear();
    let extra = extra(setup);
    let gs = match setup.scheme {
        Scheme::GaussSeidel => Some(plan::gauss_seidel(rig, &extra)?),
        Scheme::Jacobi => None,
    };
    let h = rig.description.base_step;
    let mut columns = vec!["time".to_string()];
    for p in &setup.record {
        columns.push(format!(
            "{}.{}",
            rig.name(p.component),
            rig.variable(p).name
        ));
    }
    let mut out = Outcome {
        end: End::Completed { time: 0.0 },
        columns,
        rows,
        setup_wall: Duration::ZERO,
        loop_wall: Duration::ZERO,
        lateness: None,
        busy: None,
        spun: false,
    };
    let names = (0..rig.components())
        .map(|c| rig.name(c).to_string())
        .collect();
    let tracer = Tracer::new(setup.trace.as_ref(), names);
    let started = Instant::now();
    let mut inst = Instances {
        list: Vec::with_capacity(rig.components()),
        on_message,
    };
    let failed = |c: usize, e: CallFailed| End::Failed {
        time: None,
        component: c,
        function: e.function,
        status: e.status,
        detail: None,
    };
    for c in 0..rig.components() {
        tracer.note(c, INSTANTIATE, 0);
        match Instance::new(&rig.fmus[c], rig.name(c), setup.logging_on) {
            Ok(i) => inst.list.push(i),
            Err(e) => {
                inst.drain_all();
                out.end = failed(c, e);
                return Ok(out);
            }
        }
    }
    if let Err(end) = initialise(rig, setup, &mut inst, &tracer) {
        inst.drain_all();
        out.end = end;
        return Ok(finish(out, inst, &tracer));
    }
    out.setup_wall = started.elapsed();
    let period = Duration::from_secs_f64(h);
    let mut pacer = setup.realtime.then(|| {
        if setup.spin {
            Pacer::new(period)
        } else {
            Pacer::sleeping(period)
        }
    });
    let looped = Instant::now();
    out.end = match &gs {
        Some(p) => gauss_seidel(rig, setup, p, &mut inst, &tracer, &mut pacer, &mut out.rows),
        None => {
            let p = plan::jacobi(rig, &extra);
            jacobi(
                rig,
                setup,
                &p,
                &mut inst,
                &tracer,
                &mut pacer,
                &mut out.rows,
            )
        }
    };
    out.loop_wall = looped.elapsed();
    if let Some(p) = pacer {
        out.spun = p.spins();
        out.lateness = Some(p.lateness);
        out.busy = Some(p.busy);
    }
    Ok(finish(out, inst, &tracer))
}

/// Terminates the instances that can be, passes on what they log then, frees them.
fn finish(out: Outcome, mut inst: Instances<'_>, tracer: &Tracer) -> Outcome {
    for c in 0..inst.list.len() {
        tracer.note(c, TERMINATE, 0);
        inst.list[c].terminate();
        inst.drain(c);
    }
    drop(inst);
    out
}

/// Initialises the components, each after those it takes a parameter from.
fn initialise(
    rig: &Rig,
    setup: &Setup,
    inst: &mut Instances<'_>,
    tracer: &Tracer,
) -> Result<(), End> {
    let n = rig.components();
    let mut order: Vec<usize> = Vec::with_capacity(n);
    while order.len() < n {
        let before = order.len();
        for c in 0..n {
            let waits = setup.param_from.iter().any(|(t, s)| {
                t.component == c && s.component != c && !order.contains(&s.component)
            });
            if !order.contains(&c) && !waits {
                order.push(c);
            }
        }
        if order.len() == before {
            // a circle of parameters taken from each other: checked before the run
            for c in 0..n {
                if !order.contains(&c) {
                    order.push(c);
                }
            }
        }
    }
    for c in order {
        let failed = |e: CallFailed| End::Failed {
            time: None,
            component: c,
            function: e.function,
            status: e.status,
            detail: None,
        };
        tracer.note(c, ENTER, 0);
        let r = inst.list[c].enter_initialization(0.0);
        inst.drain(c);
        r.map_err(failed)?;
        let mut values = setup.values.set[c].clone();
        for (target, source) in setup.param_from.iter().filter(|(t, _)| t.component == c) {
            let mut x = [0.0];
            tracer.note(source.component, GET, 0);
            let s = inst.list[source.component].get_reals(&[source.vr], &mut x);
            inst.drain(source.component);
            if s > 1 {
                return Err(End::Failed {
                    time: None,
                    component: source.component,
                    function: inst.list[source.component].function(Call::GetReal),
                    status: s,
                    detail: Some(format!(
                        "reading {} for --param-from",
                        rig.variable(source).name
                    )),
                });
            }
            put(&mut values, target.index, Value::Real(x[0]));
        }
        for (index, value) in &setup.values.given[c] {
            put(&mut values, *index, value.clone());
        }
        let md = &rig.fmus[c].md;
        for (index, value) in &values {
            tracer.note(c, PARAMETER, 0);
            let var = &md.variables[*index];
            let r = inst.list[c].set_value(var, value);
            inst.drain(c);
            r.map_err(|e| match failed(e) {
                End::Failed {
                    time,
                    component,
                    function,
                    status,
                    ..
                } => End::Failed {
                    time,
                    component,
                    function,
                    status,
                    detail: Some(format!("setting {} = {}", var.name, shown(value))),
                },
                other => other,
            })?;
        }
        tracer.note(c, EXIT, 0);
        let r = inst.list[c].exit_initialization();
        inst.drain(c);
        r.map_err(failed)?;
    }
    Ok(())
}

/// The first limit crossed, and the value that crossed it: `value(i)` is limit i's signal
/// (or difference) now. NaN crosses every bound.
#[inline]
fn crossed(limits: &[Limit], value: impl Fn(usize) -> f64) -> Option<(usize, f64)> {
    limits.iter().enumerate().find_map(|(i, l)| {
        let v = value(i);
        // within: |v| ≤ bound, which NaN never is
        let within = v.abs() <= l.bound;
        (!within).then_some((i, v))
    })
}

/// A value as a message shows it.
pub fn shown(v: &Value) -> String {
    match v {
        Value::Real(x) => format!("{x:?}"),
        Value::Integer(n) => n.to_string(),
        Value::Boolean(b) => b.to_string(),
        Value::String(s) => format!("{s:?}"),
    }
}

#[inline]
fn holds(u: &Until, v: f64) -> bool {
    if u.at_least {
        v >= u.value
    } else {
        v <= u.value
    }
}

fn gauss_seidel(
    rig: &Rig,
    setup: &Setup,
    p: &plan::GaussSeidel,
    inst: &mut Instances<'_>,
    tracer: &Tracer,
    pacer: &mut Option<Pacer>,
    rows: &mut Vec<f64>,
) -> End {
    let h = rig.description.base_step;
    let n = rig.components();
    let steps = round(setup.stop / h);
    let first = round(setup.limits_from / h);
    let slot = |port: &Port| p.slot[&(port.component, port.index)];
    let record: Vec<usize> = setup.record.iter().map(slot).collect();
    let limit_slots: Vec<(usize, Option<usize>)> = setup
        .limits
        .iter()
        .map(|l| (slot(&l.signal), l.minus.as_ref().map(slot)))
        .collect();
    let until = setup.until.as_ref().map(|u| (u, slot(&u.signal)));
    let every: Vec<usize> = (0..n).map(|c| rig.description.every(c)).collect();
    // whether each component is at one of its communication points this base step, by
    // countdown (a division per visit would cost as much as some FMUs' steps)
    let mut due = vec![true; n];
    let mut countdown = vec![0usize; n];
    let mut time = vec![0.0f64; n];
    let mut vals = vec![0.0f64; p.slots];
    let widest = p
        .visits
        .iter()
        .map(|v| v.set_vrs.len().max(v.get_vrs.len()))
        .chain(p.late.iter().map(|l| l.set_vrs.len()))
        .max()
        .unwrap_or(0);
    let mut buf = vec![0.0f64; widest];
    // room for the whole run up front, up to 128 MB (a longer one grows as it goes)
    rows.reserve(((steps / setup.sample + 1) * (record.len() + 1)).min(1 << 24));
    for k in 0..=steps {
        if let Some(pacer) = pacer {
            let d = pacer.deadline(k as u64);
            pacer.wait(d);
        }
        for c in 0..n {
            due[c] = countdown[c] == 0;
            countdown[c] = if due[c] {
                every[c] - 1
            } else {
                countdown[c] - 1
            };
        }
        for v in &p.visits {
            if !due[v.component] {
                continue;
            }
            let i = &mut inst.list[v.component];
            if !v.set_vrs.is_empty() {
                let b = &mut buf[..v.set_vrs.len()];
                for (x, &s) in b.iter_mut().zip(&v.set_from) {
                    *x = vals[s];
                }
                tracer.note(v.component, SET, k as u64);
                let s = i.set_reals(&v.set_vrs, b);
                if s > 1 {
                    return inst.failed(v.component, Call::SetReal, s, k as f64 * h);
                }
            }
            tracer.note(v.component, GET, k as u64);
            let s = inst.list[v.component]
                .get_reals(&v.get_vrs, &mut vals[v.first..v.first + v.get_vrs.len()]);
            if s > 1 {
                return inst.failed(v.component, Call::GetReal, s, k as f64 * h);
            }
            inst.drain(v.component);
        }
        if k % setup.sample == 0 {
            rows.push(k as f64 * h);
            rows.extend(record.iter().map(|&s| vals[s]));
        }
        if k == steps {
            return End::Completed { time: k as f64 * h };
        }
        if k >= first
            && k % setup.limits_every == 0
            && let Some((limit, value)) = crossed(&setup.limits, |i| {
                let (a, b) = limit_slots[i];
                vals[a] - b.map_or(0.0, |b| vals[b])
            })
        {
            return End::Diverged {
                time: k as f64 * h,
                limit,
                value,
            };
        }
        if let Some((u, s)) = until
            && holds(u, vals[s])
        {
            return End::Until { time: k as f64 * h };
        }
        for c in 0..n {
            if !due[c] {
                continue;
            }
            let late = &p.late[c];
            if !late.set_vrs.is_empty() {
                let b = &mut buf[..late.set_vrs.len()];
                for (x, &s) in b.iter_mut().zip(&late.set_from) {
                    *x = vals[s];
                }
                tracer.note(c, SET, k as u64);
                let s = inst.list[c].set_reals(&late.set_vrs, b);
                if s > 1 {
                    return inst.failed(c, Call::SetReal, s, k as f64 * h);
                }
            }
            let step = every[c] as f64 * h;
            tracer.note(c, STEP, k as u64);
            let (s, terminate) = inst.list[c].do_step(time[c], step);
            time[c] += step;
            if s > 1 {
                return inst.failed(c, Call::DoStep, s, k as f64 * h);
            }
            inst.drain(c);
            if terminate {
                return End::Terminated {
                    time: (k + every[c]) as f64 * h,
                    component: c,
                };
            }
        }
    }
    End::Completed {
        time: steps as f64 * h,
    }
}

/// Where a Jacobi run keeps a value: (component, position among its outputs).
type Place = (usize, usize);

fn jacobi(
    rig: &Rig,
    setup: &Setup,
    p: &plan::Jacobi,
    inst: &mut Instances<'_>,
    tracer: &Tracer,
    pacer: &mut Option<Pacer>,
    rows: &mut Vec<f64>,
) -> End {
    let n = rig.components();
    let every: Vec<usize> = (0..n).map(|c| rig.description.every(c)).collect();
    // libcosim's clock: integer nanoseconds
    let ns = (rig.description.base_step * 1e9).round_ties_even() as u64;
    let steps = round(setup.stop / rig.description.base_step);
    let first = round(setup.limits_from / rig.description.base_step);
    let mut cache: Vec<Vec<f64>> = p.outputs.iter().map(|(v, _)| vec![0.0; v.len()]).collect();
    let mut visible = cache.clone();
    let at = |port: &Port| (port.component, p.position((port.component, port.index)));
    let record: Vec<(usize, usize)> = setup.record.iter().map(at).collect();
    let limit_at: Vec<(Place, Option<Place>)> = setup
        .limits
        .iter()
        .map(|l| (at(&l.signal), l.minus.as_ref().map(at)))
        .collect();
    let until = setup.until.as_ref().map(|u| (u, at(&u.signal)));
    let clock = |k: usize| (k as u64 * ns) as f64 / 1e9;
    // reads a component's outputs into its cache
    let read = |inst: &mut Instances<'_>,
                cache: &mut Vec<Vec<f64>>,
                c: usize,
                k: usize|
     -> Result<(), End> {
        tracer.note(c, GET, k as u64);
        let s = inst.list[c].get_reals(&p.outputs[c].0, &mut cache[c]);
        inst.drain(c);
        if s > 1 {
            return Err(inst.failed(c, Call::GetReal, s, clock(k)));
        }
        Ok(())
    };
    // makes them visible and sets the inputs they feed
    let transfer = |inst: &mut Instances<'_>,
                    cache: &[Vec<f64>],
                    visible: &mut [Vec<f64>],
                    c: usize,
                    k: usize|
     -> Result<(), End> {
        visible[c].copy_from_slice(&cache[c]);
        for &(t, vr, i) in &p.feeds[c] {
            tracer.note(t, SET, k as u64);
            let s = inst.list[t].set_reals(&[vr], &[cache[c][i]]);
            inst.drain(t);
            if s > 1 {
                return Err(inst.failed(t, Call::SetReal, s, clock(k)));
            }
        }
        Ok(())
    };
    // the initial values through the feedthrough chain, as libcosim passes them
    for _ in 0..2 {
        for c in 0..n {
            if let Err(e) = read(inst, &mut cache, c, 0)
                .and_then(|()| transfer(inst, &cache, &mut visible, c, 0))
            {
                return e;
            }
        }
    }
    for k in 0..steps {
        if let Some(pacer) = pacer {
            let d = pacer.deadline(k as u64);
            pacer.wait(d);
        }
        for (c, &m) in every.iter().enumerate() {
            if k % m != 0 {
                continue;
            }
            let (t0, t1) = (clock(k), clock(k + m));
            tracer.note(c, STEP, k as u64);
            let (s, terminate) = inst.list[c].do_step(t0, t1 - t0);
            inst.drain(c);
            if s > 1 {
                return inst.failed(c, Call::DoStep, s, t0);
            }
            if terminate {
                return End::Terminated {
                    time: t1,
                    component: c,
                };
            }
            if let Err(e) = read(inst, &mut cache, c, k) {
                return e;
            }
        }
        for (c, &m) in every.iter().enumerate() {
            if (k + 1) % m == 0
                && let Err(e) = transfer(inst, &cache, &mut visible, c, k)
            {
                return e;
            }
        }
        let value = |(c, i): (usize, usize)| visible[c][i];
        if (k + 1) % setup.sample == 0 {
            rows.push(clock(k + 1));
            rows.extend(record.iter().map(|&a| value(a)));
        }
        if k + 1 >= first
            && (k + 1) % setup.limits_every == 0
            && let Some((limit, value)) = crossed(&setup.limits, |i| {
                let (a, b) = limit_at[i];
                value(a) - b.map_or(0.0, value)
            })
        {
            return End::Diverged {
                time: clock(k + 1),
                limit,
                value,
            };
        }
        if let Some((u, a)) = until
            && holds(u, value(a))
        {
            return End::Until { time: clock(k + 1) };
        }
    }
    End::Completed { time: clock(steps) }
}
