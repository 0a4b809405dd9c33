//! Writes the fuzz targets' seed corpus (fuzz/seeds/): a valid serialized state of every
//! model before and after initialization, and API sequences that reach every phase.
//!
//!     cargo run --release --example fuzz_seeds

#[path = "../tests/common/dl.rs"]
mod dl;

use smc_fmu::fmi::fmi2::*;
use std::ffi::CString;
use std::path::Path;

/// A serialized state of a Co-Simulation instance (after three steps if `initialize`) or,
/// with `me`, of a Model Exchange one (after its first event update).
fn state_bytes(guid: &str, initialize: bool, me: bool) -> Vec<u8> {
    let cb = dl::callbacks_with(dl::quiet, std::ptr::null_mut());
    let guid = CString::new(guid).unwrap();
    let kind = if me {
        fmi2ModelExchange
    } else {
        fmi2CoSimulation
    };
    unsafe {
        let c = fmi2Instantiate(
            c"seed".as_ptr(),
            kind,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null());
        if initialize {
            fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
            fmi2EnterInitializationMode(c);
            fmi2ExitInitializationMode(c);
            if me {
                let mut ev = fmi2EventInfo::default();
                assert_eq!(fmi2NewDiscreteStates(c, &mut ev), fmi2OK);
                assert_eq!(fmi2EnterContinuousTimeMode(c), fmi2OK);
            } else {
                for k in 0..3 {
                    assert_eq!(fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 0), fmi2OK);
                }
            }
        }
        let mut s = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), fmi2OK);
        let mut n = 0;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut n), fmi2OK);
        let mut buf = vec![0u8; n];
        assert_eq!(
            fmi2SerializeFMUstate(c, s, buf.as_mut_ptr() as *mut fmi2Byte, n),
            fmi2OK
        );
        fmi2FreeInstance(c);
        buf
    }
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds");
    for (k, entry) in smc_fmu::models::MODELS.iter().enumerate() {
        let info = (entry.info)();
        // 0x40: the target fixes the CRC; 0x80: it initializes first; 0x20: Model
        // Exchange. The ME states go into CS instances too (flag without 0x20), and CS
        // states into ME ones: both must be refused.
        let kinds: &[(bool, bool)] = if info.model_exchange {
            &[(false, false), (true, false), (false, true), (true, true)]
        } else {
            &[(false, false), (true, false)]
        };
        for &(init, me) in kinds {
            let bytes = state_bytes(info.guid, init, me);
            let flag = if init { 0x80 } else { 0 };
            let into = if info.model_exchange {
                [me, !me].to_vec()
            } else {
                vec![false]
            };
            for into_me in into {
                let mut seed = vec![k as u8 | flag | 0x40 | if into_me { 0x20 } else { 0 }];
                seed.extend(&bytes);
                let dir = root.join("state_bytes");
                std::fs::create_dir_all(&dir).unwrap();
                let name = format!(
                    "{}-{}{}{}.bin",
                    info.identifier,
                    init as u8,
                    if me { "-me" } else { "" },
                    if into_me != me { "-crossed" } else { "" }
                );
                std::fs::write(dir.join(name), seed).unwrap();
            }
        }
        // Setup, enter, exit, three steps, a state round trip, free; as op bytes:
        // (instance, not-freed marker, op, arguments...).
        let ops: Vec<u8> = [
            vec![0, 255, 1, 0, 2, 0, 2, 0, 2, 0, 0, 0],
            vec![0, 255, 2],
            vec![0, 255, 3],
            vec![0, 255, 13, 0, 2, 4],
            vec![0, 255, 13, 0, 2, 4],
            vec![0, 255, 14, 0],
            vec![0, 255, 17, 0],
            vec![0, 255, 15, 0],
            vec![0, 255, 0],
        ]
        .concat();
        let mut seed = vec![k as u8];
        seed.extend(ops);
        let dir = root.join("api_sequence");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(format!("{}.bin", info.identifier)), seed).unwrap();
        if info.model_exchange {
            // Model Exchange (first byte's high bit): setup, enter, exit, the event
            // iteration, continuous time, derivatives of six states, SetTime, an event.
            let six: Vec<u8> = (0..6).flat_map(|k| [2u8, 2 + k]).collect();
            let ops: Vec<u8> = [
                vec![0, 255, 1, 0, 2, 0, 2, 0, 2, 0, 0, 0],
                vec![0, 255, 2],
                vec![0, 255, 3],
                vec![0, 255, 22, 0, 2, 0, 7],
                vec![0, 255, 22, 0, 2, 0, 8],
                [vec![0, 255, 22, 6], six.clone(), vec![2, 0, 2]].concat(),
                [vec![0, 255, 22, 6], six, vec![2, 0, 1]].concat(),
                vec![0, 255, 22, 0, 2, 4, 0],
                vec![0, 255, 22, 0, 2, 0, 6],
                vec![0, 255, 22, 0, 2, 0, 7],
            ]
            .concat();
            let mut seed = vec![k as u8 | 0x80];
            seed.extend(ops);
            let name = format!("{}-model-exchange.bin", info.identifier);
            std::fs::write(root.join("api_sequence").join(name), seed).unwrap();
        }
        // The same for FMI 3.0 (api_sequence3): enter (start 0), exit, three steps from
        // the FMU's time, a state round trip, free.
        let ops3: Vec<u8> = [
            vec![0, 255, 2],
            vec![0, 255, 3],
            vec![0, 255, 13, 0, 2, 4],
            vec![0, 255, 13, 0, 2, 4],
            vec![0, 255, 14, 0],
            vec![0, 255, 17, 0],
            vec![0, 255, 15, 0],
            vec![0, 255, 6, 3, 0, 0, 0, 0, 0, 0, 0],
            vec![0, 255, 0],
        ]
        .concat();
        let dir = root.join("api_sequence3");
        std::fs::create_dir_all(&dir).unwrap();
        let mut seed = vec![k as u8];
        seed.extend(ops3);
        std::fs::write(dir.join(format!("{}.bin", info.identifier)), seed).unwrap();
        if info.model_exchange {
            // FMI 3.0 Model Exchange (first byte's high bit): enter, exit, the event
            // update, continuous time, the counts, derivatives of six states, SetTime, an
            // event, its update.
            let six: Vec<u8> = (0..6).flat_map(|k| [2u8, 2 + k]).collect();
            let ops: Vec<u8> = [
                vec![0, 255, 2],
                vec![0, 255, 3],
                vec![0, 255, 22, 0, 2, 0, 7],
                vec![0, 255, 22, 0, 2, 0, 8],
                vec![0, 255, 22, 0, 2, 0, 9],
                vec![0, 255, 22, 0, 2, 0, 10],
                [vec![0, 255, 22, 6], six.clone(), vec![2, 0, 2]].concat(),
                [vec![0, 255, 22, 6], six, vec![2, 0, 1]].concat(),
                vec![0, 255, 22, 0, 2, 4, 0],
                vec![0, 255, 22, 0, 2, 0, 11],
                vec![0, 255, 22, 0, 2, 0, 6],
                vec![0, 255, 22, 0, 2, 0, 7],
                vec![0, 255, 14, 0],
                vec![0, 255, 17, 0],
            ]
            .concat();
            let mut seed = vec![k as u8 | 0x80];
            seed.extend(ops);
            let name = format!("{}-model-exchange.bin", info.identifier);
            std::fs::write(dir.join(name), seed).unwrap();
        }
    }
    println!("wrote {}", root.display());
}
