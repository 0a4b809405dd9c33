//! The macOS libraries, cross-built here without a macOS SDK.
//!
//! Debian's rustc-web compiles the library and its std (`-Zbuild-std`) for each Apple
//! target into one static archive per architecture; Debian's `ld64.lld` then links that
//! archive once per model into `<id>.dylib`. Linking per model is what gives each library
//! its own install name, `@rpath/<id>.dylib`, as macOS expects of a library loaded from a
//! folder of its own. The link:
//! - exports only the `fmi2*` and `fmi3*` functions (`-exported_symbol`), as the Linux and
//!   Windows builds do;
//! - links only libSystem, through the `libSystem.tbd` stub that zig (PyPI) ships, so no
//!   SDK is needed;
//! - states the minimum macOS the objects were compiled for (10.12 on Intel, 11.0, the
//!   first release for Apple silicon, on arm64);
//! - gives the arm64 file the ad-hoc code signature that macOS on Apple silicon requires
//!   (lld signs arm64 output by default).
//!
//! `llvm-lipo` joins the two into the universal `darwin64` file of FMI 2.0; FMI 3.0 names
//! the architectures apart (`x86_64-darwin`, `aarch64-darwin`) and gets the two slices.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::{command, debian, Res};

/// One Apple architecture: its Rust target, ld64's name for it and its minimum macOS.
#[derive(Clone, Copy, Debug)]
pub struct Arch {
    pub target: &'static str,
    pub ld: &'static str,
    pub min_macos: &'static str,
}

pub const X86_64: Arch = Arch {
    target: "x86_64-apple-darwin",
    ld: "x86_64",
    min_macos: "10.12",
};
pub const ARM64: Arch = Arch {
    target: "aarch64-apple-darwin",
    ld: "arm64",
    min_macos: "11.0",
};

/// The linker and lipo of Debian's LLVM 22 (lld-22, llvm-22).
pub const LINKER: &str = "/usr/bin/ld64.lld-22";
pub const LIPO: &str = "/usr/bin/llvm-lipo-22";

impl Arch {
    /// Compiles the library as a static archive for this architecture; its path.
    pub fn archive(self, cross: &Path, manifest: &Path) -> Res<PathBuf> {
        let mut c = command(debian("cargo")?);
        c.env("RUSTC", debian("rustc")?)
            .env("RUSTC_BOOTSTRAP", "1")
            // rustc writes this minimum into every object (LC_BUILD_VERSION).
            .env("MACOSX_DEPLOYMENT_TARGET", self.min_macos)
            .args([
                "rustc",
                "-Zbuild-std=std,panic_unwind",
                "--target",
                self.target,
            ])
            .args([
                "--release",
                "--lib",
                "--crate-type",
                "staticlib",
                "--manifest-path",
            ])
            .arg(manifest)
            .arg("--target-dir")
            .arg(cross);
        let lib = cross.join(self.target).join("release/libsmc_fmu.a");
        super::timed(&format!("macOS {}", self.ld), &mut c, &lib)?;
        Ok(lib)
    }

    /// Links `archive` into `dir`/`id`.dylib; its bytes.
    pub fn link(self, archive: &Path, sdk: &Path, dir: &Path, id: &str) -> Res<Vec<u8>> {
        std::fs::create_dir_all(dir)?;
        let out = dir.join(format!("{id}.dylib"));
        let mut c = Command::new(existing(LINKER)?);
        c.args(["-arch", self.ld, "-dylib", "-platform_version", "macos"])
            .args([self.min_macos, self.min_macos])
            .arg("-syslibroot")
            .arg(sdk)
            .args(["-lSystem", "-install_name", &format!("@rpath/{id}.dylib")])
            .args(["-exported_symbol", "_fmi2*", "-exported_symbol", "_fmi3*"])
            // No debug maps or local symbols: nothing of this machine's paths ships.
            .args(["-dead_strip", "-S", "-x", "-o"])
            .arg(&out)
            .arg("-force_load")
            .arg(archive);
        run(&mut c, &out)?;
        Ok(std::fs::read(&out)?)
    }
}

/// The universal file of the slices `parts`, written to `out`; its bytes.
pub fn universal(parts: &[PathBuf], out: &Path) -> Res<Vec<u8>> {
    let mut c = Command::new(existing(LIPO)?);
    c.arg("-create").args(parts).arg("-output").arg(out);
    run(&mut c, out)?;
    Ok(std::fs::read(out)?)
}

/// A folder that ld64.lld takes as the SDK (`-syslibroot`): zig's stub of libSystem.
pub fn sdk(cross: &Path) -> Res<PathBuf> {
    let out = Command::new(super::tool("python3")?)
        .args([
            "-c",
            "import ziglang, os; print(os.path.dirname(ziglang.__file__))",
        ])
        .output()?;
    let zig = PathBuf::from(String::from_utf8(out.stdout)?.trim());
    let stub = zig.join("lib/libc/darwin/libSystem.tbd");
    if !stub.is_file() {
        return Err(format!(
            "{} is missing: install ziglang into the venv (scripts/venv.sh)",
            stub.display()
        )
        .into());
    }
    let sdk = cross.join("macos-sdk");
    std::fs::create_dir_all(sdk.join("usr/lib"))?;
    std::fs::copy(&stub, sdk.join("usr/lib/libSystem.tbd"))?;
    Ok(sdk)
}

fn existing(tool: &str) -> Res<&Path> {
    let p = Path::new(tool);
    if p.is_file() {
        Ok(p)
    } else {
        Err(format!(
            "{tool} is missing: install Debian's lld-22 and llvm-22 (scripts/toolchains.sh)"
        )
        .into())
    }
}

fn run(c: &mut Command, out: &Path) -> Res<()> {
    let status = c.status()?;
    if !status.success() || !out.is_file() {
        return Err(format!("writing {} failed ({status})", out.display()).into());
    }
    Ok(())
}
