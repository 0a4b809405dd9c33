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
    zip.start_file("documentation/LICENSE.txt", opts)?;
    zip.write_all(include_bytes!("../../LICENSE"))?;
    zip.start_file("documentation/index.html", opts)?;
    let doc = documentation::documentation(info, equations, version.number, version.arrays)?;
    zip.write_all(&doc)?;
    zip.finish()?;
    std::fs::rename(&tmp, &path)?;
    Ok(path)
}

fn main() -> Res<()> {
    // target/<profile>/package -> target
    let exe = std::env::current_exe()?;
    let target = exe
        .parent()
        .and_then(Path::parent)
        .ok_or("no target directory")?;
    let versions = platforms::toolchain_versions();
    for v in &versions {
        eprintln!("== toolchain {v}");
    }
    let libs = Libraries::build(target)?;
    let out_dir = target.join("fmu");
    std::fs::create_dir_all(out_dir.join("3.0"))?;
    // What built these bytes; fmu-tests/test_reproducible.py holds it to scripts/toolchains.lock.
    std::fs::write(out_dir.join("toolchains.txt"), versions.join("\n") + "\n")?;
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
