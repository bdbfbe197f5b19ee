//! Times one 1 ms co-simulation step of the `fmu-arm` binary through its C API, on the
//! scenario of `arm26/examples/bench_step.rs` (the fidelity tests' excitation profiles,
//! PD robot torque on the paper's th_d, start at theta = 0.2 rad at rest), so that it can
//! be set beside the raw `Arm26Model::advance` and OpenSim in `scripts/bench-arm26.sh`.
//!
//! The binary is loaded with `fmi2_host` as the orchestrator does, instantiated (logging off, the
//! recording logger still attached: errors always reach it), `theta_start` and the start
//! excitations are set, and it is initialized at t = 0. A timed step is what a master
//! does per communication step: fmi2SetReal of `tau_robot` and the six excitations,
//! fmi2DoStep over 1 ms, fmi2GetReal of `theta`, `theta_dot`, `tau_human` (fixed-size
//! arrays, no allocation in the loop on this side). The PD torque uses the outputs read
//! after the previous step, as bench_step uses the state before its step.
//!
//! `bench_fmu_arm [SECONDS [PATH/libfmu_arm.so]]` (default 10 s; the library defaults to
//! `$CARGO_TARGET_DIR/release/libfmu_arm.so`).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use fmi2_host::Library;
use fmi2_sys::{fmi2False, fmi2Status, fmi2Type};
use testkit::Log;
use tests::binaries::{self, Fmu};

/// Value references of modelDescription/arm.xml.
const VR_TAU_ROBOT: u32 = 0;
/// excitation.TRIlong, TRIlat, TRImed, BIClong, BICshort, BRA (arm26's muscle order,
/// the order of bench_step's excitation array).
const VR_EXCITATION: [u32; 6] = [1, 2, 3, 4, 5, 6];
const VR_THETA: u32 = 10;
const VR_THETA_DOT: u32 = 11;
const VR_TAU_HUMAN: u32 = 12;
const VR_THETA_START: u32 = 22;

/// bench_step's excitation profile.
fn excitation(t: f64) -> [f64; 6] {
    let s = 0.5 - 0.5 * t.cos();
    let flex = 0.02 + 0.12 * s;
    let ext = 0.01 + 0.02 * (1.0 - s);
    [ext, ext, ext, flex, flex, flex]
}

fn ok(s: fmi2Status, what: &str, log: &Log) -> Result<(), String> {
    if s == fmi2Status::OK {
        Ok(())
    } else {
        Err(format!("{what}: {}\n{}", s.name(), log.dump()))
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    let secs: f64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(10.0);
    let path = match args.get(2) {
        Some(p) => PathBuf::from(p),
        None => binaries::library(Fmu::Arm),
    };
    let library = Library::load(&path).map_err(|e| e.to_string())?;
    let lib = library.api();
    let guid = std::ffi::CString::new(fmi2_slave::guid::<arm_model::ArmFmu>()).unwrap();
    let name = c"bench";
    let log = Log::new();
    let cb = log.callbacks("bench");
    // SAFETY: valid NUL-terminated strings; `cb` and `log` outlive the instance (freed
    // below before they are dropped).
    let c = unsafe {
        (lib.instantiate)(
            name.as_ptr(),
            fmi2Type::CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            cb.functions(),
            fmi2False,
            fmi2False,
        )
    };
    if c.is_null() {
        return Err(format!("fmi2Instantiate refused\n{}", log.dump()));
    }
    let result = (|| {
        let e0 = excitation(0.0);
        // SAFETY (all calls in this closure): `c` is a live instance of `lib`; every
        // array passed holds `nvr` elements.
        unsafe {
            ok(
                (lib.set_real)(c, &VR_THETA_START, 1, &0.2),
                "set theta_start",
                &log,
            )?;
            ok(
                (lib.set_real)(c, VR_EXCITATION.as_ptr(), 6, e0.as_ptr()),
                "set start excitations",
                &log,
            )?;
            ok(
                (lib.setup_experiment)(c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
                "fmi2SetupExperiment",
                &log,
            )?;
            ok(
                (lib.enter_initialization_mode)(c),
                "fmi2EnterInitializationMode",
                &log,
            )?;
            ok(
                (lib.exit_initialization_mode)(c),
                "fmi2ExitInitializationMode",
                &log,
            )?;
        }
        let out_vr = [VR_THETA, VR_THETA_DOT, VR_TAU_HUMAN];
        let mut y = [f64::NAN; 3];
        // SAFETY: as above.
        ok(
            unsafe { (lib.get_real)(c, out_vr.as_ptr(), 3, y.as_mut_ptr()) },
            "fmi2GetReal",
            &log,
        )?;
        let in_vr = [
            VR_TAU_ROBOT,
            VR_EXCITATION[0],
            VR_EXCITATION[1],
            VR_EXCITATION[2],
            VR_EXCITATION[3],
            VR_EXCITATION[4],
            VR_EXCITATION[5],
        ];
        let dt = 1e-3;
        let n = (secs / dt).round() as usize;
        let mut times = Vec::with_capacity(n);
        let mut do_step_times = Vec::with_capacity(n);
        for k in 0..n {
            let t = k as f64 * dt;
            let w = t + 1.5 * std::f64::consts::PI;
            let (thd, thd_dot) = (1.57 * w.sin() + 1.5, 1.57 * w.cos());
            let e = excitation(t);
            let u = [
                60.0 * (thd - y[0]) + 6.0 * (thd_dot - y[1]),
                e[0],
                e[1],
                e[2],
                e[3],
                e[4],
                e[5],
            ];
            let t0 = Instant::now();
            // SAFETY: as above.
            let (s1, t1, s2, s3) = unsafe {
                let s1 = (lib.set_real)(c, in_vr.as_ptr(), 7, u.as_ptr());
                let t1 = Instant::now();
                let s2 = (lib.do_step)(c, t, dt, fmi2False);
                let t2 = Instant::now();
                let s3 = (lib.get_real)(c, out_vr.as_ptr(), 3, y.as_mut_ptr());
                (s1, t2 - t1, s2, s3)
            };
            times.push(t0.elapsed().as_secs_f64());
            do_step_times.push(t1.as_secs_f64());
            ok(s1, "fmi2SetReal", &log)?;
            ok(s2, "fmi2DoStep", &log)?;
            ok(s3, "fmi2GetReal", &log)?;
            std::hint::black_box(&y);
        }
        // SAFETY: as above.
        ok(unsafe { (lib.terminate)(c) }, "fmi2Terminate", &log)?;
        let mean = times.iter().sum::<f64>() / n as f64;
        times.sort_by(|a, b| a.partial_cmp(b).unwrap());
        do_step_times.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let med = times[n / 2];
        let p90 = times[n * 9 / 10];
        println!(
            "arm26 fmu: {n} steps of 1 ms (fmi2SetReal x7 + fmi2DoStep + fmi2GetReal x3): \
             median {:.2} us, mean {:.2} us, p90 {:.2} us (fmi2DoStep alone: median {:.2} us)",
            med * 1e6,
            mean * 1e6,
            p90 * 1e6,
            do_step_times[n / 2] * 1e6
        );
        println!(
            "arm26 fmu: final theta {:.6} rad, tau_human {:.6} N.m; messages logged: {}",
            y[0],
            y[2],
            log.records().len()
        );
        println!("FMU_MEDIAN_US={:.4}", med * 1e6);
        Ok(())
    })();
    // SAFETY: live instance, freed once here.
    unsafe { (lib.free_instance)(c) };
    drop(cb);
    result
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bench_fmu_arm: {e}");
            ExitCode::FAILURE
        }
    }
}
