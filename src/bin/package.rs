//! The packager: `cargo run --release --bin package` writes every FMU to `target/fmu/`.
//! Each archive holds modelDescription.xml (the model's XML, verbatim), the shared library
//! for every platform (`binaries/linux64/<modelIdentifier>.so`, built against glibc 2.17,
//! and `binaries/win64/<modelIdentifier>.dll`; see `platforms.rs`), and
//! `documentation/index.html` generated from the variable table.

#[path = "package/documentation.rs"]
mod documentation;
#[path = "package/platforms.rs"]
mod platforms;

use platforms::Platform;
use smc_fmu::model::ModelInfo;
use smc_fmu::models;
use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// Builds the cdylib in this executable's profile (cargo builds only the rlib for a bin)
/// and returns its path beside this executable.
fn package(
    info: &ModelInfo,
    equations: &[&str],
    libs: &[(Platform, Vec<u8>)],
    out_dir: &Path,
) -> Res<PathBuf> {
    let path = out_dir.join(format!("{}.fmu", info.identifier));
    let tmp = path.with_extension("fmu.part");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&tmp)?);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("modelDescription.xml", opts)?;
    zip.write_all(info.model_description_xml.as_bytes())?;
    for (platform, lib) in libs {
        zip.start_file(
            platform.member(info.identifier),
            opts.unix_permissions(0o755),
        )?;
        zip.write_all(lib)?;
    }
    zip.start_file("documentation/index.html", opts)?;
    zip.write_all(&documentation::documentation(info, equations)?)?;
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
    let mut libs = Vec::new();
    for platform in platforms::ALL {
        let lib = platform.build(target)?;
        libs.push((platform, std::fs::read(&lib)?));
    }
    let out_dir = target.join("fmu");
    std::fs::create_dir_all(&out_dir)?;
    for entry in &models::MODELS {
        let info = (entry.info)();
        let path = package(info, &(entry.equations)(), &libs, &out_dir)?;
        println!("{}", path.display());
    }
    Ok(())
}
