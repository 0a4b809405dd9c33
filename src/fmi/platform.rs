//! Platform code: where this shared library was loaded from.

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

#[cfg(not(unix))]
pub fn library_path() -> Option<PathBuf> {
    None
}

/// The file stem of this library (its modelIdentifier inside an FMU).
pub fn library_stem() -> Option<String> {
    let path = library_path()?;
    Some(path.file_stem()?.to_string_lossy().into_owned())
}
