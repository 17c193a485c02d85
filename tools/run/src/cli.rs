//! The command line of `eps-run`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use eps_system::{Description, Literal};

use crate::fmu::{Message, status_name};
use crate::master::{self, End, Outcome, Scheme};
use crate::request::{Request, prepare};
use crate::rig::{FmuCache, Rig};
use crate::serve;

pub const HELP: &str = "\
eps-run: runs a rig (systems/*.toml: its FMUs, their rates, the connections and the
parameter sets) in a compiled co-simulation master, FMI 2 or FMI 3, at the FMUs' own speed,
or paced to the wall clock.

usage: eps-run SYSTEM.toml [options]

the FMUs
  --fmi 2|3               the FMI version of the FMUs (default 2)
  --fmus DIR              the packaged FMUs, DIR/fmi<v>/<model>.fmu (default: the fmus/
                          folder beside the description's folder, or $EPS_FMUS)
  --fmu COMPONENT=PATH    an FMU file of your own in a component's place (repeatable); its
                          variables come from its own modelDescription.xml

the values
  --set NAME              a parameter set of the description (default: nominal, where there
                          is one; none: no set)
  --param C.P=VALUE       a parameter of component C on top of the set (repeatable); VALUE
                          by P's type: a number, an integer or enumeration item, true/false,
                          or a string
  --param-from C.P=D.Q    C's parameter P takes D's variable Q as read after D's
                          initialisation (a --param of C.P wins)

the schedule
  --scheme gauss-seidel|jacobi
                          gauss-seidel (default): each output read after the inputs it
                          depends on directly are set, each FMU stepped at its own rate,
                          slow outputs held; jacobi: OSP libcosim's fixed-step algorithm
  --stop T                the stop time in s (default: the description's stopTime)
  --realtime              every base step starts at its wall-clock deadline (sleep, then
                          spin); prints the lateness percentiles and the overruns at the end
  --pacing spin|sleep     with --realtime: sleep until shortly before each deadline, then
                          spin (default), or only sleep (a core left free, later wake-ups)
  --priority N            run under SCHED_FIFO priority N (1-99; needs root or CAP_SYS_NICE):
                          nothing of ordinary priority preempts the loop

what it keeps
  --record C.V            a Real variable to record (repeatable; default: every connected
                          output)
  --sample N              record every N base steps (default 1)
  --out FILE              the recorded rows: FILE.csv (a time column and component.variable
                          headers, values that read back exactly) or FILE.npy (numpy.load)
  --limit C.V=BOUND       end the run as diverged when |C.V| exceeds BOUND (repeatable);
                          C.V-D.W=BOUND bounds a difference
  --limits-from T         check the limits from time T on (default 0)
  --limits-every N        check them every N base steps (default 1)
  --until C.V>=X          end the run at the first base step where C.V >= X (or <= X)

messages
  --verbose               the FMUs' information messages too (loggingOn); their warnings
                          and errors are printed in any case, on stderr
  --trace FILE            before each FMU call, write the component, the call and the base
                          step into FILE (one line, rewritten): after a crash it names the FMU
                          that was called

It prints one line at the end: the simulated time, the wall time, their ratio and how the
run ended. Exit status: 0 completed (or stopped by --until, or by an FMU), 1 diverged,
2 refused before the first step (a bad option, a description or FMU that does not fit, a
value an FMU refuses), 3 an FMU failed during the run.
";

fn next_value(
    args: &mut impl Iterator<Item = String>,
    option: &str,
    what: &str,
) -> Result<String, String> {
    args.next().ok_or_else(|| format!("{option} needs {what}"))
}

fn number<T: std::str::FromStr>(text: &str, option: &str, what: &str) -> Result<T, String> {
    text.trim()
        .parse()
        .map_err(|_| format!("{option} {text}: expected {what}"))
}

fn pair(text: &str, option: &str, form: &str) -> Result<(String, String), String> {
    match text.split_once('=') {
        Some((a, b)) if !a.is_empty() && !b.is_empty() => Ok((a.trim().to_string(), b.to_string())),
        _ => Err(format!("{option} {text}: expected {form}")),
    }
}

/// The parsed command line: the request, the description's path, the output file.
struct Command {
    request: Request,
    path: PathBuf,
    out: Option<PathBuf>,
    set_shown: String,
    priority: Option<u8>,
}

fn parse(argv: Vec<String>) -> Result<Option<Command>, String> {
    let mut args = argv.into_iter();
    let mut path: Option<PathBuf> = None;
    let mut fmi = 2;
    let mut fmu_dir: Option<PathBuf> = None;
    let mut fmus = Vec::new();
    let mut set = None;
    let mut params = Vec::new();
    let mut param_from = Vec::new();
    let mut scheme = Scheme::GaussSeidel;
    let mut stop = None;
    let mut realtime = false;
    let mut record: Option<Vec<String>> = None;
    let mut sample = 1;
    let mut out = None;
    let mut limits = Vec::new();
    let mut limits_from = 0.0;
    let mut limits_every = 1;
    let mut until = None;
    let mut logging_on = false;
    let mut trace = None;
    let mut priority: Option<u8> = None;
    let mut spin = true;
    while let Some(a) = args.next() {
        let a = a.as_str();
        match a {
            "-h" | "--help" => return Ok(None),
            "--fmi" => {
                let v = next_value(&mut args, a, "2 or 3")?;
                fmi = match v.as_str() {
                    "2" => 2,
                    "3" => 3,
                    _ => return Err(format!("--fmi {v}: allowed 2, 3")),
                };
            }
            "--fmus" => fmu_dir = Some(PathBuf::from(next_value(&mut args, a, "a folder")?)),
            "--fmu" => {
                let (c, p) = pair(
                    &next_value(&mut args, a, "COMPONENT=PATH")?,
                    a,
                    "COMPONENT=PATH, e.g. assistController=MyAssist.fmu",
                )?;
                fmus.push((c, PathBuf::from(p)));
            }
            "--set" => set = Some(next_value(&mut args, a, "a parameter set's name")?),
            "--param" => {
                let (k, v) = pair(
                    &next_value(&mut args, a, "C.P=VALUE")?,
                    a,
                    "COMPONENT.PARAMETER=VALUE",
                )?;
                params.push((k, Literal::String(v)));
            }
            "--param-from" => {
                let (k, v) = pair(
                    &next_value(&mut args, a, "C.P=D.Q")?,
                    a,
                    "COMPONENT.PARAMETER=COMPONENT.VARIABLE",
                )?;
                param_from.push((k, v.trim().to_string()));
            }
            "--scheme" => {
                scheme = serve::scheme(&next_value(&mut args, a, "gauss-seidel or jacobi")?)
                    .map_err(|e| format!("--{e}"))?
            }
            "--stop" => {
                stop = Some(number::<f64>(
                    &next_value(&mut args, a, "a time")?,
                    a,
                    "a time in s",
                )?)
            }
            "--realtime" => realtime = true,
            "--pacing" => {
                spin = match next_value(&mut args, a, "spin or sleep")?.as_str() {
                    "spin" => true,
                    "sleep" => false,
                    other => return Err(format!("--pacing {other}: allowed spin, sleep")),
                }
            }
            "--priority" => {
                priority = Some(number(
                    &next_value(&mut args, a, "N")?,
                    a,
                    "a priority, 1 to 99",
                )?)
            }
            "--record" => record.get_or_insert_with(Vec::new).push(next_value(
                &mut args,
                a,
                "COMPONENT.VARIABLE",
            )?),
            "--sample" => {
                sample = number(
                    &next_value(&mut args, a, "N")?,
                    a,
                    "a whole number of base steps",
                )?
            }
            "--out" => out = Some(PathBuf::from(next_value(&mut args, a, "a file")?)),
            "--limit" => {
                let (k, v) = pair(
                    &next_value(&mut args, a, "C.V=BOUND")?,
                    a,
                    "COMPONENT.VARIABLE=BOUND",
                )?;
                limits.push((k, number::<f64>(&v, a, "a bound (a number)")?));
            }
            "--limits-from" => {
                limits_from = number(&next_value(&mut args, a, "a time")?, a, "a time in s")?
            }
            "--limits-every" => {
                limits_every = number(
                    &next_value(&mut args, a, "N")?,
                    a,
                    "a whole number of base steps",
                )?
            }
            "--until" => {
                let text = next_value(&mut args, a, "C.V>=X or C.V<=X")?;
                let (at, op) = text
                    .find(">=")
                    .map(|i| (i, ">="))
                    .or_else(|| text.find("<=").map(|i| (i, "<=")))
                    .ok_or_else(|| {
                        format!("--until {text}: expected COMPONENT.VARIABLE>=VALUE or <=VALUE")
                    })?;
                let value = number::<f64>(&text[at + 2..], a, "a number after the comparison")?;
                until = Some((text[..at].trim().to_string(), serve::comparison(op)?, value));
            }
            "--verbose" => logging_on = true,
            "--trace" => trace = Some(PathBuf::from(next_value(&mut args, a, "a file")?)),
            other if other.starts_with('-') => {
                return Err(format!(
                    "unknown option '{other}' (eps-run --help lists them)"
                ));
            }
            other => {
                if path.is_some() {
                    return Err(format!("'{other}': one system description at a time"));
                }
                path = Some(PathBuf::from(other));
            }
        }
    }
    let path =
        path.ok_or("no system description given (eps-run SYSTEM.toml; --help lists the options)")?;
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let description = Description::parse(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let fmu_dir = fmu_dir
        .or_else(|| std::env::var_os("EPS_FMUS").map(PathBuf::from))
        .unwrap_or_else(|| beside(&path));
    let set_shown = match &set {
        Some(s) => s.clone(),
        None if description.set_names().contains(&"nominal") => "nominal".into(),
        None => "none".into(),
    };
    let mut request = Request::new(description, fmu_dir);
    request.fmi = fmi;
    request.fmus = fmus;
    request.set = set;
    request.params = params;
    request.param_from = param_from;
    request.scheme = scheme;
    request.stop = stop;
    request.realtime = realtime;
    request.spin = spin;
    request.record = record;
    request.sample = sample;
    request.limits = limits;
    request.limits_from = limits_from;
    request.limits_every = limits_every;
    request.until = until;
    request.logging_on = logging_on;
    request.trace = trace;
    Ok(Some(Command {
        request,
        path,
        out,
        set_shown,
        priority,
    }))
}

/// The fmus/ folder beside the description's folder (systems/x.toml -> fmus/).
fn beside(description: &Path) -> PathBuf {
    let dir = description
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    dir.join("..").join("fmus")
}

pub fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    if argv.first().map(String::as_str) == Some("--serve") {
        let Some(socket) = argv.get(1) else {
            eprintln!("eps-run: --serve needs the Unix socket's path");
            return ExitCode::from(2);
        };
        return match serve::serve(socket) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("eps-run --serve {socket}: {e}");
                ExitCode::from(2)
            }
        };
    }
    let command = match parse(argv) {
        Ok(Some(c)) => c,
        Ok(None) => {
            print!("{HELP}");
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("eps-run: {e}");
            return ExitCode::from(2);
        }
    };
    let shown = command.path.display().to_string();
    if let Some(p) = command.priority
        && let Err(e) = pacing::realtime_priority(p)
    {
        eprintln!("eps-run: --priority {p}: {e}");
        return ExitCode::from(2);
    }
    let (fmi, scheme) = (command.request.fmi, command.request.scheme);
    let mut cache = FmuCache::default();
    let (rig, setup) = match prepare(command.request, &mut cache) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("eps-run: {shown}: {e}");
            return ExitCode::from(2);
        }
    };
    // the last Error or Fatal message of each component, for the line that ends a failure
    let mut last_error: Vec<Option<String>> = vec![None; rig.components()];
    let mut on_message = |c: usize, m: &Message| {
        eprintln!("{}: [{}] {}", rig.name(c), status_name(m.status), m.text);
        if m.status >= 3 {
            last_error[c] = Some(m.text.clone());
        }
    };
    let outcome = match master::run(&rig, &setup, &mut on_message) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("eps-run: {shown}: {e}");
            return ExitCode::from(2);
        }
    };
    if let Some(out) = &command.out
        && let Err(e) = crate::output::write(out, &outcome.columns, &outcome.rows)
    {
        eprintln!("eps-run: cannot write {}: {e}", out.display());
        return ExitCode::from(2);
    }
    println!(
        "{}",
        summary(
            &rig,
            &setup,
            &outcome,
            fmi,
            scheme,
            &command.set_shown,
            &last_error
        )
    );
    if let Some(l) = &outcome.lateness {
        let how = if setup.spin {
            "sleep, then spin"
        } else {
            "sleep"
        };
        println!(
            "real time ({how}; {}): {}",
            pacing::scheduling(),
            l.summary("base step")
        );
        if let Some(b) = &outcome.busy {
            println!(
                "the steps' own time: {}; {} longer than the base step",
                b.percentiles(),
                b.overruns()
            );
        }
    }
    if let Some(out) = &command.out {
        println!("wrote {} ({} rows)", out.display(), outcome.row_count());
    }
    if let Some(t) = &setup.trace {
        println!("the last FMU call is in {}", t.display());
    }
    ExitCode::from(match outcome.end {
        End::Completed { .. } | End::Until { .. } | End::Terminated { .. } => 0,
        End::Diverged { .. } => 1,
        End::Failed { time: None, .. } => 2,
        End::Failed { .. } => 3,
    })
}

fn summary(
    rig: &Rig,
    setup: &master::Setup,
    o: &Outcome,
    fmi: u32,
    scheme: Scheme,
    set: &str,
    last_error: &[Option<String>],
) -> String {
    let simulated = match &o.end {
        End::Completed { time }
        | End::Until { time }
        | End::Diverged { time, .. }
        | End::Terminated { time, .. } => *time,
        End::Failed { time, .. } => time.unwrap_or(0.0),
    };
    // to the nanosecond: the step count times the base step is 102.09100000000001
    let shown = (simulated * 1e9).round() / 1e9;
    let wall = o.loop_wall.as_secs_f64();
    let ratio = if wall > 0.0 && simulated > 0.0 {
        if setup.realtime {
            format!("wall/simulated = {:.4}", wall / simulated)
        } else {
            format!("{:.0} times faster than real time", simulated / wall)
        }
    } else {
        "no step".to_string()
    };
    let port = |p: &crate::rig::Port| format!("{}.{}", rig.name(p.component), rig.variable(p).name);
    let how = match &o.end {
        End::Completed { .. } => "completed".to_string(),
        End::Until { time } => {
            let u = setup.until.as_ref().expect("an until");
            format!(
                "stopped at t = {time:.3} s: {} {} {}",
                port(&u.signal),
                if u.at_least { ">=" } else { "<=" },
                u.value
            )
        }
        End::Diverged { time, limit, value } => {
            let l = &setup.limits[*limit];
            let name = match &l.minus {
                Some(m) => format!("{} - {}", port(&l.signal), port(m)),
                None => port(&l.signal),
            };
            format!(
                "diverged at t = {time:.3} s: {name} = {value:.4}, outside ±{}",
                l.bound
            )
        }
        End::Failed {
            time,
            component,
            function,
            status,
            detail,
        } => {
            let when = match time {
                Some(t) => format!("failed at t = {t:.3} s"),
                None => "refused before the first step".to_string(),
            };
            let detail = detail
                .as_ref()
                .map(|d| format!(" ({d})"))
                .unwrap_or_default();
            let said = last_error[*component]
                .as_ref()
                .map(|m| format!(": {m}"))
                .unwrap_or_else(|| ": (the FMU logged no message)".into());
            format!(
                "{when}: {}: {function}{detail} returned {}{said}",
                rig.label(*component),
                status_name(*status)
            )
        }
        End::Terminated { time, component } => format!(
            "ended at t = {time:.3} s by {} (terminateSimulation)",
            rig.label(*component)
        ),
    };
    format!(
        "{}: {shown} s simulated in {wall:.4} s ({ratio}; setup {:.1} ms), FMI {fmi}, {}, set {set}: {how}",
        rig.description.name,
        o.setup_wall.as_secs_f64() * 1e3,
        match scheme {
            Scheme::GaussSeidel => "Gauss-Seidel",
            Scheme::Jacobi => "Jacobi",
        }
    )
}
