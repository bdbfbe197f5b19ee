//! What recording one row costs the step loop, side by side in one run: the
//! crash-safe recorder (each finished row appended under a lock to the chunk being
//! filled, so the writer thread can take it after a crash; see `src/record.rs`), from
//! the step loop's side and until the rows are formatted and written, an
//! uncontended `Mutex<Vec<f64>>` of the same row (the lock alone), and a plain
//! `Vec<f64>` extend (no sharing at all). Rows of 8 Reals; the recorder's writer
//! thread formats and writes the CSV meanwhile, as in a run.
//!
//! `cargo bench -p cosim --bench record`; report the medians and the load average.

use std::hint::black_box;
use std::sync::Mutex;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};

const COLUMNS: usize = 8;
/// Rows per measured batch (a few chunks' worth, so hand-overs to the writer count).
const ROWS: u64 = 100_000;

fn row(k: u64) -> [f64; COLUMNS] {
    let t = k as f64 * 1e-3;
    std::array::from_fn(|j| t * (j as f64 + 1.0))
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("record_row");
    g.throughput(Throughput::Elements(ROWS));
    g.sample_size(20);
    let dir = tempfile::tempdir().unwrap();
    let columns: Vec<String> = (0..COLUMNS).map(|j| format!("c{j}")).collect();

    for (name, flush) in [
        ("recorder, the step loop's side (rows handed over)", false),
        ("recorder, rows formatted and on disk (flush)", true),
    ] {
        g.bench_function(name, |b| {
            b.iter_batched(
                || cosim::record::Recorder::create(&dir.path().join("r.csv"), &columns).unwrap(),
                |mut rec| {
                    for k in 0..ROWS {
                        for x in row(k) {
                            rec.real(black_box(x)).unwrap();
                        }
                        rec.end_row().unwrap();
                    }
                    if flush {
                        rec.flush().unwrap();
                    }
                    rec // dropped (the writer thread joined) outside the timing
                },
                BatchSize::PerIteration,
            )
        });
    }

    g.bench_function("Mutex<Vec<f64>> extend (the lock alone)", |b| {
        b.iter_batched(
            || Mutex::new(Vec::<f64>::with_capacity(1 << 16)),
            |m| {
                for k in 0..ROWS {
                    let r = row(k);
                    let mut v = m.lock().unwrap();
                    if v.len() + COLUMNS > v.capacity() {
                        v.clear();
                    }
                    v.extend_from_slice(black_box(&r));
                }
                m
            },
            BatchSize::PerIteration,
        )
    });

    g.bench_function("Vec<f64> extend (no sharing)", |b| {
        b.iter_batched(
            || Vec::<f64>::with_capacity(1 << 16),
            |mut v| {
                for k in 0..ROWS {
                    let r = row(k);
                    if v.len() + COLUMNS > v.capacity() {
                        v.clear();
                    }
                    v.extend_from_slice(black_box(&r));
                }
                v
            },
            BatchSize::PerIteration,
        )
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
