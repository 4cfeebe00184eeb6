//! Engine benchmarks (criterion): the baseline string of the paper's Table 3 through the
//! full profile and the wave solve alone, length scaling of the self-consistent wave
//! solve on uniform 5" drill pipe, the natural-frequency count, and a frequency sweep;
//! the time-domain solver (true Coulomb friction, default options, from rest to the
//! detected steady state) on the baseline at μ = 0.2 and 0.5, and its scaling with the
//! string length (1, 2, 4 km: the top drill pipe shortened) and the pulse frequency
//! (10, 19, 30 Hz, ΔP unchanged).
//!
//! Small samples and short measurement times keep the whole run to a few minutes:
//! `cargo bench --bench engine` (the time domain alone: `-- time_domain`).

use std::hint::black_box;
use std::time::Duration;

use aosd::engine::case::{Case, CaseSpec, Excitation, samples};
use aosd::engine::modes::ModeCounter;
use aosd::engine::sweep::{self, PressureLaw, SweepSpec};
use aosd::engine::time_domain::{self, TimeOptions};
use aosd::engine::{response, wave};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

/// The service's allocator (see `src/main.rs`), so the figures are the server's.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The paper's Table 3 baseline string (SI), AOT-3, μ = 0.2, default model settings
/// (wave model, displacement excitation, self-consistent damping, graded 6 m mesh).
fn baseline() -> Case {
    baseline_spec().validate().expect("the baseline is valid")
}

/// The baseline as given.
fn baseline_spec() -> CaseSpec {
    samples::baseline()
}

/// A uniform 5" × 4.28" drill-pipe string of `length` m with the AOT (a 1 m pipe body)
/// 30 m above the bit, μ = 0.2, self-consistent damping.
fn uniform(length: f64) -> Case {
    samples::uniform_above(length, 0.2, 30.0)
        .validate()
        .expect("the uniform string is valid")
}

fn bench_baseline(c: &mut Criterion) {
    let case = baseline();
    let opts = case.wave_options();
    let mut g = c.benchmark_group("baseline");
    g.bench_function("response_solve", |b| {
        b.iter(|| response::solve(black_box(&case)).expect("solves"))
    });
    g.bench_function("wave_solve", |b| {
        b.iter(|| wave::solve(black_box(&case), black_box(&opts), None).expect("solves"))
    });
    let counter = ModeCounter::new(&case, Excitation::Displacement);
    g.bench_function("modes_below_50hz", |b| {
        b.iter(|| black_box(&counter).frequencies_below(black_box(50.0)))
    });
    let spec = SweepSpec {
        from: 10.0,
        to: 20.0,
        step: 0.5,
        law: PressureLaw::Quadratic {
            reference_frequency: 19.0,
            reference_pressure_drop: 5.86e6,
        },
        observe: vec![case.aot.position + 152.4],
    };
    assert_eq!(spec.frequencies().len(), 21);
    g.bench_function("sweep_21_points_10_20hz", |b| {
        b.iter(|| sweep::sweep(black_box(&case), black_box(&spec)).expect("sweeps"))
    });
    g.finish();
}

fn bench_length_scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("length_scaling_wave_solve");
    for km in [1u32, 2, 4, 8, 16] {
        let case = uniform(f64::from(km) * 1000.0);
        let opts = case.wave_options();
        g.bench_with_input(
            BenchmarkId::from_parameter(format!("{km}km")),
            &case,
            |b, case| {
                b.iter(|| wave::solve(black_box(case), black_box(&opts), None).expect("solves"))
            },
        );
    }
    g.finish();
}

/// One time-domain solve at the defaults, checked to reach the steady state.
fn time_solve(case: &Case) -> time_domain::TimeSolution {
    let td = time_domain::solve(case, &TimeOptions::default()).expect("solves");
    assert!(td.converged, "not converged after {} periods", td.periods);
    td
}

fn bench_time_domain(c: &mut Criterion) {
    let mut g = c.benchmark_group("time_domain_baseline_19hz");
    for mu in [0.2, 0.5] {
        let mut spec = baseline_spec();
        spec.well.friction_factor = mu;
        let case = spec.validate().expect("valid");
        g.bench_with_input(
            BenchmarkId::from_parameter(format!("mu_{mu}")),
            &case,
            |b, case| b.iter(|| time_solve(black_box(case))),
        );
    }
    g.finish();
    let mut g = c.benchmark_group("time_domain_length_19hz");
    // The baseline's 766.96 m below the top drill pipe (3260.14 m, 4027.1 m in all):
    // the top pipe set so the string is exactly 1, 2, 4 km.
    for km in [1u32, 2, 4] {
        let mut spec = baseline_spec();
        spec.string[9].length = f64::from(km) * 1000.0 - 766.96;
        let case = spec.validate().expect("valid");
        g.bench_with_input(
            BenchmarkId::from_parameter(format!("{km}km")),
            &case,
            |b, case| b.iter(|| time_solve(black_box(case))),
        );
    }
    g.finish();
    let mut g = c.benchmark_group("time_domain_frequency_4km");
    for f in [10.0, 19.0, 30.0] {
        let mut spec = baseline_spec();
        spec.aot.frequency = f;
        let case = spec.validate().expect("valid");
        g.bench_with_input(
            BenchmarkId::from_parameter(format!("{f}hz")),
            &case,
            |b, case| b.iter(|| time_solve(black_box(case))),
        );
    }
    g.finish();
}

criterion_group! {
    name = time_domain_benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_secs(4));
    targets = bench_time_domain
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = bench_baseline, bench_length_scaling
}
criterion_main!(benches, time_domain_benches);
