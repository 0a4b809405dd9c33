//! What the C fronts (`fmi2/`, `fmi3/`) share: their handle tables, the checks that turn a
//! C handle, pointer or string into a safe Rust value, the panic barrier, and the FMU-state
//! functions (the same in both standards but for the C type names). The C signatures stay
//! in the fronts; the bodies here work on `Instance` and return a `Status`.

use super::handles::Registry;
use super::instance::{Instance, Status};
use super::platform;
use super::snapshot::Snapshot;
use crate::models;
use libc::{c_char, c_void};
use std::ffi::CStr;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::OnceLock;

/// What an instance handle stands for.
pub struct Component {
    pub instance: Instance,
}

/// What an FMU-state handle stands for.
pub struct StateBox {
    pub snapshot: Snapshot,
}

/// The live instances and FMU states of one front. Each front has its own, so a handle
/// of one standard's functions is refused by the other's.
pub struct Front {
    pub instances: Registry<Component, { 1 << 14 }>,
    pub states: Registry<StateBox, { 1 << 16 }>,
}

impl Front {
    pub const fn new() -> Front {
        Front {
            instances: Registry::new(),
            states: Registry::new(),
        }
    }
}

impl Default for Front {
    fn default() -> Self {
        Front::new()
    }
}

pub fn handle_of(c: *mut c_void) -> u64 {
    c as usize as u64
}

pub fn as_handle(h: u64) -> *mut c_void {
    h as usize as *mut c_void
}

/// Returns the value of an `Ok`, or returns the `Err` status from the enclosing function.
macro_rules! try_status {
    ($e:expr) => {
        match $e {
            Ok(v) => v,
            Err(s) => return s,
        }
    };
}
pub(crate) use try_status;

/// The modelIdentifier this shared library was packaged as (its file name), if it is one.
/// One library serves every model; inside `<id>.fmu` it must only instantiate `<id>`.
pub fn packaged_identifier() -> Option<&'static str> {
    // Holds a &'static str of the model table, not an allocation: the library may be
    // dlclosed, and a cached String would then be lost memory.
    static ID: OnceLock<Option<&'static str>> = OnceLock::new();
    *ID.get_or_init(|| {
        let stem = platform::library_stem()?;
        models::by_identifier(&stem).map(|e| (e.info)().identifier)
    })
}

/// The model that a GUID (FMI 2.0) or instantiation token (FMI 3.0) names, if this library
/// may instantiate it; Err says why not (`what` names the argument).
pub fn model_for(what: &str, token: &str) -> Result<&'static models::ModelEntry, String> {
    let entry = match (models::by_guid(token), packaged_identifier()) {
        (Some(e), Some(id)) if (e.info)().identifier != id => None,
        (e, _) => e,
    };
    entry.ok_or_else(|| {
        let expected = packaged_identifier()
            .and_then(models::by_identifier)
            .map(|e| format!(", expected {}", (e.info)().guid))
            .unwrap_or_default();
        format!("{what} '{token}' does not match this FMU{expected}")
    })
}

/// Sets debug logging from a C array of category names (SetDebugLogging of either version).
///
/// # Safety
/// Non-NULL `categories` points to `n` pointers, each NULL or a NUL-terminated string.
pub unsafe fn debug_logging(
    inst: &mut Instance,
    func: &str,
    on: bool,
    categories: *const *const c_char,
    n: usize,
) -> Status {
    // SAFETY: the caller's contract.
    let ptrs = try_status!(unsafe { slice(inst, func, "categories", categories, n) });
    let mut names = Vec::with_capacity(ptrs.len());
    for (i, &p) in ptrs.iter().enumerate() {
        // SAFETY: the caller's contract.
        match unsafe { str_arg(p) } {
            Some(s) => names.push(s),
            None => return inst.error(func, &format!("categories[{i}] is NULL or not UTF-8")),
        }
    }
    inst.set_debug_logging(func, on, &names)
}

/// A C string argument, or None for NULL or invalid UTF-8.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string that lives for `'a`.
pub unsafe fn str_arg<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-NULL, and NUL-terminated by the caller's contract.
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `f` on the instance behind handle `c` of `front`, catching any panic (which makes
/// the instance Fatal). A handle that is not live (NULL, freed, of another library or
/// front) has no logger to tell: Error.
///
/// # Safety
/// FMI's contract: no other thread calls the same instance meanwhile.
pub unsafe fn with_instance(
    front: &Front,
    c: *mut c_void,
    func: &str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    // SAFETY: the registry checks the handle; exclusivity is the caller's contract.
    let Some(comp) = (unsafe { front.instances.get(handle_of(c)) }) else {
        return Status::Error;
    };
    match catch_unwind(AssertUnwindSafe(|| f(&mut comp.instance))) {
        Ok(s) => s,
        Err(p) => {
            let what = panic_text(p.as_ref());
            let inst = &mut comp.instance;
            let _ = catch_unwind(AssertUnwindSafe(|| {
                inst.fatal(func, &format!("internal error: {what}"))
            }));
            Status::Fatal
        }
    }
}

/// Stores a new instance; Err with the message to log when the table is full.
pub fn register(front: &Front, instance: Instance) -> Result<*mut c_void, String> {
    match front.instances.insert(Box::new(Component { instance }), 0) {
        Ok(h) => Ok(as_handle(h)),
        Err(_) => Err(format!(
            "{} instances of this FMU are alive, the most it can hold at once",
            front.instances.capacity()
        )),
    }
}

/// Frees instance `c` and every FMU state it made; a handle that is not live is a no-op.
pub fn free_instance(front: &Front, c: *mut c_void) {
    let Some(boxed) = front.instances.remove(handle_of(c)) else {
        return;
    };
    let states = front.states.remove_owned_by(handle_of(c));
    let _ = catch_unwind(AssertUnwindSafe(move || {
        drop(states);
        drop(boxed)
    }));
}

/// A slice from an array argument: NULL is accepted only for n = 0.
///
/// # Safety
/// Non-NULL `p` points to `n` valid values that live for `'a`.
pub unsafe fn slice<'a, T>(
    inst: &mut Instance,
    func: &str,
    what: &str,
    p: *const T,
    n: usize,
) -> Result<&'a [T], Status> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(inst.error(func, &format!("{what} is NULL but n = {n}")))
    } else {
        // SAFETY: the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// `slice` for an array the function writes.
///
/// # Safety
/// Non-NULL `p` points to `n` writable values that live for `'a`.
pub unsafe fn slice_mut<'a, T>(
    inst: &mut Instance,
    func: &str,
    what: &str,
    p: *mut T,
    n: usize,
) -> Result<&'a mut [T], Status> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(inst.error(func, &format!("{what} is NULL but n = {n}")))
    } else {
        // SAFETY: the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// A pointer the function writes through, or the logged error for NULL.
///
/// # Safety
/// Non-NULL `p` is valid for writes for `'a`.
pub unsafe fn out_arg<'a, T>(
    inst: &mut Instance,
    func: &str,
    what: &str,
    p: *mut T,
) -> Result<&'a mut T, Status> {
    // SAFETY: the caller's contract.
    match unsafe { p.as_mut() } {
        Some(r) => Ok(r),
        None => Err(inst.error(func, &format!("{what} is NULL"))),
    }
}

// ---- FMU state ---------------------------------------------------------------------------

/// The FMU state behind handle `s`, if it is a live state that instance `c` made. A state
/// of another instance is refused: that instance may free it (and all its states, when it
/// is freed) from another thread while this call reads it; serialized bytes carry a state
/// from one instance to another. It lives until freed or until its instance is freed.
///
/// # Safety
/// FMI's contract: one call at a time per instance.
#[allow(clippy::mut_from_ref)] // the registry owns the state; exclusivity is FMI's contract
unsafe fn state_arg<'a>(
    front: &'a Front,
    inst: &mut Instance,
    func: &str,
    c: *mut c_void,
    s: *mut c_void,
) -> Result<&'a mut StateBox, Status> {
    // The call sequence first: in a state where the call is not allowed, that is the error.
    inst.allowed_now(func, inst.rules().any)?;
    if s.is_null() {
        return Err(inst.error(func, "FMUstate is NULL"));
    }
    // SAFETY: the handle and its owner are checked by the registry first; only calls on
    // `c`, one at a time, use or free the states it owns.
    match unsafe { front.states.get_owned(handle_of(s), handle_of(c)) } {
        Ok(b) => Ok(b),
        Err(true) => Err(inst.error(
            func,
            "FMUstate belongs to another instance; use a state of this instance, or carry one over by serializing it and deserializing the bytes into this instance",
        )),
        Err(false) => Err(inst.error(
            func,
            "FMUstate is not a live FMU state of this FMU (freed, freed with its instance, or never given out)",
        )),
    }
}

fn new_state(
    front: &Front,
    inst: &mut Instance,
    func: &str,
    c: *mut c_void,
    snapshot: Snapshot,
) -> Result<*mut c_void, Status> {
    match front
        .states
        .insert(Box::new(StateBox { snapshot }), handle_of(c))
    {
        Ok(h) => Ok(as_handle(h)),
        Err(_) => Err(inst.error(
            func,
            &format!(
                "{} FMU states are alive, the most this FMU can hold at once; free some with {}",
                front.states.capacity(),
                inst.rules().free_state_fn
            ),
        )),
    }
}

/// Get*FMUState: a new state in `*slot` if it is NULL, else overwrites that state.
///
/// # Safety
/// `slot` is NULL or valid for reads and writes.
pub unsafe fn get_state(
    front: &Front,
    c: *mut c_void,
    func: &str,
    slot: *mut *mut c_void,
) -> Status {
    // SAFETY (all blocks below): the arguments are checked before use; see the callees.
    unsafe {
        with_instance(front, c, func, |inst| {
            let slot = try_status!(out_arg(inst, func, "the FMUstate pointer", slot));
            if slot.is_null() {
                let s = try_status!(inst.snapshot(func));
                *slot = try_status!(new_state(front, inst, func, c, s));
                Status::Ok
            } else {
                let b = try_status!(state_arg(front, inst, func, c, *slot));
                inst.snapshot_into(func, &mut b.snapshot)
            }
        })
    }
}

/// # Safety
/// See `with_instance`.
pub unsafe fn set_state(front: &Front, c: *mut c_void, func: &str, s: *mut c_void) -> Status {
    // SAFETY: see the callees.
    unsafe {
        with_instance(front, c, func, |inst| {
            let b = try_status!(state_arg(front, inst, func, c, s));
            inst.restore(func, &b.snapshot)
        })
    }
}

/// # Safety
/// `slot` is NULL or valid for reads and writes.
pub unsafe fn free_state(
    front: &Front,
    c: *mut c_void,
    func: &str,
    slot: *mut *mut c_void,
) -> Status {
    // SAFETY: see the callees.
    unsafe {
        with_instance(front, c, func, |inst| {
            try_status!(inst.begin(func, inst.rules().any));
            let slot = try_status!(out_arg(inst, func, "the FMUstate pointer", slot));
            if slot.is_null() {
                return Status::Ok; // nothing to free, as the standard allows
            }
            try_status!(state_arg(front, inst, func, c, *slot));
            drop(front.states.remove(handle_of(*slot)));
            *slot = std::ptr::null_mut();
            Status::Ok
        })
    }
}

/// # Safety
/// `size` is NULL or valid for writes.
pub unsafe fn state_size(
    front: &Front,
    c: *mut c_void,
    func: &str,
    s: *mut c_void,
    size: *mut usize,
) -> Status {
    // SAFETY: see the callees.
    unsafe {
        with_instance(front, c, func, |inst| {
            let b = try_status!(state_arg(front, inst, func, c, s));
            let size = try_status!(out_arg(inst, func, "size", size));
            *size = try_status!(inst.serialize(func, &b.snapshot)).len();
            Status::Ok
        })
    }
}

/// # Safety
/// Non-NULL `out` is valid for `size` bytes of writes.
pub unsafe fn serialize_state(
    front: &Front,
    c: *mut c_void,
    func: &str,
    s: *mut c_void,
    out: *mut u8,
    size: usize,
) -> Status {
    // SAFETY: see the callees.
    unsafe {
        with_instance(front, c, func, |inst| {
            let b = try_status!(state_arg(front, inst, func, c, s));
            let bytes = try_status!(inst.serialize(func, &b.snapshot));
            if size != bytes.len() {
                let query = inst.rules().state_size_fn;
                return inst.error(
                    func,
                    &format!(
                        "size = {size} but the state needs {} bytes ({query})",
                        bytes.len()
                    ),
                );
            }
            let out = try_status!(slice_mut(inst, func, "serializedState", out, size));
            out.copy_from_slice(&bytes);
            Status::Ok
        })
    }
}

/// # Safety
/// Non-NULL `bytes` is valid for `size` bytes; `slot` is NULL or valid for reads and writes.
pub unsafe fn deserialize_state(
    front: &Front,
    c: *mut c_void,
    func: &str,
    bytes: *const u8,
    size: usize,
    slot: *mut *mut c_void,
) -> Status {
    // SAFETY: see the callees.
    unsafe {
        with_instance(front, c, func, |inst| {
            let bytes = try_status!(slice(inst, func, "serializedState", bytes, size));
            let slot = try_status!(out_arg(inst, func, "the FMUstate pointer", slot));
            if !slot.is_null() {
                try_status!(state_arg(front, inst, func, c, *slot));
            }
            let s = try_status!(inst.deserialize(func, bytes));
            if slot.is_null() {
                *slot = try_status!(new_state(front, inst, func, c, s));
            } else {
                try_status!(state_arg(front, inst, func, c, *slot)).snapshot = s;
            }
            Status::Ok
        })
    }
}
