//! Calls on freed and never-issued components, through both FMU binaries: a second
//! fmi2FreeInstance and any call after the first are refused with fmi2Error and a
//! message, never a crash (before component handles, the second free was a glibc double
//! free that aborted this test process).

use fmi2_sys::*;
use tests::slave::Slave;
use tests::target::Target;

const E: fmi2Status = fmi2Status::Error;

fn freed_message(s: &Slave, function: &str) -> bool {
    s.log.has(
        E,
        &format!("{function}: this component was freed by fmi2FreeInstance"),
    )
}

#[test]
fn double_free_and_calls_after_free_are_refused_with_a_message() {
    for t in Target::all() {
        let s = Slave::new(t.lib(), "freed", &t.guid).expect("instantiate");
        s.initialize();
        let (_, state) = s.get_state();
        let (_, bytes) = s.serialize(state);
        // SAFETY: a live instance, freed once.
        unsafe { (t.lib().free_instance)(s.c) };
        s.log.clear();
        // SAFETY: what is tested: the freed component is a checked handle, the FMU must
        // not touch the freed instance.
        unsafe { (t.lib().free_instance)(s.c) };
        assert!(
            freed_message(&s, "fmi2FreeInstance"),
            "{}: {}",
            t.fmu.name(),
            s.log.dump()
        );
        let vr = [t.outputs[0]];
        assert_eq!(s.do_step(0.0, 1e-3), E);
        assert!(freed_message(&s, "fmi2DoStep"), "{}", s.log.dump());
        assert_eq!(s.get_real(&vr).0, E);
        assert!(freed_message(&s, "fmi2GetReal"), "{}", s.log.dump());
        assert_eq!(s.set_real(&[t.inputs[0]], &[0.0]), E);
        assert_eq!(s.reset(), E);
        assert!(freed_message(&s, "fmi2Reset"), "{}", s.log.dump());
        assert_eq!(s.terminate(), E);
        assert_eq!(s.get_state().0, E);
        assert_eq!(s.set_state(state), E);
        assert_eq!(s.deserialize(&bytes).0, E);
        assert!(
            freed_message(&s, "fmi2DeSerializeFMUstate"),
            "{}",
            s.log.dump()
        );
        assert_eq!(s.set_debug_logging(true, &[]), E);
        // Dropping `s` frees a third time: refused again, no crash.
    }
}

#[test]
fn stale_components_stay_refused_after_many_new_instances() {
    for t in Target::all() {
        let first = Slave::new(t.lib(), "first", &t.guid).expect("instantiate");
        let stale = first.c;
        // SAFETY: a live instance, freed once (Drop frees again: refused).
        unsafe { (t.lib().free_instance)(stale) };
        // Enough instantiations to reuse the freed slot (past the quarantine).
        for k in 0..200 {
            let s = Slave::new(t.lib(), &format!("n{k}"), &t.guid).expect("instantiate");
            assert_ne!(s.c, stale, "a new instance never gets the old handle");
            s.initialize();
        }
        let live = Slave::new(t.lib(), "live", &t.guid).expect("instantiate");
        live.initialize();
        // SAFETY: a stale handle; refused by the registry, not dereferenced.
        let st = unsafe { (t.lib().do_step)(stale, 0.0, 1e-3, fmi2False) };
        assert_eq!(st, E, "{}", t.fmu.name());
        // The live instance was not touched by the stale call.
        assert_eq!(
            live.do_step(0.0, 1e-3),
            fmi2Status::OK,
            "{}",
            live.log.dump()
        );
    }
}

#[test]
fn invented_and_foreign_components_are_refused() {
    let targets = Target::all();
    for t in &targets {
        let other = targets.iter().find(|o| o.fmu != t.fmu).unwrap();
        let o = Slave::new(other.lib(), "other", &other.guid).expect("instantiate");
        o.initialize();
        let mine = Slave::new(t.lib(), "mine", &t.guid).expect("instantiate");
        mine.initialize();
        let invented = [
            1usize as fmi2Component,
            0xdead_beef_usize as fmi2Component,
            usize::MAX as fmi2Component,
            (mine.c as usize ^ 1) as fmi2Component,
            (mine.c as usize).wrapping_add(1 << 32) as fmi2Component,
            o.c,
        ];
        for c in invented {
            // SAFETY: what is tested: none of these is a live component of `t`; they
            // are decoded and refused, never dereferenced.
            unsafe {
                assert_eq!((t.lib().do_step)(c, 0.0, 1e-3, fmi2False), E, "{c:?}");
                assert_eq!((t.lib().reset)(c), E, "{c:?}");
                (t.lib().free_instance)(c);
            }
        }
        // Both real instances still work.
        assert_eq!(
            mine.do_step(0.0, 1e-3),
            fmi2Status::OK,
            "{}",
            mine.log.dump()
        );
        assert_eq!(o.do_step(0.0, 1e-3), fmi2Status::OK, "{}", o.log.dump());
    }
}
