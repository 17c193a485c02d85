//! One adapter period over a real transport: send the command, collect the rig's answers
//! to it, and watch the time. Lockstep (default): wait up to `watchdogTimeout` after the
//! send for both answers. Real-time pacing: collect answers until the period's wall-clock
//! deadline and return no earlier (the `pacing` crate's sleep-then-spin, on absolute
//! deadlines, each period's lateness kept in a histogram); without a fresh answer the last
//! one is held until `watchdogTimeout` has passed since the last valid answer. The first
//! answer, with none to hold, is waited for up to `watchdogTimeout`.

use std::io;
use std::time::{Duration, Instant};

use pacing::Pacer;

use super::codec::{Analog, Answer, Command, Encoders, RigCodec};
use super::{CanFrame, Link, Received, Reject};
use crate::log::{Log, Severity};

/// Counts refused frames and logs the first of each kind.
#[derive(Clone, Copy, Debug, Default)]
pub struct Rejections {
    pub count: u64,
    logged: u16,
}

impl Rejections {
    pub fn note(&mut self, r: Reject, source: &str, log: &mut dyn Log) {
        self.count += 1;
        let bit = 1u16 << (r as u8);
        if self.logged & bit == 0 {
            self.logged |= bit;
            log.log(
                Severity::Warning,
                format_args!(
                    "rejected a frame from {source}: {} (counted in framesRejected; further ones of this kind are counted, not logged)",
                    r.name()
                ),
            );
        }
    }
}

/// The rig's answer used for a period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reply {
    pub encoders: Encoders,
    pub analog: Analog,
    /// False when the answer of an earlier period is held (real-time pacing only).
    pub fresh: bool,
}

#[derive(Debug)]
pub enum Failure {
    /// No valid answer in time; names the frames that are missing.
    Watchdog {
        missing: &'static str,
        waited: f64,
    },
    Io(io::Error),
}

pub struct Session {
    link: Box<dyn Link>,
    /// The link's description, for messages.
    label: String,
    codec: RigCodec,
    watchdog: Duration,
    /// with real-time pacing: the periods' deadlines and how late each returned
    pacer: Option<Pacer>,
    last_valid: Option<Instant>,
    latest: Option<(Encoders, Analog)>,
    pub rejections: Rejections,
    /// Periods whose deadline had passed before the command was sent (pacing).
    pub overruns: u64,
    started: bool,
}

impl Session {
    pub fn new(
        link: Box<dyn Link>,
        codec: RigCodec,
        watchdog: f64,
        period: f64,
        pacing: bool,
    ) -> Session {
        Session {
            label: link.describe().to_string(),
            link,
            codec,
            watchdog: Duration::from_secs_f64(watchdog),
            pacer: pacing.then(|| Pacer::new(Duration::from_secs_f64(period))),
            last_valid: None,
            latest: None,
            rejections: Rejections::default(),
            overruns: 0,
            started: false,
        }
    }

    pub fn describe(&self) -> &str {
        &self.label
    }

    pub fn started(&self) -> bool {
        self.started
    }

    /// Largest lateness of a period's end behind its deadline so far, with pacing [s].
    pub fn jitter_max(&self) -> f64 {
        self.pacer
            .as_ref()
            .map_or(0.0, |p| p.lateness.max().as_secs_f64())
    }

    /// The pacing's lateness percentiles and overruns, and the time between a period's end
    /// and the next period's wait (the master's other work and the exchange), one line
    /// (None without pacing).
    pub fn pacing_summary(&self) -> Option<String> {
        self.pacer.as_ref().map(|p| {
            format!(
                "{}; between periods {}",
                p.lateness.summary("period"),
                p.busy.percentiles()
            )
        })
    }

    /// Commands zero current with `Enable = 0`.
    pub fn disable(&mut self, counter: u8) -> io::Result<()> {
        let (f, _) = self.codec.encode_command(&Command {
            load_current: 0.0,
            assist_current: 0.0,
            enable: false,
            counter,
        });
        self.link.send(&f)
    }

    /// Period `k`: sends `command` and returns the rig's answer to it.
    pub fn exchange(
        &mut self,
        k: u64,
        command: &CanFrame,
        counter: u8,
        log: &mut dyn Log,
    ) -> Result<Reply, Failure> {
        let period_end = self.pacer.as_mut().map(|p| p.deadline(k + 1));
        if period_end.is_some_and(|end| Instant::now() > end) {
            self.overruns += 1;
        }
        self.link.send(command).map_err(Failure::Io)?;
        self.started = true;
        let sent = Instant::now();
        self.last_valid.get_or_insert(sent);
        // with pacing a period waits until its deadline, and a late answer is covered by the
        // last one; before the first answer there is none to hold, so the watchdog decides
        let until = match period_end {
            Some(end) if self.latest.is_some() => end,
            _ => sent + self.watchdog,
        };
        let (mut enc, mut ana): (Option<Encoders>, Option<Analog>) = (None, None);
        let codec = &self.codec;
        let rejections = &mut self.rejections;
        // the messages name the transport while the link itself is borrowed for receiving
        let source = self.label.as_str();
        while enc.is_none() || ana.is_none() {
            let mut sink = |r: Received| match r {
                Received::Rejected(why) => rejections.note(why, source, log),
                Received::Frame(f) => match codec.decode_answer(&f) {
                    Err(why) => rejections.note(why, source, log),
                    Ok(Answer::Encoders(e)) if e.counter == counter => enc = Some(e),
                    Ok(Answer::Analog(a)) if a.counter == counter => ana = Some(a),
                    Ok(_) => rejections.note(Reject::StaleCounter, source, log),
                },
            };
            if !self.link.receive(until, &mut sink).map_err(Failure::Io)? {
                break;
            }
        }
        let now = Instant::now();
        let reply = match (enc, ana) {
            (Some(e), Some(a)) => {
                self.last_valid = Some(now);
                self.latest = Some((e, a));
                Reply {
                    encoders: e,
                    analog: a,
                    fresh: true,
                }
            }
            _ => {
                let missing = match (enc, ana) {
                    (None, None) => "RigEncoders and RigAnalog",
                    (None, _) => "RigEncoders",
                    _ => "RigAnalog",
                };
                let last = self.last_valid.unwrap_or(sent);
                let held = self
                    .latest
                    .filter(|_| self.pacer.is_some() && now.duration_since(last) <= self.watchdog);
                match held {
                    Some((e, a)) => Reply {
                        encoders: e,
                        analog: a,
                        fresh: false,
                    },
                    None => {
                        return Err(Failure::Watchdog {
                            missing,
                            waited: now.duration_since(last).as_secs_f64(),
                        });
                    }
                }
            }
        };
        if let (Some(pacer), Some(end)) = (self.pacer.as_mut(), period_end) {
            pacer.wait(end);
        }
        Ok(reply)
    }
}
