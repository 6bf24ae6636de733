//! Criterion benchmark of a calibration's state saving: after each of N evaluations (a
//! point of 13 keys, FSL's means), through the journal (`calibration.jsonl`, one line
//! appended an evaluation) against the whole state rewritten as one JSON file, as it was
//! until round 4. The journal's cost grows linearly with N (1,000 against 4,000 is about
//! 4x), the rewrite's with N².

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

use sfsl::experiment::{
    CalibrationSettings, CalibrationState, Evaluation, Journal, Measured, Optimiser, Phase, StateKey, Terms,
};

fn evaluation(index: usize) -> Evaluation {
    let x = |k: usize| ((index * 13 + k) as f64 * 0.618_033_988_749).fract();
    let unit: Vec<f64> = (0..13).map(x).collect();
    Evaluation {
        index,
        phase: Phase::Search,
        asked: unit.clone(),
        values: unit.iter().map(|u| 1e-5 + u * 0.1).collect(),
        unit,
        first_seed: 1,
        runs: 20,
        measured: Some(Measured {
            ldi: 37.123_456,
            failure_rate_1: 87.654_321,
            failure_rate_2: 2.05,
            distance_cm: Some(123.456_789),
            early_failures: 40.25,
            reached: 3.95,
            routes: 4.0,
        }),
        terms: Terms {
            ldi: 0.012,
            failure_rate_1: 0.034,
            failure_rate_2: 0.056,
            distance_cm: 0.078,
            routes: 0.0,
            total: 0.1,
        },
        penalty: 0.0,
        error: None,
    }
}

fn state() -> CalibrationState {
    let settings = CalibrationSettings {
        runs: 20,
        seed: 1,
        budget: 4000,
        optimiser: Optimiser::Cmaes,
        noise_blocks: 5,
        finalists: 5,
        final_factor: 5,
    };
    let key = StateKey { space: "0".repeat(16), config: "0".repeat(16), arenas: vec!["0".repeat(16); 3], settings };
    CalibrationState { schema: 2, key, evaluations: Vec::new() }
}

fn saving(c: &mut Criterion) {
    let mut g = c.benchmark_group("calibration state, saved after every evaluation");
    g.sample_size(10);
    for n in [1000, 4000] {
        g.bench_function(format!("journal, {n} evaluations"), |b| {
            b.iter(|| {
                let dir = tempfile::tempdir().unwrap();
                let mut journal = Journal::new(&dir.path().join("calibration.jsonl"));
                let mut s = state();
                for i in 0..n {
                    s.evaluations.push(evaluation(i));
                    journal.save(&s).unwrap();
                }
                black_box(s.evaluations.len())
            })
        });
    }
    g.bench_function("whole state rewritten, 1000 evaluations (before round 4)", |b| {
        b.iter(|| {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("calibration.json");
            let mut s = state();
            for i in 0..1000 {
                s.evaluations.push(evaluation(i));
                sfsl::files::write_atomic(&path, &serde_json::to_vec(&s).unwrap()).unwrap();
            }
            black_box(s.evaluations.len())
        })
    });
    g.finish();
}

criterion_group!(calibration, saving);
criterion_main!(calibration);
