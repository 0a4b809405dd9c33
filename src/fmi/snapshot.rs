//! FMU states (fmi2GetFMUstate and friends) and their portable byte format.
//!
//! Format version 3, all numbers little-endian:
//! magic "SMCFMUST", u16 version, u16 + bytes model identifier, u16 + bytes GUID,
//! u8 phase, u8 interface (0 Co-Simulation, 1 Model Exchange), f64 time, f64 start time,
//! u8 stop defined, f64 stop time, f64 time of the last event instant (Model Exchange: time
//! cannot be set before it; the start time otherwise), u8 outputs stale,
//! u32 n + n f64 variable values (by value reference), u32 m + m f64 internal model state,
//! u32 CRC-32 of everything before it. Nothing is a raw struct copy or a pointer.

use super::instance::{Phase, TIME_TOLERANCE};
use crate::model::{Causality, DynModel, ModelInfo, Restoring, VarType, Vars};

pub const MAGIC: &[u8; 8] = b"SMCFMUST";
pub const FORMAT_VERSION: u16 = 3;

/// A saved instance state.
pub struct Snapshot {
    pub identifier: &'static str,
    pub phase: Phase,
    /// Taken from a Model Exchange instance (else Co-Simulation).
    pub model_exchange: bool,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// The last event instant (Model Exchange), before which time cannot be set.
    pub event_time: f64,
    pub dirty: bool,
    pub vars: Vars,
    pub model: Box<dyn DynModel>,
}

pub fn serialize(info: &ModelInfo, s: &Snapshot) -> Vec<u8> {
    let mut internal = Vec::new();
    s.model.save(&mut internal);
    let mut b = Vec::with_capacity(64 + 8 * (s.vars.values().len() + internal.len()));
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    for text in [info.identifier, info.guid] {
        b.extend_from_slice(&(text.len() as u16).to_le_bytes());
        b.extend_from_slice(text.as_bytes());
    }
    b.push(s.phase as u8);
    b.push(s.model_exchange as u8);
    b.extend_from_slice(&s.time.to_le_bytes());
    b.extend_from_slice(&s.start_time.to_le_bytes());
    b.push(s.stop_time.is_some() as u8);
    b.extend_from_slice(&s.stop_time.unwrap_or(0.0).to_le_bytes());
    b.extend_from_slice(&s.event_time.to_le_bytes());
    b.push(s.dirty as u8);
    for list in [s.vars.values(), &internal[..]] {
        b.extend_from_slice(&(list.len() as u32).to_le_bytes());
        for x in list {
            b.extend_from_slice(&x.to_le_bytes());
        }
    }
    let crc = crc32fast::hash(&b);
    b.extend_from_slice(&crc.to_le_bytes());
    b
}

/// The times of a state.
pub struct Times {
    pub time: f64,
    pub start: f64,
    pub stop: Option<f64>,
    pub event: f64,
}

/// The rules every state obeys, whether made by calls or read from bytes: the same as
/// fmi2SetupExperiment, fmi2DoStep and fmi2Set* enforce. `serialize` refuses a state that
/// breaks them, so that every buffer written with fmi2OK reads back.
pub fn validate(
    info: &ModelInfo,
    model: &dyn DynModel,
    t: &Times,
    values: &[f64],
) -> Result<(), String> {
    if !(t.time.is_finite() && t.start.is_finite()) {
        return Err("its times are not finite".into());
    }
    let tol = TIME_TOLERANCE * t.start.abs().max(t.time.abs()).max(1.0);
    if t.time < t.start - tol {
        return Err(format!(
            "its time {} is before its start time {}",
            t.time, t.start
        ));
    }
    if !(t.event.is_finite() && t.event >= t.start - tol && t.event <= t.time + tol) {
        return Err(format!(
            "its last event instant {} is not between its start time {} and its time {}",
            t.event, t.start, t.time
        ));
    }
    if let Some(stop) = t.stop {
        if !stop.is_finite() || stop < t.start || t.time > stop + tol {
            return Err(format!(
                "its stop time {stop} is not finite, or before its start time {} or its time {}",
                t.start, t.time
            ));
        }
    }
    if values.len() != info.variables.len() {
        return Err(format!(
            "it holds {} variables, {} has {}",
            values.len(),
            info.identifier,
            info.variables.len()
        ));
    }
    for (v, x) in info.variables.iter().zip(values) {
        let ok = match v.ty {
            // NaN: a partial variable (`Model::partial`) without a value at this state.
            VarType::Real => x.is_finite() || (x.is_nan() && model.partial().contains(&v.vr)),
            VarType::Integer => x.fract() == 0.0 && (i32::MIN as f64..=i32::MAX as f64).contains(x),
            VarType::Boolean => *x == 0.0 || *x == 1.0,
            VarType::String => false,
        };
        // The same rules as fmi2SetReal & co.: a well-formed buffer cannot smuggle in a
        // value the FMU would refuse.
        let in_range = v.min.is_none_or(|m| *x >= m) && v.max.is_none_or(|m| *x <= m);
        let settable = matches!(v.causality, Causality::Parameter | Causality::Input);
        if !ok || !in_range || (settable && model.check(v.vr, *x).is_err()) {
            return Err(format!("'{}' has the invalid value {x}", v.name));
        }
    }
    // The internal state must read back too.
    let mut internal = Vec::new();
    model.save(&mut internal);
    model.fresh().restore(&internal)
}

/// Reads fields from the front of a byte slice, failing on a short buffer.
struct Reader<'a> {
    bytes: &'a [u8],
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.bytes.len() < n {
            return Err("the buffer ends early".into());
        }
        let (head, rest) = self.bytes.split_at(n);
        self.bytes = rest;
        Ok(head)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, String> {
        Ok(u16::from_le_bytes(self.take(2)?.try_into().unwrap()))
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    fn text(&mut self) -> Result<&'a [u8], String> {
        let n = self.u16()? as usize;
        self.take(n)
    }
    fn f64s(&mut self, max: usize) -> Result<Vec<f64>, String> {
        let n = self.u32()? as usize;
        if n > max || n * 8 > self.bytes.len() {
            return Err(format!("a list of {n} numbers does not fit the buffer"));
        }
        (0..n).map(|_| self.f64()).collect()
    }
    fn flag(&mut self, what: &str) -> Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("{what} flag is {b}, not 0 or 1")),
        }
    }
}

/// Parses and validates a buffer written by `serialize` for model `info`. `model` is a
/// fresh model that receives the internal state.
pub fn deserialize(
    info: &'static ModelInfo,
    bytes: &[u8],
    model: &mut Box<dyn DynModel>,
) -> Result<Snapshot, String> {
    if bytes.len() < MAGIC.len() + 6 {
        return Err(format!(
            "{} bytes is too short for an FMU state",
            bytes.len()
        ));
    }
    if &bytes[..MAGIC.len()] != MAGIC {
        return Err("it does not start with the smc-fmu state marker".into());
    }
    let (body, crc) = bytes.split_at(bytes.len() - 4);
    if crc32fast::hash(body).to_le_bytes() != crc {
        return Err("its checksum does not match (truncated or corrupted)".into());
    }
    let mut r = Reader {
        bytes: &body[MAGIC.len()..],
    };
    let version = r.u16()?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "format version {version} is not the supported version {FORMAT_VERSION}"
        ));
    }
    let id = r.text()?;
    if id != info.identifier.as_bytes() {
        return Err(format!(
            "it was saved by model '{}', not {}",
            String::from_utf8_lossy(id),
            info.identifier
        ));
    }
    if r.text()? != info.guid.as_bytes() {
        return Err(format!(
            "it was saved by another version (GUID) of {}",
            info.identifier
        ));
    }
    let phase = r.u8()?;
    let phase = Phase::from_code(phase)
        .filter(|p| *p != Phase::Fatal)
        .ok_or(format!("state code {phase} is not valid"))?;
    let model_exchange = r.flag("interface")?;
    let time = r.f64()?;
    let start_time = r.f64()?;
    let stop_defined = r.flag("stop time")?;
    let stop = r.f64()?;
    let event = r.f64()?;
    let dirty = r.flag("outputs stale")?;
    let values = r.f64s(info.variables.len())?;
    let times = Times {
        time,
        start: start_time,
        stop: stop_defined.then_some(stop),
        event,
    };
    if !stop.is_finite() {
        return Err("its stop time is not finite".into());
    }
    validate(info, model.as_ref(), &times, &values)?;
    let internal = r.f64s(1 << 20)?;
    if !r.bytes.is_empty() {
        return Err(format!("{} bytes are left over", r.bytes.len()));
    }
    model.restore(&internal)?;
    let mut vars = Vars::new(info);
    vars.replace(&values);
    let at = Restoring {
        continuous: model_exchange,
        initialized: !matches!(phase, Phase::Instantiated | Phase::InitializationMode),
        failed: phase == Phase::Error,
        time,
    };
    model.check_restored(&vars, &at)?;
    Ok(Snapshot {
        identifier: info.identifier,
        phase,
        model_exchange,
        time,
        start_time,
        stop_time: times.stop,
        event_time: event,
        dirty,
        vars,
        model: model.clone_box(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models;

    fn snapshot(time: f64, start: f64, stop: Option<f64>) -> (&'static ModelInfo, Vec<u8>) {
        let entry = models::by_identifier("SMC").unwrap();
        let info = (entry.info)();
        let s = Snapshot {
            identifier: info.identifier,
            phase: Phase::StepComplete,
            model_exchange: false,
            time,
            start_time: start,
            stop_time: stop,
            event_time: start,
            dirty: true,
            vars: Vars::new(info),
            model: (entry.create)(),
        };
        (info, serialize(info, &s))
    }

    /// A state saved before initialization, with the Actuator's delay already set (its
    /// line takes the delay only at exitInitializationMode), reads back, also from the error
    /// state; once initialized, a line of another delay than the saved parameter is refused.
    #[test]
    fn an_actuator_state_saved_before_initialization_reads_back() {
        let entry = models::by_identifier("Actuator").unwrap();
        let info = (entry.info)();
        let delay = info
            .variables
            .iter()
            .position(|v| v.name == "delay")
            .unwrap();
        let mut vars = Vars::new(info);
        let mut values = vars.values().to_vec();
        values[delay] = 0.003;
        vars.replace(&values);
        // The error state too: an illegal call before initialization ends there (fuzz seed
        // api_sequence3/actuator_state_before_init.bin).
        for (phase, ok) in [
            (Phase::Instantiated, true),
            (Phase::Error, true),
            (Phase::StepComplete, false),
        ] {
            let s = Snapshot {
                identifier: info.identifier,
                phase,
                model_exchange: false,
                time: 0.0,
                start_time: 0.0,
                stop_time: None,
                event_time: 0.0,
                dirty: true,
                vars: vars.clone(),
                model: (entry.create)(),
            };
            let bytes = serialize(info, &s);
            let mut m = (entry.create)();
            assert_eq!(deserialize(info, &bytes, &mut m).is_ok(), ok, "{phase:?}");
        }
    }

    #[test]
    fn crafted_times_with_a_valid_checksum_are_refused() {
        let read = |(info, bytes): (&'static ModelInfo, Vec<u8>)| {
            let mut m = (models::by_identifier("SMC").unwrap().create)();
            deserialize(info, &bytes, &mut m).map(|_| ())
        };
        assert!(read(snapshot(0.5, 0.0, Some(1.0))).is_ok());
        for (t, start, stop) in [
            (1.0, 1.0, Some(0.5)), // stopTime < startTime
            (0.5, 1.0, None),      // time before startTime
            (3.0, 0.0, Some(2.0)), // time after stopTime
        ] {
            let r = read(snapshot(t, start, stop));
            assert!(
                r.is_err(),
                "time {t}, start {start}, stop {stop:?} accepted"
            );
        }
    }
}
