//! FMU states: serialized buffers that are truncated, flipped, foreign or random.

use crate::common::dl::{self, Fmu};
use crate::standard::*;
use crate::support::*;
use proptest::prelude::*;
use smc_fmu::fmi::fmi2::*;
use std::ffi::c_char;
use std::ptr::null_mut;

/// Bytes of a valid serialized state of each model.
pub fn valid_states() -> Vec<(String, Vec<u8>)> {
    dl::ALL
        .iter()
        .map(|id| {
            let f = Fmu::load(id);
            let d = donor(&f);
            let b = d.bytes.clone();
            drop(d);
            (id.to_string(), b)
        })
        .collect()
}

pub fn deserialize_is_refused(f: &Fmu, bytes: &[u8]) -> bool {
    let i = in_phase(f, StepComplete).unwrap();
    let mut out = null_mut();
    let s = unsafe {
        (f.api.fmi2DeSerializeFMUstate)(i.c, bytes.as_ptr() as *const c_char, bytes.len(), &mut out)
    };
    s == fmi2Error && out.is_null() && i.errors().len() == 1
}

pub fn deserialize_refuses_truncated_flipped_foreign_and_random_buffers() {
    let states = valid_states();
    for (id, good) in &states {
        let f = Fmu::load(id);
        // Another model's valid state.
        for (other, bytes) in &states {
            if other != id {
                check(deserialize_is_refused(&f, bytes), || {
                    format!("{id} accepted a state of {other}")
                });
            }
        }
        let len = good.len();
        let config = ProptestConfig {
            cases: 700,
            failure_persistence: None,
            ..ProptestConfig::default()
        };
        // A runner per property (a runner counts its cases across runs), each from the
        // same fixed seed: the cases replay exactly.
        let runner = || {
            use proptest::test_runner::{TestRng, TestRunner};
            let rng = TestRng::deterministic_rng(config.rng_algorithm);
            TestRunner::new_with_rng(config.clone(), rng)
        };
        runner()
            .run(&(0..len), |cut| {
                count_case();
                prop_assert!(
                    deserialize_is_refused(&f, &good[..cut]),
                    "{id}: truncated to {cut}"
                );
                Ok(())
            })
            .unwrap();
        runner()
            .run(&proptest::collection::vec(0..len * 8, 1..4), |bits| {
                let mut b = good.clone();
                for bit in &bits {
                    b[bit / 8] ^= 1 << (bit % 8);
                }
                // Flipping the same bit twice restores it: only real changes count.
                prop_assume!(b != *good);
                count_case();
                prop_assert!(
                    deserialize_is_refused(&f, &b),
                    "{id}: bits {bits:?} flipped"
                );
                Ok(())
            })
            .unwrap();
        runner()
            .run(&proptest::collection::vec(any::<u8>(), 0..2 * len), |b| {
                count_case();
                prop_assert!(deserialize_is_refused(&f, &b), "{id}: random buffer");
                Ok(())
            })
            .unwrap();
        // Random bytes behind a valid header.
        runner()
            .run(&proptest::collection::vec(any::<u8>(), 0..len), |tail| {
                let mut b = good[..good.len().min(40)].to_vec();
                b.extend(tail);
                prop_assume!(b != *good);
                count_case();
                prop_assert!(
                    deserialize_is_refused(&f, &b),
                    "{id}: valid header, random body"
                );
                Ok(())
            })
            .unwrap();
    }
}

/// FMU state handles that were freed, freed with their instance, or made up are refused
/// with fmi2Error and one message, also after their slot is reused; freeing one again is
/// an error, not a double free.
pub fn stale_state_handles_are_refused() {
    for id in dl::ALL.iter().copied() {
        let f = Fmu::load(id);
        let a = &f.api;
        let i = in_phase(&f, StepComplete).unwrap();
        unsafe {
            let refused = |what: &str, s: fmi2Status| {
                let e = i.errors();
                check(s == fmi2Error && e.len() == 1, || {
                    format!("{id} {what}: {s} {e:?}")
                });
                i.clear();
                assert_eq!((a.fmi2Reset)(i.c), fmi2OK);
                assert_eq!((a.fmi2SetupExperiment)(i.c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
                assert_eq!((a.fmi2EnterInitializationMode)(i.c), fmi2OK);
                assert_eq!((a.fmi2ExitInitializationMode)(i.c), fmi2OK);
            };
            let mut s = null_mut();
            assert_eq!((a.fmi2GetFMUstate)(i.c, &mut s), fmi2OK);
            let mut copy = s;
            assert_eq!((a.fmi2FreeFMUstate)(i.c, &mut s), fmi2OK);
            check(s.is_null(), || {
                format!("{id}: FreeFMUstate left the pointer set")
            });
            for round in 0..2 {
                refused(
                    &format!("SetFMUstate on a freed state ({round})"),
                    (a.fmi2SetFMUstate)(i.c, copy),
                );
                refused("FreeFMUstate again", (a.fmi2FreeFMUstate)(i.c, &mut copy));
                let mut n = 0;
                refused(
                    "SerializedFMUstateSize of a freed state",
                    (a.fmi2SerializedFMUstateSize)(i.c, copy, &mut n),
                );
                let mut buf = [0 as c_char; 8];
                refused(
                    "SerializeFMUstate of a freed state",
                    (a.fmi2SerializeFMUstate)(i.c, copy, buf.as_mut_ptr(), 8),
                );
                let good = donor(&f).bytes;
                let mut into = copy;
                refused(
                    "DeSerializeFMUstate into a freed state",
                    (a.fmi2DeSerializeFMUstate)(
                        i.c,
                        good.as_ptr() as *const c_char,
                        good.len(),
                        &mut into,
                    ),
                );
                refused(
                    "GetFMUstate into a freed state",
                    (a.fmi2GetFMUstate)(i.c, &mut into),
                );
                // Round 1: the same checks with the slot taken by a new, live state.
                if round == 0 {
                    assert_eq!((a.fmi2GetFMUstate)(i.c, &mut s), fmi2OK);
                }
            }
            check((a.fmi2SetFMUstate)(i.c, s) == fmi2OK, || {
                format!("{id}: the live state was refused")
            });
            assert_eq!((a.fmi2FreeFMUstate)(i.c, &mut s), fmi2OK);
            // A state of an instance that has been freed was freed with it.
            let mut orphan = null_mut();
            {
                let other = in_phase(&f, StepComplete).unwrap();
                assert_eq!((a.fmi2GetFMUstate)(other.c, &mut orphan), fmi2OK);
                let mut shared = null_mut();
                assert_eq!((a.fmi2GetFMUstate)(other.c, &mut shared), fmi2OK);
                // Another instance's state is refused even while that instance lives (it
                // could free it from another thread meanwhile), with the reason logged.
                let before = i.errors().len();
                let r = (a.fmi2SetFMUstate)(i.c, shared);
                let said = i
                    .errors()
                    .iter()
                    .skip(before)
                    .any(|m| m.contains("another instance"));
                check(r == fmi2Error && said, || {
                    format!(
                        "{id}: a live state of another instance: {r}, {:?}",
                        i.errors()
                    )
                });
                i.clear();
            }
            refused(
                "SetFMUstate with a state of a freed instance",
                (a.fmi2SetFMUstate)(i.c, orphan),
            );
            let mut junk = [0u64; 8];
            for h in [1usize, 0xdead_beef, usize::MAX, junk.as_mut_ptr() as usize] {
                refused(
                    &format!("SetFMUstate with made-up handle {h:#x}"),
                    (a.fmi2SetFMUstate)(i.c, h as fmi2FMUstate),
                );
            }
        }
    }
}
