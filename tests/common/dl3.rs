//! Loads a packaged FMI 3.0 FMU as an importer does: unzip `target/fmu/3.0/<id>.fmu`, dlopen
//! `binaries/x86_64-linux/<id>.so`, look every fmi3 function up by name.
#![allow(dead_code, non_snake_case)]

use super::dl::{api, attribute, extract, fmu_dir};
use smc_fmu::fmi::fmi3::*;
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::PathBuf;

type VR = *const fmi3ValueReference;
type B = fmi3Boolean;
type Inst = fmi3Instance;
type S = fmi3Status;
type Log = fmi3LogMessageCallback;

api! {
    /// Every fmi3 function of one loaded FMU.
    Api3 {
    fmi3GetVersion: fn() -> *const c_char;
    fmi3SetDebugLogging: fn(Inst, B, usize, *const fmi3String) -> S;
    fmi3InstantiateModelExchange: fn(fmi3String, fmi3String, fmi3String, B, B, *mut c_void, Log) -> Inst;
    fmi3InstantiateCoSimulation: fn(fmi3String, fmi3String, fmi3String, B, B, B, B, VR, usize, *mut c_void, Log, fmi3IntermediateUpdateCallback) -> Inst;
    fmi3InstantiateScheduledExecution: fn(fmi3String, fmi3String, fmi3String, B, B, *mut c_void, Log, fmi3ClockUpdateCallback, fmi3LockPreemptionCallback, fmi3UnlockPreemptionCallback) -> Inst;
    fmi3FreeInstance: fn(Inst);
    fmi3EnterInitializationMode: fn(Inst, B, f64, f64, B, f64) -> S;
    fmi3ExitInitializationMode: fn(Inst) -> S;
    fmi3EnterEventMode: fn(Inst) -> S;
    fmi3Terminate: fn(Inst) -> S;
    fmi3Reset: fn(Inst) -> S;
    fmi3GetFloat32: fn(Inst, VR, usize, *mut f32, usize) -> S;
    fmi3GetFloat64: fn(Inst, VR, usize, *mut f64, usize) -> S;
    fmi3GetInt8: fn(Inst, VR, usize, *mut i8, usize) -> S;
    fmi3GetUInt8: fn(Inst, VR, usize, *mut u8, usize) -> S;
    fmi3GetInt16: fn(Inst, VR, usize, *mut i16, usize) -> S;
    fmi3GetUInt16: fn(Inst, VR, usize, *mut u16, usize) -> S;
    fmi3GetInt32: fn(Inst, VR, usize, *mut i32, usize) -> S;
    fmi3GetUInt32: fn(Inst, VR, usize, *mut u32, usize) -> S;
    fmi3GetInt64: fn(Inst, VR, usize, *mut i64, usize) -> S;
    fmi3GetUInt64: fn(Inst, VR, usize, *mut u64, usize) -> S;
    fmi3GetBoolean: fn(Inst, VR, usize, *mut B, usize) -> S;
    fmi3GetString: fn(Inst, VR, usize, *mut fmi3String, usize) -> S;
    fmi3GetBinary: fn(Inst, VR, usize, *mut usize, *mut fmi3Binary, usize) -> S;
    fmi3GetClock: fn(Inst, VR, usize, *mut B) -> S;
    fmi3SetFloat32: fn(Inst, VR, usize, *const f32, usize) -> S;
    fmi3SetFloat64: fn(Inst, VR, usize, *const f64, usize) -> S;
    fmi3SetInt8: fn(Inst, VR, usize, *const i8, usize) -> S;
    fmi3SetUInt8: fn(Inst, VR, usize, *const u8, usize) -> S;
    fmi3SetInt16: fn(Inst, VR, usize, *const i16, usize) -> S;
    fmi3SetUInt16: fn(Inst, VR, usize, *const u16, usize) -> S;
    fmi3SetInt32: fn(Inst, VR, usize, *const i32, usize) -> S;
    fmi3SetUInt32: fn(Inst, VR, usize, *const u32, usize) -> S;
    fmi3SetInt64: fn(Inst, VR, usize, *const i64, usize) -> S;
    fmi3SetUInt64: fn(Inst, VR, usize, *const u64, usize) -> S;
    fmi3SetBoolean: fn(Inst, VR, usize, *const B, usize) -> S;
    fmi3SetString: fn(Inst, VR, usize, *const fmi3String, usize) -> S;
    fmi3SetBinary: fn(Inst, VR, usize, *const usize, *const fmi3Binary, usize) -> S;
    fmi3SetClock: fn(Inst, VR, usize, *const B) -> S;
    fmi3GetNumberOfVariableDependencies: fn(Inst, fmi3ValueReference, *mut usize) -> S;
    fmi3GetVariableDependencies: fn(Inst, fmi3ValueReference, *mut usize, *mut fmi3ValueReference, *mut usize, *mut fmi3DependencyKind, usize) -> S;
    fmi3GetFMUState: fn(Inst, *mut fmi3FMUState) -> S;
    fmi3SetFMUState: fn(Inst, fmi3FMUState) -> S;
    fmi3FreeFMUState: fn(Inst, *mut fmi3FMUState) -> S;
    fmi3SerializedFMUStateSize: fn(Inst, fmi3FMUState, *mut usize) -> S;
    fmi3SerializeFMUState: fn(Inst, fmi3FMUState, *mut u8, usize) -> S;
    fmi3DeserializeFMUState: fn(Inst, *const u8, usize, *mut fmi3FMUState) -> S;
    fmi3GetDirectionalDerivative: fn(Inst, VR, usize, VR, usize, *const f64, usize, *mut f64, usize) -> S;
    fmi3GetAdjointDerivative: fn(Inst, VR, usize, VR, usize, *const f64, usize, *mut f64, usize) -> S;
    fmi3EnterConfigurationMode: fn(Inst) -> S;
    fmi3ExitConfigurationMode: fn(Inst) -> S;
    fmi3GetIntervalDecimal: fn(Inst, VR, usize, *mut f64, *mut fmi3IntervalQualifier) -> S;
    fmi3GetIntervalFraction: fn(Inst, VR, usize, *mut u64, *mut u64, *mut fmi3IntervalQualifier) -> S;
    fmi3GetShiftDecimal: fn(Inst, VR, usize, *mut f64) -> S;
    fmi3GetShiftFraction: fn(Inst, VR, usize, *mut u64, *mut u64) -> S;
    fmi3SetIntervalDecimal: fn(Inst, VR, usize, *const f64) -> S;
    fmi3SetIntervalFraction: fn(Inst, VR, usize, *const u64, *const u64) -> S;
    fmi3SetShiftDecimal: fn(Inst, VR, usize, *const f64) -> S;
    fmi3SetShiftFraction: fn(Inst, VR, usize, *const u64, *const u64) -> S;
    fmi3EvaluateDiscreteStates: fn(Inst) -> S;
    fmi3UpdateDiscreteStates: fn(Inst, *mut B, *mut B, *mut B, *mut B, *mut B, *mut f64) -> S;
    fmi3EnterContinuousTimeMode: fn(Inst) -> S;
    fmi3CompletedIntegratorStep: fn(Inst, B, *mut B, *mut B) -> S;
    fmi3SetTime: fn(Inst, f64) -> S;
    fmi3SetContinuousStates: fn(Inst, *const f64, usize) -> S;
    fmi3GetContinuousStateDerivatives: fn(Inst, *mut f64, usize) -> S;
    fmi3GetEventIndicators: fn(Inst, *mut f64, usize) -> S;
    fmi3GetContinuousStates: fn(Inst, *mut f64, usize) -> S;
    fmi3GetNominalsOfContinuousStates: fn(Inst, *mut f64, usize) -> S;
    fmi3GetNumberOfEventIndicators: fn(Inst, *mut usize) -> S;
    fmi3GetNumberOfContinuousStates: fn(Inst, *mut usize) -> S;
    fmi3EnterStepMode: fn(Inst) -> S;
    fmi3GetOutputDerivatives: fn(Inst, VR, usize, *const i32, *mut f64, usize) -> S;
    fmi3DoStep: fn(Inst, f64, f64, B, *mut B, *mut B, *mut B, *mut f64) -> S;
    fmi3ActivateModelPartition: fn(Inst, fmi3ValueReference, f64) -> S;
    }
}

/// A packaged FMI 3.0 FMU, unzipped and loaded.
pub struct Fmu3 {
    pub id: String,
    pub token: CString,
    pub api: Api3,
    pub dir: PathBuf,
}

/// One logged message: (status, category, text).
pub type Messages = std::cell::RefCell<Vec<(fmi3Status, String, String)>>;

/// The logger `Fmu3::instantiate` passes: it appends to the `Messages` behind `env`.
pub unsafe extern "C" fn record(
    env: *mut c_void,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    let log = &*(env as *const Messages);
    let text = |p| CStr::from_ptr(p).to_string_lossy().into_owned();
    log.borrow_mut()
        .push((status, text(category), text(message)));
}

impl Fmu3 {
    pub fn load(id: &str) -> Fmu3 {
        static LOADS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = LOADS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("smc-fmu3-{id}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let xml = extract(&fmu_dir().join(format!("3.0/{id}.fmu")), &dir);
        let so = dir.join(format!("binaries/x86_64-linux/{id}.so"));
        let path = CString::new(so.to_str().unwrap()).unwrap();
        let handle = unsafe { libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        assert!(!handle.is_null(), "dlopen {}", so.display());
        let token = CString::new(attribute(&xml, "instantiationToken")).unwrap();
        Fmu3 {
            id: id.into(),
            token,
            api: unsafe { Api3::resolve(handle) },
            dir,
        }
    }

    /// fmi3InstantiateModelExchange with this FMU's token, logging into `log` (NULL if refused).
    pub unsafe fn instantiate_me(&self, log: &Messages) -> fmi3Instance {
        (self.api.fmi3InstantiateModelExchange)(
            c"instance".as_ptr(),
            self.token.as_ptr(),
            std::ptr::null(),
            0,
            1, // loggingOn: FMI 3.0 logs nothing, not even errors, without it
            log as *const Messages as *mut c_void,
            Some(record),
        )
    }

    /// fmi3InstantiateCoSimulation with this FMU's token, logging into `log` (NULL if refused).
    pub unsafe fn instantiate(&self, log: &Messages) -> fmi3Instance {
        (self.api.fmi3InstantiateCoSimulation)(
            c"instance".as_ptr(),
            self.token.as_ptr(),
            std::ptr::null(),
            0,
            1, // loggingOn
            0,
            0,
            std::ptr::null(),
            0,
            log as *const Messages as *mut c_void,
            Some(record),
            None,
        )
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        unsafe { libc::dlclose(self.api.handle) };
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}
