//! Criterion benchmark of one time step of each study scene at its own resolution, taken 20 ns
//! after first contact (free flight coasted exactly) so that the contact passes are live. The
//! throughput is particles per step (criterion reports particle-steps/s); the pair visits
//! per step are printed alongside. The Taylor-bar scene is left out: it is the peer comparison's
//! (benches/peers_taylor_bar.sh), not a study of this toolkit.

use coldspray::scene::{self, materials};
use coldspray::study::impact;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::path::Path;

const STUDIES: &[&str] = &[
    "cu-steel-700",
    "al-steel-window",
    "al-steel-window-strong-adhesion",
    "al-steel-window-calibrated",
    "calibrate-cu-jc",
    "calibrate-al-steel",
];

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    group.sample_size(10);
    for name in STUDIES {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("studies/{name}.toml"));
        let (_, plan) = scene::load_plan(&path, &[], &materials::default_data_dir()).expect("the study resolves");
        let (mut sim, _) = impact::run_past_contact(plan, 20e-9, true).expect("the study runs into contact");
        let before = sim.counters.same_pair_visits + sim.counters.cross_pair_visits;
        sim.step().expect("step");
        let visits = sim.counters.same_pair_visits + sim.counters.cross_pair_visits - before;
        eprintln!("{name}: {} particles, {visits} pair visits per step", sim.particles.len());
        group.throughput(Throughput::Elements(sim.particles.len() as u64));
        group.bench_function(*name, |b| b.iter(|| sim.step().expect("step")));
    }
    group.finish();
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
