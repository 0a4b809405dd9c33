//! Loads a packaged .fmu as an importer does: unzip it, dlopen
//! `binaries/linux64/<modelIdentifier>.so`, look every fmi2 function up by name.
#![allow(dead_code, non_snake_case)]

use smc_fmu::fmi::fmi2::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2CoSimulation, fmi2Component, fmi2EventInfo,
    fmi2FMUstate, fmi2Integer, fmi2Real, fmi2Status, fmi2StatusKind, fmi2String, fmi2Type,
    fmi2ValueReference,
};
use std::ffi::{c_void, CString};
use std::io::Read;
use std::path::{Path, PathBuf};

type VR = *const fmi2ValueReference;

/// A struct of every function named in it, resolved by name from a dlopened library.
macro_rules! api {
    ($(#[$doc:meta])* $api:ident { $($name:ident: fn($($arg:ty),*) $(-> $ret:ty)?;)* }) => {
        $(#[$doc])*
        pub struct $api {
            $(pub $name: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
            pub handle: *mut c_void,
        }
        impl $api {
            pub unsafe fn resolve(handle: *mut c_void) -> $api {
                Self::resolve_with(handle, true)
            }
            /// `strict` false: a function the library lacks (an earlier build's, for a
            /// comparison) becomes one that aborts the process, saying which, if called.
            pub unsafe fn resolve_with(handle: *mut c_void, strict: bool) -> $api {
                extern "C" fn missing() {
                    eprintln!("called an FMI function the loaded library does not export");
                    std::process::abort();
                }
                $api {
                    $($name: {
                        let sym = CString::new(stringify!($name)).unwrap();
                        let mut p = libc::dlsym(handle, sym.as_ptr());
                        assert!(!strict || !p.is_null(), "{} is not exported", stringify!($name));
                        if p.is_null() {
                            p = missing as *mut c_void;
                        }
                        std::mem::transmute::<*mut c_void, unsafe extern "C" fn($($arg),*) $(-> $ret)?>(p)
                    },)*
                    handle,
                }
            }
        }
    };
}

api! {
    /// Every fmi2 function of one loaded FMU.
    Api {
    fmi2GetTypesPlatform: fn() -> *const libc::c_char;
    fmi2GetVersion: fn() -> *const libc::c_char;
    fmi2SetDebugLogging: fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
    fmi2Instantiate: fn(fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean) -> fmi2Component;
    fmi2FreeInstance: fn(fmi2Component);
    fmi2SetupExperiment: fn(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status;
    fmi2EnterInitializationMode: fn(fmi2Component) -> fmi2Status;
    fmi2ExitInitializationMode: fn(fmi2Component) -> fmi2Status;
    fmi2Terminate: fn(fmi2Component) -> fmi2Status;
    fmi2Reset: fn(fmi2Component) -> fmi2Status;
    fmi2GetReal: fn(fmi2Component, VR, usize, *mut fmi2Real) -> fmi2Status;
    fmi2GetInteger: fn(fmi2Component, VR, usize, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBoolean: fn(fmi2Component, VR, usize, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetString: fn(fmi2Component, VR, usize, *mut fmi2String) -> fmi2Status;
    fmi2SetReal: fn(fmi2Component, VR, usize, *const fmi2Real) -> fmi2Status;
    fmi2SetInteger: fn(fmi2Component, VR, usize, *const fmi2Integer) -> fmi2Status;
    fmi2SetBoolean: fn(fmi2Component, VR, usize, *const fmi2Boolean) -> fmi2Status;
    fmi2SetString: fn(fmi2Component, VR, usize, *const fmi2String) -> fmi2Status;
    fmi2GetFMUstate: fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SetFMUstate: fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
    fmi2FreeFMUstate: fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SerializedFMUstateSize: fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
    fmi2SerializeFMUstate: fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
    fmi2DeSerializeFMUstate: fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
    fmi2GetDirectionalDerivative: fn(fmi2Component, VR, usize, VR, usize, *const fmi2Real, *mut fmi2Real) -> fmi2Status;
    fmi2SetRealInputDerivatives: fn(fmi2Component, VR, usize, *const fmi2Integer, *const fmi2Real) -> fmi2Status;
    fmi2GetRealOutputDerivatives: fn(fmi2Component, VR, usize, *const fmi2Integer, *mut fmi2Real) -> fmi2Status;
    fmi2DoStep: fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
    fmi2CancelStep: fn(fmi2Component) -> fmi2Status;
    fmi2GetStatus: fn(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
    fmi2GetRealStatus: fn(fmi2Component, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
    fmi2GetIntegerStatus: fn(fmi2Component, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBooleanStatus: fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetStringStatus: fn(fmi2Component, fmi2StatusKind, *mut fmi2String) -> fmi2Status;
    fmi2EnterEventMode: fn(fmi2Component) -> fmi2Status;
    fmi2NewDiscreteStates: fn(fmi2Component, *mut fmi2EventInfo) -> fmi2Status;
    fmi2EnterContinuousTimeMode: fn(fmi2Component) -> fmi2Status;
    fmi2CompletedIntegratorStep: fn(fmi2Component, fmi2Boolean, *mut fmi2Boolean, *mut fmi2Boolean) -> fmi2Status;
    fmi2SetTime: fn(fmi2Component, fmi2Real) -> fmi2Status;
    fmi2SetContinuousStates: fn(fmi2Component, *const fmi2Real, usize) -> fmi2Status;
    fmi2GetDerivatives: fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status;
    fmi2GetEventIndicators: fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status;
    fmi2GetContinuousStates: fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status;
    fmi2GetNominalsOfContinuousStates: fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status;
    }
}
#[allow(unused_imports)] // used by dl3.rs, not by the examples that include this file
pub(crate) use api;

/// A packaged FMU, unzipped and loaded.
pub struct Fmu {
    pub id: String,
    pub guid: String,
    pub api: Api,
    guid_c: CString,
    pub dir: PathBuf,
}

/// Where the packaged FMUs are: target/fmu, or $SMC_FMU_DIR (to run the suites against
/// FMUs built elsewhere, e.g. an older version).
pub fn fmu_dir() -> PathBuf {
    std::env::var_os("SMC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/fmu"))
}

pub fn extract(fmu: &Path, dir: &Path) -> String {
    let file = std::fs::File::open(fmu).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; run `cargo run --release --bin package` first",
            fmu.display()
        )
    });
    let mut zip = zip::ZipArchive::new(file).unwrap();
    zip.extract(dir).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    xml
}

/// The value of attribute `name` in the first element that has it (enough for a GUID).
pub fn attribute(xml: &str, name: &str) -> String {
    let key = format!("{name}=\"");
    let start = xml.find(&key).unwrap() + key.len();
    xml[start..start + xml[start..].find('"').unwrap()].to_string()
}

impl Fmu {
    pub fn load(id: &str) -> Fmu {
        Fmu::load_with(id, libc::RTLD_NOW | libc::RTLD_LOCAL)
    }

    /// `load` with the given dlopen flags (some importers use RTLD_GLOBAL).
    pub fn load_with(id: &str, flags: libc::c_int) -> Fmu {
        Fmu::load_from(id, flags, None)
    }

    /// `load`, with the FMU's linux64 library replaced by `library` (another build).
    pub fn load_replaced(id: &str, library: &Path) -> Fmu {
        Fmu::load_from(id, libc::RTLD_NOW | libc::RTLD_LOCAL, Some(library))
    }

    /// This FMU instantiated with another GUID: an earlier build's library (`load_replaced`)
    /// knows its own release's GUIDs.
    pub fn with_guid(mut self, guid: &str) -> Fmu {
        self.guid = guid.into();
        self.guid_c = CString::new(guid).unwrap();
        self
    }

    fn load_from(id: &str, flags: libc::c_int, library: Option<&Path>) -> Fmu {
        static LOADS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = LOADS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("smc-fmu-{id}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let xml = extract(&fmu_dir().join(format!("{id}.fmu")), &dir);
        let so = dir.join(format!("binaries/linux64/{id}.so"));
        if let Some(lib) = library {
            std::fs::copy(lib, &so).unwrap();
        }
        let path = CString::new(so.to_str().unwrap()).unwrap();
        let handle = unsafe { libc::dlopen(path.as_ptr(), flags) };
        assert!(!handle.is_null(), "dlopen {}", so.display());
        let guid = attribute(&xml, "guid");
        let guid_c = CString::new(guid.as_str()).unwrap();
        Fmu {
            id: id.into(),
            guid,
            // A replaced library may be an earlier build with fewer functions.
            api: unsafe { Api::resolve_with(handle, library.is_none()) },
            guid_c,
            dir,
        }
    }

    /// fmi2Instantiate for Co-Simulation with this FMU's GUID (NULL if refused).
    pub unsafe fn instantiate(&self, callbacks: *const fmi2CallbackFunctions) -> fmi2Component {
        self.instantiate_as(callbacks, fmi2CoSimulation)
    }

    /// fmi2Instantiate for `fmu_type` (Co-Simulation or Model Exchange).
    pub unsafe fn instantiate_as(
        &self,
        callbacks: *const fmi2CallbackFunctions,
        fmu_type: fmi2Type,
    ) -> fmi2Component {
        (self.api.fmi2Instantiate)(
            c"instance".as_ptr(),
            fmu_type,
            self.guid_c.as_ptr(),
            std::ptr::null(),
            callbacks,
            0,
            0,
        )
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { libc::dlclose(self.api.handle) };
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// A logger without the variadic tail. The FMUs pass every message preformatted and
/// no variadic arguments, so on the C ABI such a function is called exactly as declared.
pub type FixedLogger =
    unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String);

/// A logger that drops every message (benchmarks, tools).
pub unsafe extern "C" fn quiet(
    _: *mut c_void,
    _: fmi2String,
    _: fmi2Status,
    _: fmi2String,
    _: fmi2String,
) {
}

/// Callbacks with `logger` and `env`, and no memory functions (the FMUs declare
/// canNotUseMemoryManagementFunctions).
pub fn callbacks_with(logger: FixedLogger, env: *mut c_void) -> fmi2CallbackFunctions {
    type Variadic =
        unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    fmi2CallbackFunctions {
        // SAFETY: see FixedLogger.
        logger: Some(unsafe { std::mem::transmute::<FixedLogger, Variadic>(logger) }),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: env,
    }
}

/// Whether model `id` is a controller: it reads the rotor's q and gives a torque.
pub fn is_controller(id: &str) -> bool {
    use smc_fmu::model::Causality;
    let info = (smc_fmu::models::by_identifier(id).unwrap().info)();
    let has = |name: &str, c: Causality| {
        info.variables
            .iter()
            .any(|v| v.name == name && v.causality == c)
    };
    has("q[1]", Causality::Input) && has("tau[1]", Causality::Output)
}

/// Every model the library provides, in packaging order (the plant first).
pub static ALL: std::sync::LazyLock<Vec<&'static str>> = std::sync::LazyLock::new(|| {
    smc_fmu::models::MODELS
        .iter()
        .map(|e| (e.info)().identifier)
        .collect()
});
