//! Arbitrary bytes as a serialized FMU state of every model, into a Co-Simulation instance
//! or (bit 0x20, the plant) a Model Exchange one: fmi2DeSerializeFMUstate, then (if
//! accepted) fmi2SetFMUstate, a step (CS) or the derivatives, indicators and an event
//! update (ME), and a read of every output. Never a crash, a hang, a leak or a non-finite
//! output with fmi2OK; a state that reads back also serializes and reads back again; and
//! a state of the other interface type is never accepted.
#![no_main]

#[path = "harness.rs"]
mod harness;

use harness::*;
use libfuzzer_sys::fuzz_target;
use smc_fmu::fmi::fmi2::*;

fuzz_target!(|data: &[u8]| {
    let Some((&k, bytes)) = data.split_first() else {
        return;
    };
    let info = model(k);
    // With bit 0x40, the target writes a valid CRC-32 over the mutated bytes, so that the
    // fuzzer gets past the checksum to the structure and the value rules behind it.
    let mut fixed = bytes.to_vec();
    if k & 0x40 != 0 && fixed.len() >= 4 {
        let n = fixed.len() - 4;
        let crc = crc32fast::hash(&fixed[..n]);
        fixed[n..].copy_from_slice(&crc.to_le_bytes());
    }
    let bytes = &fixed[..];
    let me = k & 0x20 != 0 && info.model_exchange;
    let c = instantiate_as(info, if me { fmi2ModelExchange } else { fmi2CoSimulation });
    unsafe {
        if k & 0x80 != 0 {
            status(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0));
            status(fmi2EnterInitializationMode(c));
            status(fmi2ExitInitializationMode(c));
        }
        let mut s = std::ptr::null_mut();
        let r = status(fmi2DeSerializeFMUstate(
            c,
            bytes.as_ptr() as *const fmi2Byte,
            bytes.len(),
            &mut s,
        ));
        if r == fmi2OK {
            assert!(!s.is_null());
            // The interface byte follows the phase (see src/fmi/snapshot.rs).
            let at = 8 + 2 + 2 + info.identifier.len() + 2 + info.guid.len() + 1;
            assert_eq!(bytes.get(at), Some(&(me as u8)), "a state of the other interface type was accepted");
            state_round_trip(c, s);
            if status(fmi2SetFMUstate(c, s)) == fmi2OK {
                outputs_finite(c, info);
                if me {
                    let (mut x, mut z) = ([0.0; 6], [0.0; 1]);
                    status(fmi2GetDerivatives(c, x.as_mut_ptr(), 6));
                    status(fmi2GetEventIndicators(c, z.as_mut_ptr(), 1));
                    let mut ev = fmi2EventInfo::default();
                    status(fmi2NewDiscreteStates(c, &mut ev));
                } else {
                    let mut t = 0.0;
                    if status(fmi2GetRealStatus(c, 2, &mut t)) != fmi2OK {
                        t = 0.0;
                    }
                    status(fmi2DoStep(c, t, 1e-3, 0));
                }
                outputs_finite(c, info);
            }
        } else {
            assert!(s.is_null(), "a refused state left a handle");
        }
        fmi2FreeInstance(c); // frees the state with it
    }
});
