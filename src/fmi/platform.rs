//! Platform code: where this shared library was loaded from (dladdr on unix,
//! GetModuleHandleExW + GetModuleFileNameW on Windows).

use std::path::PathBuf;

/// A private, never-exported item of this library. Its address is taken PC-relative, not
/// through the GOT, so it cannot be interposed by another library loaded with RTLD_GLOBAL
/// (the address of an exported function can: it then names the other library).
static ANCHOR: u8 = 0;

/// The file this library was loaded from, if the loader knows it.
#[cfg(unix)]
pub fn library_path() -> Option<PathBuf> {
    use std::ffi::CStr;
    use std::os::unix::ffi::OsStrExt;
    let addr = std::ptr::addr_of!(ANCHOR) as *const libc::c_void;
    // SAFETY: Dl_info is plain data; dladdr only reads the loader's tables and fills it.
    let mut info: libc::Dl_info = unsafe { std::mem::zeroed() };
    if unsafe { libc::dladdr(addr, &mut info) } == 0 || info.dli_fname.is_null() {
        return None;
    }
    // SAFETY: dladdr succeeded, so dli_fname is a NUL-terminated string owned by the loader.
    let name = unsafe { CStr::from_ptr(info.dli_fname) };
    Some(PathBuf::from(std::ffi::OsStr::from_bytes(name.to_bytes())))
}

/// The file this DLL was loaded from: the module that contains ANCHOR, its file name.
#[cfg(windows)]
pub fn library_path() -> Option<PathBuf> {
    use std::ffi::c_void;
    use std::os::windows::ffi::OsStringExt;
    type Hmodule = *mut c_void;
    const FROM_ADDRESS: u32 = 0x4; // GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS
    const UNCHANGED_REFCOUNT: u32 = 0x2; // GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT
    #[link(name = "kernel32")]
    extern "system" {
        fn GetModuleHandleExW(flags: u32, name: *const u16, module: *mut Hmodule) -> i32;
        fn GetModuleFileNameW(module: Hmodule, name: *mut u16, size: u32) -> u32;
    }
    let mut module: Hmodule = std::ptr::null_mut();
    let addr = std::ptr::addr_of!(ANCHOR) as *const u16;
    // SAFETY: with FROM_ADDRESS the name argument is an address inside this module; the
    // handle is not reference-counted (UNCHANGED_REFCOUNT), so nothing is to be released.
    if unsafe { GetModuleHandleExW(FROM_ADDRESS | UNCHANGED_REFCOUNT, addr, &mut module) } == 0 {
        return None;
    }
    let mut buf = vec![0u16; 32768]; // the longest path Windows allows
                                     // SAFETY: the buffer holds `buf.len()` u16s; the call writes at most that many.
    let n = unsafe { GetModuleFileNameW(module, buf.as_mut_ptr(), buf.len() as u32) } as usize;
    if n == 0 || n >= buf.len() {
        return None;
    }
    Some(PathBuf::from(std::ffi::OsString::from_wide(&buf[..n])))
}

#[cfg(not(any(unix, windows)))]
pub fn library_path() -> Option<PathBuf> {
    None
}

/// The file stem of this library (its modelIdentifier inside an FMU).
pub fn library_stem() -> Option<String> {
    let path = library_path()?;
    Some(path.file_stem()?.to_string_lossy().into_owned())
}
