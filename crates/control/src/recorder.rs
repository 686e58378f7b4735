//! Recording (§8 of the issue): every state sample, command, mode change and fault into an
//! MCAP file, one channel per stream, each message JSON with a JSON schema, so Foxglove opens it
//! with no plugin. `log_time` is the cycle's wall-clock time in nanoseconds.
//!
//! The loop never waits for the disk: it hands records to a recorder thread through a bounded
//! queue ([`QUEUE`] records, 40 s of samples at 100 Hz). When the disk falls behind and the queue
//! is full, the loop drops the record and counts it: every state sample carries the count so
//! far (`dropped_records`), so a recording says where it has gaps. The file is written as
//! `NAME.part` and renamed to `NAME` when the recording ends; after a crash the `.part` file is
//! still a readable MCAP stream without its summary.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use mcap::records::MessageHeader;
use serde::Serialize;
use serde_json::json;

use crate::ControlError;
use crate::state::{Event, Snapshot, TimedEvent};

/// Records the queue holds before the loop starts dropping them.
pub const QUEUE: usize = 4096;

/// One thing to record.
#[derive(Debug)]
pub(crate) enum Record {
    State(Snapshot),
    Event(TimedEvent),
    /// A command as the supervisor received it (made off the loop, so it may allocate).
    Command {
        unix_time_ns: u64,
        command: serde_json::Value,
    },
}

/// What a finished recording holds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RecordingSummary {
    pub path: PathBuf,
    pub states: u64,
    pub commands: u64,
    pub modes: u64,
    pub faults: u64,
    pub events: u64,
}

/// The channels: topic, schema name, JSON schema.
const CHANNELS: [(&str, &str, &str); 5] = [
    ("/cmk/state", "trajeto.cmk.State", STATE_SCHEMA),
    ("/cmk/command", "trajeto.cmk.Command", COMMAND_SCHEMA),
    ("/cmk/mode", "trajeto.cmk.ModeChange", EVENT_SCHEMA),
    ("/cmk/fault", "trajeto.cmk.Fault", EVENT_SCHEMA),
    ("/cmk/event", "trajeto.cmk.Event", EVENT_SCHEMA),
];

const STATE_SCHEMA: &str = r#"{
  "$schema": "http://json-schema.org/draft-07/schema#",
  "title": "One cycle of the CMK controller",
  "type": "object",
  "properties": {
    "cycle": {"type": "integer"},
    "time_s": {"type": "number"},
    "unix_time_ns": {"type": "integer"},
    "period_s": {"type": "number"},
    "io_read_us": {"type": "number"},
    "io_write_us": {"type": "number"},
    "overruns": {"type": "integer"},
    "link_fault": {"type": ["object", "null"]},
    "slave_deg": {"type": "array", "items": {"type": "number"}, "minItems": 6, "maxItems": 6},
    "master_deg": {"type": "array", "items": {"type": "number"}, "minItems": 6, "maxItems": 6},
    "gripper_percent": {"type": "number"},
    "rotation_deg": {"type": "number"},
    "tcp": {"type": "array", "items": {"type": "number"}, "minItems": 6, "maxItems": 6, "description": "x y z mm, psi theta phi deg"},
    "reference_deg": {"type": "array", "items": {"type": "number"}, "minItems": 6, "maxItems": 6},
    "tracking_error_deg": {"type": "array", "items": {"type": "number"}, "minItems": 6, "maxItems": 6},
    "analog_in_v": {"type": "array", "items": {"type": "number"}, "minItems": 16, "maxItems": 16},
    "analog_out_v": {"type": "array", "items": {"type": "number"}, "minItems": 8, "maxItems": 8},
    "digital_in": {"type": "integer"},
    "digital_out": {"type": "integer"},
    "status": {"type": "object", "properties": {"mode": {"type": "string"}}},
    "lock_holder": {"type": ["integer", "null"]},
    "stop": {"type": ["object", "null"]},
    "dropped_records": {"type": "integer"},
    "dropped_events": {"type": "integer"}
  },
  "required": ["cycle", "time_s", "slave_deg", "reference_deg", "status"]
}"#;

const COMMAND_SCHEMA: &str = r#"{
  "$schema": "http://json-schema.org/draft-07/schema#",
  "title": "A command the supervisor received",
  "type": "object",
  "properties": {
    "unix_time_ns": {"type": "integer"},
    "command": {"type": "string"},
    "operator": {"type": ["integer", "null"]},
    "detail": {}
  },
  "required": ["command"]
}"#;

const EVENT_SCHEMA: &str = r#"{
  "$schema": "http://json-schema.org/draft-07/schema#",
  "title": "Something that happened in the CMK controller",
  "type": "object",
  "properties": {
    "cycle": {"type": "integer"},
    "time_s": {"type": "number"},
    "unix_time_ns": {"type": "integer"},
    "event": {"type": "string"}
  },
  "required": ["event"]
}"#;

/// A recording under way.
#[derive(Debug)]
pub(crate) struct Recorder {
    sender: SyncSender<Record>,
    thread: JoinHandle<Result<RecordingSummary, ControlError>>,
}

/// The `.part` file a recording is written to.
fn partial(path: &Path) -> PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(".part");
    path.with_file_name(name)
}

impl Recorder {
    /// Opens `path` (through its `.part` file) and starts the recorder thread.
    pub fn start(path: &Path) -> Result<Self, ControlError> {
        let fail = |source| ControlError::Recording { path: path.to_path_buf(), source };
        let part = partial(path);
        let file = File::create(&part).map_err(|e| trajeto_io::FileError::write(&part, e))?;
        let mut writer = mcap::Writer::new(BufWriter::new(file)).map_err(fail)?;
        let mut ids = [0u16; CHANNELS.len()];
        for (id, (topic, schema_name, schema)) in ids.iter_mut().zip(CHANNELS) {
            let schema = writer.add_schema(schema_name, "jsonschema", schema.as_bytes()).map_err(fail)?;
            *id = writer.add_channel(schema, topic, "json", &BTreeMap::new()).map_err(fail)?;
        }
        let (sender, records) = sync_channel(QUEUE);
        let target = path.to_path_buf();
        let thread = std::thread::Builder::new()
            .name("trajeto-recorder".into())
            .spawn(move || write_all(writer, ids, records, &part, target))
            .map_err(ControlError::Thread)?;
        Ok(Self { sender, thread })
    }

    pub fn sender(&self) -> SyncSender<Record> {
        self.sender.clone()
    }

    /// Waits for every sender to be gone (the loop's included), then closes the file.
    pub fn finish(self) -> Result<RecordingSummary, ControlError> {
        drop(self.sender);
        self.thread.join().unwrap_or_else(|_| Err(ControlError::NotRunning))
    }
}

fn write_all(
    mut writer: mcap::Writer<BufWriter<File>>,
    ids: [u16; CHANNELS.len()],
    records: Receiver<Record>,
    part: &Path,
    target: PathBuf,
) -> Result<RecordingSummary, ControlError> {
    let fail = |source| ControlError::Recording { path: target.clone(), source };
    let mut counts = [0u64; CHANNELS.len()];
    for record in records {
        let (channel, log_time, data) = match &record {
            Record::State(s) => (0, s.unix_time_ns, serde_json::to_vec(s)),
            Record::Command { unix_time_ns, command } => (
                1,
                *unix_time_ns,
                serde_json::to_vec(
                    &json!({ "unix_time_ns": unix_time_ns, "command": command["command"], "operator": command["operator"], "detail": command["detail"] }),
                ),
            ),
            Record::Event(e) => {
                let channel = match e.event {
                    Event::ModeChanged { .. } => 2,
                    Event::Stopped { .. } | Event::Refused { .. } => 3,
                    _ => 4,
                };
                (channel, e.unix_time_ns, serde_json::to_vec(e))
            }
        };
        let Ok(data) = data else { continue };
        let header = MessageHeader {
            channel_id: ids[channel],
            sequence: counts[channel] as u32,
            log_time,
            publish_time: log_time,
        };
        writer.write_to_known_channel(&header, &data).map_err(fail)?;
        counts[channel] += 1;
    }
    writer.finish().map_err(fail)?;
    drop(writer);
    std::fs::rename(part, &target).map_err(|e| trajeto_io::FileError::write(&target, e))?;
    let [states, commands, modes, faults, events] = counts;
    Ok(RecordingSummary { path: target, states, commands, modes, faults, events })
}
