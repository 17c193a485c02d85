//! `eps-run --serve SOCKET`: the master as a server of the Python layer (`eps.native`),
//! which listens on the Unix socket SOCKET; this process connects to it and answers its
//! requests until the connection closes. The FMUs stay loaded between runs, so a run
//! costs its instances, its initialisation and its steps only.
//!
//! Every message is a frame: its length (8 bytes, little-endian), then its bytes. A
//! request is one JSON frame (`op`: `run` or `ping`); the answer to a run is a JSON frame
//! (how it ended, the columns, the row count, the FMUs' messages, the wall times), then
//! one frame of the recorded values, row after row, as little-endian float64.
//!
//! The FMUs' own output on stdout and stderr goes where this process's goes: the socket
//! carries only the protocol.

use std::collections::BTreeMap;
use std::io::{self, BufReader, BufWriter, Read, Write};
use std::os::unix::net::UnixStream;
use std::path::PathBuf;

use eps_system::{Description, File, Literal};
use serde::Deserialize;
use serde_json::{Value as Json, json};

use crate::fmu::status_name;
use crate::master::{self, End, Scheme};
use crate::request::{Request, prepare};
use crate::rig::FmuCache;

#[derive(Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct Wire {
    op: String,
    system: Option<File>,
    #[serde(default = "two")]
    fmi: u32,
    fmu_dir: Option<PathBuf>,
    #[serde(default)]
    fmus: BTreeMap<String, PathBuf>,
    set: Option<String>,
    #[serde(default)]
    params: Vec<(String, Literal)>,
    #[serde(default)]
    param_from: Vec<(String, String)>,
    stop: Option<f64>,
    scheme: Option<String>,
    record: Option<Vec<String>>,
    #[serde(default = "one")]
    sample: usize,
    #[serde(default)]
    limits: Vec<(String, f64)>,
    #[serde(default)]
    limits_from: f64,
    #[serde(default = "one")]
    limits_every: usize,
    until: Option<(String, String, f64)>,
    #[serde(default)]
    logging_on: bool,
    trace: Option<PathBuf>,
}

fn two() -> u32 {
    2
}

fn one() -> usize {
    1
}

pub fn serve(socket: &str) -> io::Result<()> {
    let stream = UnixStream::connect(socket)?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut writer = BufWriter::with_capacity(1 << 20, stream);
    let mut cache = FmuCache::default();
    // the last run's rows, whose memory the next run records into
    let mut rows: Vec<f64> = Vec::new();
    loop {
        let Some(frame) = read_frame(&mut reader)? else {
            return Ok(());
        };
        let header = match serde_json::from_slice::<Wire>(&frame) {
            Err(e) => refused(&format!("a request that does not read: {e}")),
            Ok(w) if w.op == "ping" => json!({"end": "pong", "calls": master::CALLS}),
            Ok(w) if w.op == "run" => {
                let (header, recorded) = answer(w, &mut cache, std::mem::take(&mut rows));
                rows = recorded;
                header
            }
            Ok(w) => refused(&format!("op '{}': allowed run, ping", w.op)),
        };
        write_frame(&mut writer, header.to_string().as_bytes())?;
        // the values as little-endian bytes, a block at a time
        writer.write_all(&(rows.len() as u64 * 8).to_le_bytes())?;
        let mut block = [0u8; 8192];
        for chunk in rows.chunks(block.len() / 8) {
            for (b, x) in block.chunks_exact_mut(8).zip(chunk) {
                b.copy_from_slice(&x.to_le_bytes());
            }
            writer.write_all(&block[..chunk.len() * 8])?;
        }
        writer.flush()?;
        if header["end"] == "refused" {
            rows.clear();
        }
    }
}

fn refused(message: &str) -> Json {
    json!({"end": "refused", "message": message})
}

/// A run's header, and its rows (in `rows`' memory; none when refused).
fn answer(w: Wire, cache: &mut FmuCache, mut rows: Vec<f64>) -> (Json, Vec<f64>) {
    rows.clear();
    let request = match request(w) {
        Ok(r) => r,
        Err(e) => return (refused(&e), rows),
    };
    let (rig, setup) = match prepare(request, cache) {
        Ok(x) => x,
        Err(e) => return (refused(&e), rows),
    };
    let mut messages: Vec<Json> = Vec::new();
    let mut on_message = |c: usize, m: &crate::fmu::Message| {
        messages.push(json!([rig.name(c), m.status, m.text]));
    };
    let outcome = match master::run_into(&rig, &setup, &mut on_message, rows) {
        Ok(o) => o,
        Err(e) => return (refused(&e), Vec::new()),
    };
    let mut header = json!({
        "columns": outcome.columns,
        "rows": outcome.row_count(),
        "setupWall": outcome.setup_wall.as_secs_f64(),
        "loopWall": outcome.loop_wall.as_secs_f64(),
        "messages": messages,
    });
    let h = header.as_object_mut().expect("an object");
    let mut put = |k: &str, v: Json| {
        h.insert(k.to_string(), v);
    };
    match outcome.end {
        End::Completed { time } => {
            put("end", json!("completed"));
            put("time", json!(time));
        }
        End::Until { time } => {
            put("end", json!("until"));
            put("time", json!(time));
        }
        End::Diverged { time, limit, value } => {
            put("end", json!("diverged"));
            put("time", json!(time));
            put("limit", json!(limit));
            put("value", json!(value));
        }
        End::Failed {
            time,
            component,
            function,
            status,
            detail,
        } => {
            put("end", json!("failed"));
            put("time", json!(time));
            put("component", json!(rig.name(component)));
            put(
                "file",
                json!(rig.fmus[component].path.display().to_string()),
            );
            put("function", json!(function));
            put("status", json!(status));
            put("statusName", json!(status_name(status)));
            put("detail", json!(detail));
        }
        End::Terminated { time, component } => {
            put("end", json!("terminated"));
            put("time", json!(time));
            put("component", json!(rig.name(component)));
        }
    }
    (header, outcome.rows)
}

fn request(w: Wire) -> Result<Request, String> {
    let file = w.system.ok_or("a run without its system")?;
    let description = Description::from_file(file)?;
    let mut r = Request::new(
        description,
        w.fmu_dir
            .ok_or("a run without fmuDir (the packaged FMUs' folder)")?,
    );
    r.fmi = w.fmi;
    r.fmus = w.fmus.into_iter().collect();
    r.set = Some(w.set.unwrap_or_else(|| "none".into()));
    r.params = w.params;
    r.lenient = true;
    r.param_from = w.param_from;
    r.stop = w.stop;
    r.scheme = scheme(w.scheme.as_deref().unwrap_or("gauss-seidel"))?;
    r.record = w.record;
    r.sample = w.sample;
    r.limits = w.limits;
    r.limits_from = w.limits_from;
    r.limits_every = w.limits_every;
    r.until = match w.until {
        None => None,
        Some((s, op, v)) => Some((s, comparison(&op)?, v)),
    };
    r.logging_on = w.logging_on;
    r.trace = w.trace;
    Ok(r)
}

pub fn scheme(text: &str) -> Result<Scheme, String> {
    match text {
        "gauss-seidel" => Ok(Scheme::GaussSeidel),
        "jacobi" => Ok(Scheme::Jacobi),
        other => Err(format!("scheme '{other}': allowed gauss-seidel, jacobi")),
    }
}

/// ">=" (at least) or "<=" (at most).
pub fn comparison(op: &str) -> Result<bool, String> {
    match op {
        ">=" => Ok(true),
        "<=" => Ok(false),
        other => Err(format!("'{other}': allowed >=, <=")),
    }
}

fn read_frame(r: &mut impl Read) -> io::Result<Option<Vec<u8>>> {
    let mut len = [0u8; 8];
    match r.read_exact(&mut len) {
        Ok(()) => {}
        Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => return Ok(None),
        Err(e) => return Err(e),
    }
    let n = u64::from_le_bytes(len);
    if n > 1 << 32 {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("a request frame of {n} bytes"),
        ));
    }
    let mut buf = vec![0u8; n as usize];
    r.read_exact(&mut buf)?;
    Ok(Some(buf))
}

fn write_frame(w: &mut impl Write, bytes: &[u8]) -> io::Result<()> {
    w.write_all(&(bytes.len() as u64).to_le_bytes())?;
    w.write_all(bytes)
}
