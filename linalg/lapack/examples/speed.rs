//! Rough per-call cost of the routines at the sizes Clarabel's PSD cones use.
use std::time::Instant;
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let a0: Vec<f64> = (0..n * n)
        .map(|k| {
            let (i, j) = (k % n, k / n);
            1.0 / (1.0 + i as f64 + j as f64) + if i == j { 1.0 } else { 0.0 }
        })
        .collect();
    let reps = 20000;
    let (mut w, mut z, mut isuppz, mut work, mut iwork) = (
        vec![0.0; n],
        vec![0.0; n * n],
        vec![0; 2 * n],
        vec![0.0; 26 * n],
        vec![0; 10 * n],
    );
    let (mut m, mut info) = (0, 0);
    let t = Instant::now();
    for _ in 0..reps {
        let mut a = a0.clone();
        lapack::dsyevr(
            b'N',
            b'A',
            b'U',
            n as i32,
            &mut a,
            n as i32,
            0.0,
            0.0,
            0,
            0,
            -1.0,
            &mut m,
            &mut w,
            &mut z,
            n as i32,
            &mut isuppz,
            &mut work,
            26 * n as i32,
            &mut iwork,
            10 * n as i32,
            &mut info,
        );
    }
    println!(
        "dsyevr N {:.2} us",
        t.elapsed().as_secs_f64() / reps as f64 * 1e6
    );
    let (mut s, mut u, mut vt, mut work2, mut iw) = (
        vec![0.0; n],
        vec![0.0; n * n],
        vec![0.0; n * n],
        vec![0.0; 1000],
        vec![0; 8 * n],
    );
    let t = Instant::now();
    for _ in 0..reps {
        let mut a = a0.clone();
        lapack::dgesdd(
            b'S', n as i32, n as i32, &mut a, n as i32, &mut s, &mut u, n as i32, &mut vt,
            n as i32, &mut work2, 1000, &mut iw, &mut info,
        );
    }
    println!(
        "dgesdd S {:.2} us",
        t.elapsed().as_secs_f64() / reps as f64 * 1e6
    );
    let t = Instant::now();
    for _ in 0..reps {
        let mut a = a0.clone();
        lapack::dpotrf(b'L', n as i32, &mut a, n as i32, &mut info);
    }
    println!(
        "dpotrf {:.2} us",
        t.elapsed().as_secs_f64() / reps as f64 * 1e6
    );
}
