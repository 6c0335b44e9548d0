//! Throughput of the step loop, and how it scales with the particle count and the threads.
//!
//! A scene is run to a stated time after first contact (so that the contact passes and the
//! plastic flow are live), then the same state is stepped `steps` times on a pool of each thread
//! count. Reported: particles, pairs in the neighbour list (with the Verlet skin), pair visits
//! per step (both stages of the midpoint step, from the pass counters), seconds per step,
//! particle-steps/s and pair visits/s. Performance is measured,
//! never asserted: the numbers go to `reports/bench/`.
//!
//! Scaling: the same at a ladder of resolutions; the exponent of time per step against
//! particles is the least-squares slope in log–log (1 means linear).
//!
//! Memory: the process's peak resident set (VmHWM of `/proc/self/status`, Linux) over the
//! particle count, and, per timing, how much the resident set grew between its first and last
//! step (zero when a long run does not grow).
//!
//! CPU time beside wall time (Linux): the run time of the timing pool's threads over a timing
//! (the first field of each thread's `/proc/thread-self/schedstat`, in ns, read on every thread
//! of the pool before and after), and the share of the machine's CPU time stolen by the
//! hypervisor meanwhile (the `steal` column of `/proc/stat`'s `cpu` line). Wall time also counts
//! the time the threads waited for a core (other processes, other tenants); the CPU time does not,
//! so a timing disturbed by a neighbour can be told apart from a slower code. Idle pool threads
//! spin a little before they sleep, and that counts: at several threads the CPU time is an upper
//! bound on the work.

use super::impact;
use crate::sph::{Plan, Simulation};
use serde::Serialize;
use std::time::Instant;

/// One timing.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Timing {
    pub threads: usize,
    pub steps: u64,
    pub seconds: f64,
    pub seconds_per_step: f64,
    pub particle_steps_per_s: f64,
    pub pair_visits_per_s: f64,
    /// Resident set after the last timed step minus after the first (bytes; `None` where
    /// `/proc/self/status` cannot be read): what the step loop itself keeps allocating.
    pub rss_growth_bytes: Option<i64>,
    /// CPU time of the timing pool's threads over the timed steps (s; `None` where
    /// `/proc/thread-self/schedstat` cannot be read).
    pub cpu_seconds: Option<f64>,
    /// Particle-steps per CPU second (particles × steps / `cpu_seconds`).
    pub particle_steps_per_cpu_s: Option<f64>,
    /// Share of the machine's CPU time stolen by the hypervisor during the timing (0–1; `None`
    /// where `/proc/stat` cannot be read).
    pub steal_fraction: Option<f64>,
}

/// Timings of one state at several thread counts.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Bench {
    pub particles: usize,
    /// Directed pairs of the same-body and cross-body neighbour lists (skin included).
    pub list_pairs: usize,
    /// Directed pairs visited per step by the pair loops (two stages).
    pub pair_visits_per_step: f64,
    pub timings: Vec<Timing>,
    /// Resident memory; `None` where `/proc/self/status` cannot be read.
    pub memory: Option<Memory>,
}

/// Resident memory of this process around a timing (bytes).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Memory {
    /// Peak resident set so far (VmHWM).
    pub peak_rss_bytes: u64,
    /// `peak_rss_bytes` over the particle count.
    pub peak_rss_bytes_per_particle: f64,
    /// Resident set (VmRSS) before the timings (each timing steps its own copy of the state, so
    /// the resident set after them holds more; the growth of one timing is in [`Timing`]).
    pub rss_before_timing_bytes: u64,
    /// Resident set after the last timing.
    pub rss_after_timing_bytes: u64,
}

/// A field of `/proc/self/status` in bytes (the file gives kB).
fn proc_status_bytes(field: &str) -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with(field))?;
    let kb: u64 = line[field.len()..].trim().trim_end_matches("kB").trim().parse().ok()?;
    Some(kb * 1024)
}

/// Run time of the calling thread so far (ns), from `/proc/thread-self/schedstat`.
fn thread_cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// Run time of the threads of `pool` so far (s), summed over the pool.
fn pool_cpu_seconds(pool: &rayon::ThreadPool) -> Option<f64> {
    let each: Vec<Option<u64>> = pool.broadcast(|_| thread_cpu_ns());
    each.into_iter().sum::<Option<u64>>().map(|ns| ns as f64 * 1e-9)
}

/// (steal, total) CPU time of the machine so far (clock ticks), from `/proc/stat`'s `cpu` line.
fn machine_steal_and_total() -> Option<(u64, u64)> {
    let text = std::fs::read_to_string("/proc/stat").ok()?;
    let line = text.lines().find(|l| l.starts_with("cpu "))?;
    let ticks: Vec<u64> = line.split_whitespace().skip(1).map(|t| t.parse().ok()).collect::<Option<_>>()?;
    // user nice system idle iowait irq softirq steal [guest guest_nice, already in user and nice]
    let steal = *ticks.get(7)?;
    Some((steal, ticks.iter().take(8).sum()))
}

/// Step `start` `steps` times on `threads` threads.
pub fn time_steps(start: &Simulation, steps: u64, threads: usize) -> Result<(Timing, f64), String> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| e.to_string())?;
    let mut sim = start.clone();
    let before = sim.counters.same_pair_visits + sim.counters.cross_pair_visits;
    let mut rss_after_first = None;
    let (cpu_before, machine_before) = (pool_cpu_seconds(&pool), machine_steal_and_total());
    let seconds = pool.install(|| {
        let t0 = Instant::now();
        for k in 0..steps {
            sim.step()?;
            if k == 0 {
                rss_after_first = proc_status_bytes("VmRSS:");
            }
        }
        Ok::<f64, crate::sph::SimulationError>(t0.elapsed().as_secs_f64())
    });
    let cpu_seconds = cpu_before.zip(pool_cpu_seconds(&pool)).map(|(a, b)| b - a);
    let steal_fraction = machine_before
        .zip(machine_steal_and_total())
        .and_then(|((s0, t0), (s1, t1))| (t1 > t0).then(|| (s1 - s0) as f64 / (t1 - t0) as f64));
    let rss_growth_bytes = rss_after_first.zip(proc_status_bytes("VmRSS:")).map(|(a, b)| b as i64 - a as i64);
    let seconds = seconds.map_err(|e| e.to_string())?;
    let visits = (sim.counters.same_pair_visits + sim.counters.cross_pair_visits - before) as f64;
    let n = sim.particles.len() as f64;
    let timing = Timing {
        threads,
        steps,
        seconds,
        seconds_per_step: seconds / steps as f64,
        particle_steps_per_s: n * steps as f64 / seconds,
        pair_visits_per_s: visits / seconds,
        rss_growth_bytes,
        cpu_seconds,
        particle_steps_per_cpu_s: cpu_seconds.filter(|&c| c > 0.0).map(|c| n * steps as f64 / c),
        steal_fraction,
    };
    Ok((timing, visits / steps as f64))
}

/// Run `plan` to `after_contact_s` after contact, then time `steps` steps at each thread count.
pub fn bench_plan(plan: Plan, after_contact_s: f64, steps: u64, threads: &[usize]) -> Result<Bench, String> {
    let (start, _) = impact::run_past_contact(plan, after_contact_s, true).map_err(|e| e.to_string())?;
    let mut timings = Vec::new();
    let mut visits = 0.0;
    let rss_before = proc_status_bytes("VmRSS:");
    for &t in threads {
        let (timing, v) = time_steps(&start, steps, t)?;
        visits = v;
        timings.push(timing);
    }
    let particles = start.particles.len();
    let memory = match (proc_status_bytes("VmHWM:"), rss_before, proc_status_bytes("VmRSS:")) {
        (Some(peak), Some(before), Some(after)) => Some(Memory {
            peak_rss_bytes: peak,
            peak_rss_bytes_per_particle: peak as f64 / particles as f64,
            rss_before_timing_bytes: before,
            rss_after_timing_bytes: after,
        }),
        _ => None,
    };
    Ok(Bench {
        particles,
        list_pairs: start.neighbours.same.len() + start.neighbours.cross.len(),
        pair_visits_per_step: visits,
        timings,
        memory,
    })
}

/// One resolution of the scaling ladder.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ScalingRow {
    pub particles_per_diameter: u32,
    pub bench: Bench,
}

/// Least-squares slope of ln y against ln x.
pub fn log_log_slope(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}
