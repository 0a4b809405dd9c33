//! The packager: `cargo run --release --bin package` writes every FMU to `target/fmu/`.
//! Each archive holds modelDescription.xml (the model's XML, verbatim), the shared library
//! as `binaries/linux64/<modelIdentifier>.so`, and `documentation/index.html` generated
//! from the variable table.

use quick_xml::events::{BytesText, Event};
use quick_xml::Writer;
use smc_fmu::model::{Causality, ModelInfo, VarType};
use smc_fmu::models;
use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// Builds the cdylib in this executable's profile (cargo builds only the rlib for a bin)
/// and returns its path beside this executable.
fn shared_library() -> Res<PathBuf> {
    let exe = std::env::current_exe()?;
    let lib = exe.with_file_name("libsmc_fmu.so");
    let profile = match exe
        .parent()
        .and_then(Path::file_name)
        .and_then(|n| n.to_str())
    {
        Some("debug") => "dev".to_string(),
        Some(p) => p.to_string(),
        None => return Err("cannot tell the build profile from the executable's path".into()),
    };
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = std::process::Command::new(cargo)
        .args(["build", "--lib", "--profile", &profile, "--manifest-path"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"))
        .status()?;
    if !status.success() || !lib.is_file() {
        return Err(format!("building {} failed", lib.display()).into());
    }
    Ok(lib)
}

fn start_value(v: &smc_fmu::model::VarInfo) -> String {
    match (v.causality, v.ty) {
        (Causality::Output | Causality::CalculatedParameter, _) => "calculated".into(),
        (_, VarType::Boolean) => (if v.start != 0.0 { "true" } else { "false" }).into(),
        (_, VarType::Integer) => format!("{}", v.start as i64),
        _ => format!("{}", v.start),
    }
}

/// documentation/index.html, from the variable table and the model's equations in words.
fn documentation(info: &ModelInfo, equations: &[&str]) -> Res<Vec<u8>> {
    let mut w = Writer::new_with_indent(Cursor::new(Vec::new()), b' ', 1);
    w.write_event(Event::DocType(BytesText::from_escaped("html")))?;
    w.create_element("html").write_inner_content(|w| -> std::io::Result<()> {
        w.create_element("head").write_inner_content(|w| -> std::io::Result<()> {
            w.create_element("meta").with_attribute(("charset", "utf-8")).write_empty()?;
            w.create_element("title").write_text_content(BytesText::new(info.identifier))?;
            w.create_element("style").write_text_content(BytesText::from_escaped(
                "body{font-family:sans-serif;max-width:70em;margin:auto}table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:2px 6px;text-align:left}",
            ))?;
            Ok(())
        })?;
        w.create_element("body").write_inner_content(|w| -> std::io::Result<()> {
            w.create_element("h1").write_text_content(BytesText::new(info.identifier))?;
            w.create_element("p").write_text_content(BytesText::new(info.description))?;
            w.create_element("p").write_text_content(BytesText::new(&format!(
                "FMI 2.0 Co-Simulation, version {}, GUID {}. Default experiment: {} s to {} s, communication step {} s.",
                info.version, info.guid, info.default_experiment.start, info.default_experiment.stop, info.default_experiment.step
            )))?;
            w.create_element("h2").write_text_content(BytesText::new("Equations"))?;
            for e in equations {
                w.create_element("p").write_text_content(BytesText::new(e))?;
            }
            w.create_element("h2").write_text_content(BytesText::new("Variables"))?;
            w.create_element("table").write_inner_content(|w| -> std::io::Result<()> {
                w.create_element("tr").write_inner_content(|w| -> std::io::Result<()> {
                    for h in ["name", "value reference", "type", "causality", "variability", "start", "min", "max", "unit", "description"] {
                        w.create_element("th").write_text_content(BytesText::new(h))?;
                    }
                    Ok(())
                })?;
                for v in info.variables {
                    let opt = |x: Option<f64>| x.map(|x| x.to_string()).unwrap_or_default();
                    let cells = [
                        v.name.to_string(),
                        v.vr.to_string(),
                        format!("{:?}", v.ty),
                        format!("{:?}", v.causality),
                        format!("{:?}", v.variability),
                        start_value(v),
                        opt(v.min),
                        opt(v.max),
                        v.unit.to_string(),
                        v.description.to_string(),
                    ];
                    w.create_element("tr").write_inner_content(|w| -> std::io::Result<()> {
                        for c in &cells {
                            w.create_element("td").write_text_content(BytesText::new(c))?;
                        }
                        Ok(())
                    })?;
                }
                Ok(())
            })?;
            w.create_element("h2").write_text_content(BytesText::new("Log categories"))?;
            w.create_element("ul").write_inner_content(|w| -> std::io::Result<()> {
                for (name, desc) in info.log_categories {
                    w.create_element("li").write_text_content(BytesText::new(&format!("{name}: {desc}")))?;
                }
                Ok(())
            })?;
            Ok(())
        })?;
        Ok(())
    })?;
    Ok(w.into_inner().into_inner())
}

fn package(info: &ModelInfo, equations: &[&str], lib: &[u8], out_dir: &Path) -> Res<PathBuf> {
    let path = out_dir.join(format!("{}.fmu", info.identifier));
    let tmp = path.with_extension("fmu.part");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&tmp)?);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("modelDescription.xml", opts)?;
    zip.write_all(info.model_description_xml.as_bytes())?;
    zip.start_file(
        format!("binaries/linux64/{}.so", info.identifier),
        opts.unix_permissions(0o755),
    )?;
    zip.write_all(lib)?;
    zip.start_file("documentation/index.html", opts)?;
    zip.write_all(&documentation(info, equations)?)?;
    zip.finish()?;
    std::fs::rename(&tmp, &path)?;
    Ok(path)
}

fn main() -> Res<()> {
    let lib_path = shared_library()?;
    let lib = std::fs::read(&lib_path)?;
    // target/<profile>/package -> target/fmu
    let target = lib_path
        .parent()
        .and_then(Path::parent)
        .ok_or("no target directory")?;
    let out_dir = target.join("fmu");
    std::fs::create_dir_all(&out_dir)?;
    for entry in &models::MODELS {
        let info = (entry.info)();
        let path = package(info, &(entry.equations)(), &lib, &out_dir)?;
        println!("{}", path.display());
    }
    Ok(())
}
