//! documentation/index.html of an FMU, generated from the model's variable table.

use quick_xml::events::{BytesText, Event};
use quick_xml::Writer;
use smc_fmu::fmi::fmi3::interface::Interface;
use smc_fmu::model::{Causality, ModelInfo, VarType};
use std::io::Cursor;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn start_value(v: &smc_fmu::model::VarInfo) -> String {
    match (v.causality, v.ty) {
        (Causality::Output | Causality::CalculatedParameter, _) => "calculated".into(),
        (_, VarType::Boolean) => (if v.start != 0.0 { "true" } else { "false" }).into(),
        (_, VarType::Integer) => format!("{}", v.start as i64),
        _ => format!("{}", v.start),
    }
}

/// documentation/index.html, from the variable table and the model's equations in words.
/// `version` is the FMI version of the FMU (2 or 3); for FMI 3.0, `arrays` lists which
/// elements of the table each FMI 3.0 variable holds.
pub fn documentation(
    info: &ModelInfo,
    equations: &[&str],
    version: u32,
    arrays: Option<&Interface>,
) -> Res<Vec<u8>> {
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
            let interfaces = match info.model_exchange {
                true => "Co-Simulation and Model Exchange",
                false => "Co-Simulation",
            };
            let token = if version == 2 { "GUID" } else { "instantiation token" };
            w.create_element("p").write_text_content(BytesText::new(&format!(
                "FMI {version}.0 {interfaces}, version {}, {token} {}. Default experiment: {} s to {} s, communication step {} s.",
                info.version, info.guid, info.default_experiment.start, info.default_experiment.stop, info.default_experiment.step
            )))?;
            w.create_element("h2").write_text_content(BytesText::new("Equations"))?;
            for e in equations {
                w.create_element("p").write_text_content(BytesText::new(e))?;
            }
            let license = include_str!("../../../LICENSE");
            let copyright = license.lines().find(|l| l.starts_with("Copyright")).unwrap_or_default();
            w.create_element("p").write_text_content(BytesText::new(&format!(
                "{copyright}. {} license ({}). Made by smc-fmu {}.",
                env!("CARGO_PKG_LICENSE"),
                if version == 2 { super::layout::LICENSE_2 } else { super::layout::LICENSE_3 },
                env!("CARGO_PKG_VERSION")
            )))?;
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
            if let Some(a) = arrays {
                w.create_element("h2").write_text_content(BytesText::new("FMI 3.0 variables"))?;
                w.create_element("p").write_text_content(BytesText::new("Each FMI 3.0 variable is the elements of the table above from its value reference on, in row-major order."))?;
                w.create_element("ul").write_inner_content(|w| -> std::io::Result<()> {
                    for v in a.variables {
                        let line = format!("{} (value reference {}): {} value(s)", v.name, v.vr, v.len);
                        w.create_element("li").write_text_content(BytesText::new(&line))?;
                    }
                    Ok(())
                })?;
            }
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
