//! The platforms every FMU carries, and how this machine cross-builds the library for
//! each (the toolchains come from scripts/toolchains.sh: Debian packages and PyPI).
//!
//! - linux64: `cargo zigbuild` for x86_64-unknown-linux-gnu.2.17, so the library needs no
//!   glibc symbol newer than 2.17 (the manylinux2014 baseline) and loads on systems from
//!   2014 on.
//! - win64: Debian's rustc-web with its std source (`-Zbuild-std`) for the
//!   x86_64-win7-windows-gnu target, linked by mingw-w64. The win7 flavour of std draws
//!   random numbers from ADVAPI32 (present on every Windows) instead of
//!   bcryptprimitives.dll, which Wine 8 lacks, so the same DLL runs on Windows 7 to 11 and
//!   under Wine for the tests. Everything from libgcc is linked in statically.
//! - aarch64-linux (FMI 3.0 only: FMI 2.0 names no ARM platform): `cargo zigbuild` for
//!   aarch64-unknown-linux-gnu.2.17 with Debian's rustc-web and its std source
//!   (`-Zbuild-std`, as for win64), so it needs no glibc newer than 2.17 either.
//! - macOS, x86_64 and arm64: see `macos.rs` (FMI 2.0: one universal `darwin64` file).

#[path = "macos.rs"]
mod macos;

use std::path::{Path, PathBuf};
use std::process::Command;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

#[derive(Clone, Copy, Debug)]
pub enum Platform {
    Linux64,
    Win64,
    Aarch64Linux,
}

pub const ALL: [Platform; 3] = [Platform::Linux64, Platform::Win64, Platform::Aarch64Linux];

const LINUX_TARGET: &str = "x86_64-unknown-linux-gnu";
const WINDOWS_TARGET: &str = "x86_64-win7-windows-gnu";
const ARM_TARGET: &str = "aarch64-unknown-linux-gnu";

impl Platform {
    /// The library's path inside an FMU of FMI `version` (2 or 3), if that version has a
    /// name for the platform.
    pub fn member(self, version: u32, id: &str) -> Option<String> {
        let ext = if matches!(self, Platform::Win64) {
            "dll"
        } else {
            "so"
        };
        let folder = match (version, self) {
            (2, Platform::Linux64) => "linux64",
            (2, Platform::Win64) => "win64",
            (2, Platform::Aarch64Linux) => return None,
            (_, Platform::Linux64) => "x86_64-linux",
            (_, Platform::Win64) => "x86_64-windows",
            (_, Platform::Aarch64Linux) => "aarch64-linux",
        };
        Some(format!("binaries/{folder}/{id}.{ext}"))
    }

    /// Builds the library for this platform into `target`/cross/by-target/<its target> (a
    /// target directory of its own: cargo locks one per build, and the builds run at once)
    /// and returns its path.
    pub fn build(self, target: &Path) -> Res<PathBuf> {
        let triple = match self {
            Platform::Linux64 => LINUX_TARGET,
            Platform::Win64 => WINDOWS_TARGET,
            Platform::Aarch64Linux => ARM_TARGET,
        };
        let cross = by_target(target, triple);
        let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
        let (mut cmd, lib) = match self {
            Platform::Linux64 => {
                let mut c = command(tool("cargo-zigbuild")?);
                c.args(["zigbuild", "--target", &format!("{LINUX_TARGET}.2.17")]);
                (c, cross.join(LINUX_TARGET).join("release/libsmc_fmu.so"))
            }
            Platform::Aarch64Linux => {
                // zig links against glibc 2.17; Debian's rustc builds std for the target.
                let mut c = command(tool("cargo-zigbuild")?);
                c.env("CARGO", debian("cargo")?)
                    .env("RUSTC", debian("rustc")?)
                    .env("RUSTC_BOOTSTRAP", "1")
                    .args([
                        "zigbuild",
                        "-Zbuild-std=std,panic_unwind",
                        "--target",
                        &format!("{ARM_TARGET}.2.17"),
                    ]);
                (c, cross.join(ARM_TARGET).join("release/libsmc_fmu.so"))
            }
            Platform::Win64 => {
                // Debian's cargo and rustc (rustc-web) with the std source of exactly their
                // version; RUSTC_BOOTSTRAP unlocks -Zbuild-std on that stable compiler.
                let mut c = command(debian("cargo")?);
                c.env("RUSTC", debian("rustc")?)
                    .env("RUSTC_BOOTSTRAP", "1")
                    .env(
                        "CARGO_TARGET_X86_64_WIN7_WINDOWS_GNU_LINKER",
                        tool("x86_64-w64-mingw32-gcc")?,
                    )
                    .env("CARGO_PROFILE_RELEASE_STRIP", "symbols")
                    .args([
                        "build",
                        "-Zbuild-std=std,panic_unwind",
                        "--target",
                        WINDOWS_TARGET,
                    ]);
                (c, cross.join(WINDOWS_TARGET).join("release/smc_fmu.dll"))
            }
        };
        cmd.args(["--release", "--lib", "--manifest-path"])
            .arg(&manifest)
            .arg("--target-dir")
            .arg(&cross);
        timed(&format!("{self:?}"), &mut cmd, &lib)?;
        Ok(lib)
    }
}

/// Runs the build `cmd` of the library `lib`, saying how long it took ("== <what> library
/// built in <s> s", which scripts/run.sh reads).
fn timed(what: &str, cmd: &mut Command, lib: &Path) -> Res<()> {
    eprintln!("== building the {what} library");
    let start = std::time::Instant::now();
    let status = cmd.status()?;
    eprintln!(
        "== {} library built in {:.1} s",
        what.replace(' ', "-"),
        start.elapsed().as_secs_f64()
    );
    if !status.success() || !lib.is_file() {
        return Err(format!("building {} failed ({status})", lib.display()).into());
    }
    Ok(())
}

/// The libraries of every platform: the shared libraries built once for all models, and
/// the macOS archives linked per model.
pub struct Libraries {
    shared: Vec<(Platform, Vec<u8>)>,
    archives: Vec<(macos::Arch, PathBuf)>,
    sdk: PathBuf,
    cross: PathBuf,
}

/// The target directory of the build for `triple`.
fn by_target(target: &Path, triple: &str) -> PathBuf {
    target.join("cross").join("by-target").join(triple)
}

/// One library build of `Libraries::build`.
#[derive(Clone, Copy)]
enum Job {
    Shared(Platform),
    Archive(macos::Arch),
}

/// `build` of every job, at most one per core at once, in the jobs' order; the first
/// error (by job order) if any failed.
fn run_at_once(jobs: &[Job], build: impl Fn(&Job) -> Res<PathBuf> + Sync) -> Res<Vec<PathBuf>> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let next = AtomicUsize::new(0);
    let results: Vec<std::sync::Mutex<Option<Result<PathBuf, String>>>> =
        jobs.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..cores.min(jobs.len()) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(job) = jobs.get(i) else { break };
                let r = build(job).map_err(|e| e.to_string());
                *results[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
            });
        }
    });
    results
        .into_iter()
        .map(
            |m| match m.into_inner().unwrap_or_else(|e| e.into_inner()) {
                Some(r) => r.map_err(Into::into),
                None => Err("a library build did not run".into()),
            },
        )
        .collect()
}

/// A library inside an FMU: its path in the archive and its bytes.
pub type Member = (String, Vec<u8>);

/// The quick path's one library: linux64 built by the host's own cargo and rustc (no
/// cross toolchain, no zig): it needs the glibc of the machine that built it, or newer.
pub fn host_linux64(target: &Path) -> Res<Libraries> {
    let cross = by_target(target, "host");
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let mut cmd = command(tool("cargo")?);
    cmd.args(["build", "--release", "--lib", "--manifest-path"])
        .arg(&manifest)
        .arg("--target-dir")
        .arg(&cross);
    let lib = cross.join("release/libsmc_fmu.so");
    timed("host Linux64", &mut cmd, &lib)?;
    Ok(Libraries {
        shared: vec![(Platform::Linux64, std::fs::read(&lib)?)],
        archives: Vec::new(),
        sdk: PathBuf::new(),
        cross: target.join("cross"),
    })
}

impl Libraries {
    pub fn build(target: &Path) -> Res<Self> {
        let cross = target.join("cross");
        let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
        // The five builds, as many at once as there are cores: each has long stretches
        // on one core (its last crates and the link), which the others fill.
        let mut jobs: Vec<Job> = ALL.iter().map(|&p| Job::Shared(p)).collect();
        jobs.extend([macos::X86_64, macos::ARM64].map(Job::Archive));
        let built = run_at_once(&jobs, |job| match *job {
            Job::Shared(p) => p.build(target),
            Job::Archive(arch) => arch.archive(&by_target(target, arch.target), &manifest),
        })?;
        let mut shared = Vec::new();
        let mut archives = Vec::new();
        for (job, lib) in jobs.iter().zip(built) {
            match *job {
                Job::Shared(p) => shared.push((p, std::fs::read(&lib)?)),
                Job::Archive(arch) => archives.push((arch, lib)),
            }
        }
        let sdk = macos::sdk(&cross)?;
        Ok(Libraries {
            shared,
            archives,
            sdk,
            cross,
        })
    }

    /// The libraries of model `id`'s FMI 2.0 FMU and of its FMI 3.0 FMU.
    pub fn members(&self, id: &str) -> Res<[Vec<Member>; 2]> {
        let mut fmi2 = Vec::new();
        let mut fmi3 = Vec::new();
        for (platform, lib) in &self.shared {
            for (version, list) in [(2, &mut fmi2), (3, &mut fmi3)] {
                if let Some(member) = platform.member(version, id) {
                    list.push((member, lib.clone()));
                }
            }
        }
        let mut slices = Vec::new();
        for (arch, archive) in &self.archives {
            let dir = self.cross.join("macos").join(arch.ld);
            let bytes = arch.link(archive, &self.sdk, &dir, id)?;
            let folder = if arch.ld == "x86_64" {
                "x86_64-darwin"
            } else {
                "aarch64-darwin"
            };
            fmi3.push((format!("binaries/{folder}/{id}.dylib"), bytes));
            slices.push(dir.join(format!("{id}.dylib")));
        }
        if slices.is_empty() {
            return Ok([fmi2, fmi3]); // the quick path: linux64 alone
        }
        let fat = self.cross.join("macos").join(format!("{id}.dylib"));
        fmi2.push((
            format!("binaries/darwin64/{id}.dylib"),
            macos::universal(&slices, &fat)?,
        ));
        Ok([fmi2, fmi3])
    }
}

/// A command without the calling cargo's build environment (its flags and jobserver are
/// for the host build).
pub(super) fn command(program: PathBuf) -> Command {
    let mut c = Command::new(program);
    for var in [
        "RUSTC",
        "RUSTC_WRAPPER",
        "RUSTFLAGS",
        "CARGO_ENCODED_RUSTFLAGS",
        "CARGO_MAKEFLAGS",
        "MAKEFLAGS",
    ] {
        c.env_remove(var);
    }
    c
}

/// A tool on PATH, or an error that says how to get it.
pub(super) fn tool(name: &str) -> Res<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
        .ok_or_else(|| {
            format!("{name} is not on PATH: run scripts/toolchains.sh, or use ./scripts/run.sh, which does").into()
        })
}

/// Debian's own cargo or rustc (rustc-web), not rustup's.
pub(super) fn debian(name: &str) -> Res<PathBuf> {
    let p = Path::new("/usr/bin").join(name);
    if p.is_file() {
        Ok(p)
    } else {
        Err(format!("{} is missing: install Debian's rustc-web, cargo-web and rust-web-src (scripts/toolchains.sh)", p.display()).into())
    }
}

/// The versions of the toolchains the libraries are built with, one line each: the same
/// versions give the same bytes (fmu-tests/test_reproducible.py).
pub fn toolchain_versions() -> Vec<String> {
    let output = |program: Res<PathBuf>, args: &[&str]| -> Option<String> {
        let out = command(program.ok()?).args(args).output().ok()?;
        String::from_utf8(out.stdout).ok()
    };
    let first_line = |program, args| {
        output(program, args)
            .and_then(|s| s.lines().next().map(str::to_string))
            .unwrap_or_else(|| "missing".into())
    };
    // llvm-lipo names itself on the first line and its version on another.
    let version_line = |program, args| {
        output(program, args)
            .and_then(|s| {
                s.lines()
                    .find(|l| l.contains("version"))
                    .map(str::trim)
                    .map(str::to_string)
            })
            .unwrap_or_else(|| "missing".into())
    };
    vec![
        format!(
            "host rustc (linux64): {}",
            first_line(tool("rustc"), &["-V"])
        ),
        format!(
            "Debian rustc (win64, aarch64, macOS std): {}",
            first_line(debian("rustc"), &["-V"])
        ),
        format!(
            "cargo-zigbuild: {}",
            first_line(tool("cargo-zigbuild"), &["--version"])
        ),
        format!(
            "zig: {}",
            first_line(tool("python3"), &["-m", "ziglang", "version"])
        ),
        format!(
            "ld64.lld (macOS): {}",
            first_line(Ok(macos::LINKER.into()), &["--version"])
        ),
        format!(
            "llvm-lipo (macOS): {}",
            version_line(Ok(macos::LIPO.into()), &["--version"])
        ),
        format!(
            "mingw-w64 gcc: {}",
            first_line(tool("x86_64-w64-mingw32-gcc"), &["--version"])
        ),
    ]
}
