//! A loop paced to the wall clock on absolute deadlines, and how late it was.
//!
//! Each tick has a deadline, `epoch + k·period`, fixed in advance: a late tick does not
//! push the later ones back. Waiting for a deadline sleeps until [`SPIN`] before it and
//! spins the rest of the way, because `thread::sleep` alone wakes up tens to hundreds of
//! microseconds late on a virtual machine (and now and then milliseconds). The spinning
//! costs a part of a core; the lateness of every tick goes into a [`Lateness`] histogram
//! whose percentiles say what the pacing achieved.
//!
//! Used by the HardwareAdapter's `realTimePacing` (the end of each period) and by the
//! compiled master's `eps-run --realtime` (the start of each base step). Recording a tick
//! allocates nothing, so it may run inside an FMU's doStep.

#![forbid(unsafe_code)]

use std::time::{Duration, Instant};

/// How long before a deadline sleeping gives way to spinning: longer than the usual
/// oversleep of `thread::sleep` (its timer slack, 50 µs, and the wake-up), so that the
/// deadline is met by the spin.
pub const SPIN: Duration = Duration::from_micros(250);

/// Waits until `deadline` (sleeps, then spins) and returns the time it returned, never
/// before the deadline. A deadline already passed returns at once.
pub fn wait_until(deadline: Instant) -> Instant {
    let now = Instant::now();
    if now >= deadline {
        return now;
    }
    if deadline - now > SPIN {
        std::thread::sleep(deadline - now - SPIN);
    }
    loop {
        let now = Instant::now();
        if now >= deadline {
            return now;
        }
        std::hint::spin_loop();
    }
}

/// Runs the calling thread under SCHED_FIFO at `priority` (1 to 99): no thread of ordinary
/// priority preempts it, which on a shared machine is what keeps a paced loop on its
/// deadlines (a few ms of preemption otherwise, now and then). Needs root or CAP_SYS_NICE;
/// the error says so.
pub fn realtime_priority(priority: u8) -> Result<(), String> {
    use thread_priority::{
        RealtimeThreadSchedulePolicy, ThreadPriority, ThreadSchedulePolicy,
        set_thread_priority_and_policy, thread_native_id,
    };
    if !(1..=99).contains(&priority) {
        return Err(format!("priority {priority}: SCHED_FIFO takes 1 to 99"));
    }
    let value = priority.try_into().map_err(|e: String| e)?;
    set_thread_priority_and_policy(
        thread_native_id(),
        ThreadPriority::Crossplatform(value),
        ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo),
    )
    .map_err(|e| {
        format!(
            "cannot run under SCHED_FIFO priority {priority} ({e:?}): it needs root or CAP_SYS_NICE"
        )
    })
}

/// How the calling thread is scheduled, as /proc/self/stat says: "SCHED_FIFO priority 50",
/// "SCHED_OTHER" (unknown where there is no /proc).
pub fn scheduling() -> String {
    let Ok(stat) = std::fs::read_to_string("/proc/thread-self/stat") else {
        return "unknown scheduling".into();
    };
    // the fields after the command name, which is in parentheses and may hold spaces
    let fields: Vec<&str> = stat
        .rsplit_once(')')
        .map(|(_, rest)| rest.split_whitespace().collect())
        .unwrap_or_default();
    // rt_priority and policy are fields 40 and 41 (the 38th and 39th after the name)
    match (fields.get(37), fields.get(38)) {
        (Some(p), Some(&"1")) => format!("SCHED_FIFO priority {p}"),
        (Some(p), Some(&"2")) => format!("SCHED_RR priority {p}"),
        (_, Some(&"0")) => "SCHED_OTHER".into(),
        (_, Some(other)) => format!("scheduling policy {other}"),
        _ => "unknown scheduling".into(),
    }
}

/// Ticks of a fixed period from an epoch, and the lateness of each.
pub struct Pacer {
    epoch: Option<Instant>,
    period_ns: u64,
    /// sleep then spin (true), or sleep only
    spin: bool,
    /// when the last wait returned
    woke: Option<Instant>,
    pub lateness: Lateness,
    /// the work between two waits (a tick's own time); longer than a period counts
    pub busy: Lateness,
}

impl Pacer {
    /// A tick later than half a period counts as an overrun.
    pub fn new(period: Duration) -> Pacer {
        Pacer {
            epoch: None,
            period_ns: period.as_nanos() as u64,
            spin: true,
            woke: None,
            lateness: Lateness::new(period / 2),
            busy: Lateness::new(period),
        }
    }

    /// A pacer that only sleeps to each deadline (`thread::sleep`), for comparison: it
    /// leaves the core free but wakes up as late as the kernel's timers let it.
    pub fn sleeping(period: Duration) -> Pacer {
        Pacer {
            spin: false,
            ..Pacer::new(period)
        }
    }

    /// Whether it spins after sleeping (else it only sleeps).
    pub fn spins(&self) -> bool {
        self.spin
    }

    /// The deadline of tick `k`; the first call fixes the epoch (tick 0) at now.
    pub fn deadline(&mut self, k: u64) -> Instant {
        let epoch = *self.epoch.get_or_insert_with(Instant::now);
        epoch + Duration::from_nanos(self.period_ns.saturating_mul(k))
    }

    /// Waits until `deadline` and records how late the wait returned (and how long the
    /// work since the last wait took).
    pub fn wait(&mut self, deadline: Instant) -> Duration {
        if let Some(last) = self.woke {
            self.busy
                .record(Instant::now().saturating_duration_since(last));
        }
        let woke = if self.spin {
            wait_until(deadline)
        } else {
            let now = Instant::now();
            if now < deadline {
                std::thread::sleep(deadline - now);
            }
            Instant::now()
        };
        self.woke = Some(woke);
        let late = woke.saturating_duration_since(deadline);
        self.lateness.record(late);
        late
    }
}

/// 1 µs bins below 2 ms, 100 µs bins from there to 1 s, one count beyond.
const FINE: usize = 2000;
const FINE_NS: u64 = 1_000;
const COARSE: usize = 9980;
const COARSE_NS: u64 = 100_000;

/// A histogram of how late ticks were: percentiles to 1 µs below 2 ms (100 µs above), the
/// exact maximum, and the count of overruns.
pub struct Lateness {
    fine: Vec<u32>,
    coarse: Vec<u32>,
    beyond: u64,
    count: u64,
    max: Duration,
    overrun: Duration,
    overruns: u64,
}

impl Lateness {
    /// Lateness above `overrun` counts as an overrun.
    pub fn new(overrun: Duration) -> Lateness {
        Lateness {
            fine: vec![0; FINE],
            coarse: vec![0; COARSE],
            beyond: 0,
            count: 0,
            max: Duration::ZERO,
            overrun,
            overruns: 0,
        }
    }

    pub fn record(&mut self, late: Duration) {
        let ns = late.as_nanos().min(u64::MAX as u128) as u64;
        let fine = (ns / FINE_NS) as usize;
        if fine < FINE {
            self.fine[fine] += 1;
        } else {
            let coarse = ((ns - FINE as u64 * FINE_NS) / COARSE_NS) as usize;
            match self.coarse.get_mut(coarse) {
                Some(c) => *c += 1,
                None => self.beyond += 1,
            }
        }
        self.count += 1;
        self.max = self.max.max(late);
        if late > self.overrun {
            self.overruns += 1;
        }
    }

    pub fn count(&self) -> u64 {
        self.count
    }

    pub fn max(&self) -> Duration {
        self.max
    }

    pub fn overruns(&self) -> u64 {
        self.overruns
    }

    pub fn overrun_threshold(&self) -> Duration {
        self.overrun
    }

    /// The `p`-th percentile (0 < p ≤ 100, nearest rank) as the upper edge of its bin, or the
    /// maximum where that is lower: at least p % of the ticks were no later than this.
    /// Zero when nothing was recorded.
    pub fn percentile(&self, p: f64) -> Duration {
        if self.count == 0 {
            return Duration::ZERO;
        }
        let rank = ((p / 100.0 * self.count as f64).ceil() as u64).clamp(1, self.count);
        let mut seen = 0u64;
        let edges = (0..FINE)
            .map(|i| (self.fine[i], (i as u64 + 1) * FINE_NS))
            .chain((0..COARSE).map(|i| {
                (
                    self.coarse[i],
                    FINE as u64 * FINE_NS + (i as u64 + 1) * COARSE_NS,
                )
            }));
        for (n, upper) in edges {
            seen += u64::from(n);
            if seen >= rank {
                return Duration::from_nanos(upper).min(self.max);
            }
        }
        self.max
    }

    /// One line: the percentiles, the maximum and the overruns, e.g. "30000 ticks: lateness
    /// p50 2 µs, p99 9 µs, p99.9 21 µs, max 48.3 µs; 0 overruns (later than 500 µs)".
    pub fn summary(&self, tick: &str) -> String {
        format!(
            "{} {tick}s: lateness {}; {} overruns (later than {:.0} µs)",
            self.count,
            self.percentiles(),
            self.overruns,
            self.overrun.as_secs_f64() * 1e6
        )
    }

    /// "p50 2 µs, p99 9 µs, p99.9 21 µs, max 48.3 µs"
    pub fn percentiles(&self) -> String {
        let us = |d: Duration| d.as_secs_f64() * 1e6;
        format!(
            "p50 {:.0} µs, p99 {:.0} µs, p99.9 {:.0} µs, max {:.1} µs",
            us(self.percentile(50.0)),
            us(self.percentile(99.0)),
            us(self.percentile(99.9)),
            us(self.max)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The percentiles against the nearest-rank percentiles of the sorted samples: the
    /// reported value is never below the true one and at most one bin above it.
    #[test]
    fn percentiles_bound_the_sorted_samples_within_a_bin() {
        let mut h = Lateness::new(Duration::from_micros(500));
        // a deterministic spread over all three ranges
        let mut samples: Vec<u64> = (0..20_000u64)
            .map(|i| {
                let x = (i.wrapping_mul(2_654_435_761) % 1_000_003) as f64 / 1_000_003.0;
                (x.powi(6) * 3e9) as u64
            })
            .collect();
        for &ns in &samples {
            h.record(Duration::from_nanos(ns));
        }
        samples.sort_unstable();
        for p in [1.0, 50.0, 90.0, 99.0, 99.9, 100.0] {
            let rank = ((p / 100.0 * samples.len() as f64).ceil() as usize).max(1);
            let truth = samples[rank - 1];
            let got = h.percentile(p).as_nanos() as u64;
            let bin = if truth < FINE as u64 * FINE_NS {
                FINE_NS
            } else if truth < 1_000_000_000 {
                COARSE_NS
            } else {
                u64::MAX
            };
            assert!(got >= truth, "p{p}: {got} below the true {truth}");
            assert!(
                got - truth <= bin,
                "p{p}: {got} more than a bin above {truth}"
            );
        }
        assert_eq!(h.max().as_nanos() as u64, *samples.last().unwrap());
        assert_eq!(h.percentile(100.0), h.max());
        let over = samples.iter().filter(|&&ns| ns > 500_000).count() as u64;
        assert_eq!(h.overruns(), over);
        assert_eq!(h.count(), 20_000);
    }

    #[test]
    fn an_empty_histogram_reports_zero() {
        let h = Lateness::new(Duration::from_micros(500));
        assert_eq!(h.percentile(99.0), Duration::ZERO);
        assert!(h.summary("tick").starts_with("0 ticks: lateness p50 0 µs"));
    }

    /// Whatever the machine's load, a wait never returns before its deadline, and the
    /// deadlines are the epoch plus whole periods, not pushed back by a late tick.
    #[test]
    fn waits_never_return_early_and_deadlines_stay_on_the_grid() {
        let mut p = Pacer::new(Duration::from_micros(300));
        let d0 = p.deadline(0);
        for k in 0..50u64 {
            let d = p.deadline(k);
            assert_eq!(d - d0, Duration::from_micros(300) * k as u32);
            if k == 10 {
                // a tick that overruns by a whole period
                std::thread::sleep(Duration::from_micros(700));
            }
            let before = Instant::now();
            p.wait(d);
            assert!(Instant::now() >= d && Instant::now() >= before);
        }
        assert_eq!(p.lateness.count(), 50);
        assert!(
            p.lateness.overruns() >= 1,
            "the slept-through tick is an overrun"
        );
    }
}
