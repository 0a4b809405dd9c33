//! The packager: `cargo run --release --bin package` writes every model as an FMI 2.0 FMU,
//! `target/fmu/<Model>.fmu`, and as an FMI 3.0 FMU, `target/fmu/3.0/<Model>.fmu`. Each
//! archive holds its modelDescription.xml (FMI 2.0: the model's source XML verbatim; FMI
//! 3.0: generated from it by build.rs), the one shared library of every model for each
//! platform the version names (`binaries/linux64/<id>.so`, `binaries/win64/<id>.dll`;
//! `binaries/darwin64/<id>.dylib`; `binaries/x86_64-linux/`, `x86_64-windows/`,
//! `aarch64-linux/`, `x86_64-darwin/`, `aarch64-darwin/`; see `platforms.rs`), and
//! `documentation/index.html` generated from the variable table.

#[path = "package/documentation.rs"]
mod documentation;
#[path = "package/icon.rs"]
mod icon;
#[path = "package/platforms.rs"]
mod platforms;

use platforms::{Libraries, Member};
use smc_fmu::fmi::fmi3::interface::{self, Interface};
use smc_fmu::model::ModelInfo;
use smc_fmu::models;
use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

#[path = "../codegen/layout.rs"]
mod layout;

/// What differs between the FMU of one model in FMI 2.0 and in FMI 3.0.
struct Version<'a> {
    number: u32,
    xml: &'a str,
    dir: PathBuf,
    arrays: Option<&'static Interface>,
}

fn package(
    info: &ModelInfo,
    equations: &[&str],
    libs: &[Member],
    version: &Version,
) -> Res<PathBuf> {
    let path = version.dir.join(format!("{}.fmu", info.identifier));
    let tmp = path.with_extension("fmu.part");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&tmp)?);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("modelDescription.xml", opts)?;
    zip.write_all(version.xml.as_bytes())?;
    for (member, lib) in libs {
        zip.start_file(member, opts.unix_permissions(0o755))?;
        zip.write_all(lib)?;
    }
    // FMI 2.0: documentation/LICENSE.txt and model.png; FMI 3.0: its own layout,
    // documentation/licenses/ and terminalsAndIcons/icon.png.
    let (license, icon) = match version.number {
        2 => (layout::LICENSE_2, "model.png"),
        _ => (layout::LICENSE_3, "terminalsAndIcons/icon.png"),
    };
    zip.start_file(license, opts)?;
    zip.write_all(include_bytes!("../../LICENSE"))?;
    zip.start_file(icon, opts)?;
    zip.write_all(&icon::png(info.identifier)?)?;
    zip.start_file("documentation/index.html", opts)?;
    let doc = documentation::documentation(info, equations, version.number, version.arrays)?;
    zip.write_all(&doc)?;
    zip.finish()?;
    std::fs::rename(&tmp, &path)?;
    Ok(path)
}

const USAGE: &str = "usage: cargo run --release --bin package [-- --linux64-only]
  (no option) every platform (linux64, win64, aarch64-linux, macOS) into target/fmu/, with the
              cross toolchains of scripts/toolchains.sh
  --linux64-only  linux64 alone, built by this machine's cargo, into target/fmu-linux64/:
              no cross toolchain; the FMUs need this machine's glibc or newer";

fn main() -> Res<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = match args.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        [] => false,
        ["--linux64-only"] => true,
        ["-h"] | ["--help"] => {
            println!("{USAGE}");
            return Ok(());
        }
        _ => {
            eprintln!("package: error: unknown arguments {args:?}\n{USAGE}");
            std::process::exit(2);
        }
    };
    // target/<profile>/package -> target
    let exe = std::env::current_exe()?;
    let target = exe
        .parent()
        .and_then(Path::parent)
        .ok_or("no target directory")?;
    let (libs, out_dir) = if quick {
        (platforms::host_linux64(target)?, target.join("fmu-linux64"))
    } else {
        let versions = platforms::toolchain_versions();
        for v in &versions {
            eprintln!("== toolchain {v}");
        }
        let libs = Libraries::build(target)?;
        let out_dir = target.join("fmu");
        std::fs::create_dir_all(&out_dir)?;
        // What built these bytes; fmu-tests/test_reproducible.py holds it to scripts/toolchains.lock.
        std::fs::write(out_dir.join("toolchains.txt"), versions.join("\n") + "\n")?;
        (libs, out_dir)
    };
    std::fs::create_dir_all(out_dir.join("3.0"))?;
    for entry in &models::MODELS {
        let info = (entry.info)();
        let arrays = interface::by_identifier(info.identifier).ok_or("no FMI 3.0 interface")?;
        let members = libs.members(info.identifier)?;
        let versions = [
            Version {
                number: 2,
                xml: info.model_description_xml,
                dir: out_dir.clone(),
                arrays: None,
            },
            Version {
                number: 3,
                xml: arrays.model_description_xml,
                dir: out_dir.join("3.0"),
                arrays: Some(arrays),
            },
        ];
        for (version, libs) in versions.iter().zip(&members) {
            let path = package(info, &(entry.equations)(), libs, version)?;
            println!("{}", path.display());
        }
    }
    Ok(())
}
