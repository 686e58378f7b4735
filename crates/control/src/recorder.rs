//! Recording: every cycle's state, every command, mode change, fault, lock change and event into
//! an MCAP file, one channel per stream ([`Channel`]), each JSON with a JSON schema so Foxglove
//! opens it with no plugin, and optionally `/joint_states` as ROS 2 `sensor_msgs/msg/JointState`
//! ([`RecordOptions::ros`]). The run's context (calibration, safety configuration, each run's
//! trajectories) goes in as attachments, the recording's own facts as the `trajeto.recording`
//! metadata.
//!
//! One clock: every `log_time` is the loop's monotonic clock ([`Clock`]) read as Unix time, and
//! the file's messages are in `log_time` order. A command stamped later than the last state
//! written waits for a state at least as late; one that arrives after a later state is logged at
//! that state's time (its own time stays its `publish_time` and its `unix_time_ns`).
//!
//! The loop never waits for the disk: it hands records to a recorder thread through a bounded
//! queue ([`QUEUE`] records, 40 s of samples at 100 Hz). When the disk falls behind and the queue
//! is full, the loop drops the record and counts it: every state carries the count so far
//! (`dropped_records`), so a recording says where it has gaps.
//!
//! Crash-safe: the file is written as `NAME.part` and renamed to `NAME` when the recording ends.
//! Every [`SEAL_PERIOD`] the recorder ends the chunk and seals the file ([`sealed`]): it then
//! ends in a footer again, and a reader that reads from the start (Python's `mcap`) opens it as
//! it is, after a SIGKILL too, without its summary. A crash loses what was not sealed yet and
//! what was still queued: at most the last second.

mod ros;
mod sealed;

use std::collections::{BTreeMap, VecDeque};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, sync_channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use mcap::records::MessageHeader;
use serde::Serialize;
use serde_json::{Value, json};
use trajeto_kin::DOF;

use crate::ControlError;
use crate::access::LockWord;
use crate::io::OutputImage;
use crate::safety::Drive;
use crate::state::{Event, Snapshot, TimedEvent};
use ros::JointStates;
use sealed::SealedFile;

/// Records the queue holds before the loop starts dropping them.
pub const QUEUE: usize = 4096;

/// How often the file is sealed: what a crash can lose, with the queue's lag.
const SEAL_PERIOD: Duration = Duration::from_millis(250);

/// How often the end of a recording lets its caller's heartbeat through.
const FINISH_POLL: Duration = Duration::from_millis(100);

/// How a recording is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RecordOptions {
    /// Also `/joint_states` as ROS 2 `sensor_msgs/msg/JointState` (CDR), one per cycle that read
    /// the arm, so ROS 2 tooling reads the joints (the file's profile is then `ros2`). Default
    /// off.
    pub ros: bool,
}

/// The one clock of the loop and its recordings: the loop's epoch and the wall-clock time read
/// once at that instant, so every record is stamped by the monotonic clock yet reads as Unix
/// time (the wall clock read per record can step, and puts records out of order).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Clock {
    epoch: Instant,
    unix_epoch_ns: u64,
}

impl Clock {
    pub fn start() -> Self {
        let unix_epoch_ns = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64);
        Self { epoch: Instant::now(), unix_epoch_ns }
    }

    pub fn epoch(&self) -> Instant {
        self.epoch
    }

    /// `time_s` after the epoch, ns since the Unix epoch.
    pub fn unix_ns(&self, time_s: f64) -> u64 {
        self.unix_epoch_ns + (time_s.max(0.0) * 1e9) as u64
    }

    /// Now, ns since the Unix epoch.
    pub fn now_ns(&self) -> u64 {
        self.unix_ns(self.epoch.elapsed().as_secs_f64())
    }
}

/// A change of the live lock holder, as the loop saw it: taken, handed over, released, or lapsed
/// (its heartbeat older than the timeout).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct LockChange {
    pub cycle: u64,
    pub time_s: f64,
    pub unix_time_ns: u64,
    pub change: &'static str,
    pub from: Option<u64>,
    pub to: Option<u64>,
    /// Since the last heartbeat, ms.
    pub heartbeat_age_ms: f64,
}

impl LockChange {
    /// The change from `from` to `to` (a holder gone `lapsed` or not), or `None` if none.
    pub fn between(from: Option<u64>, to: Option<u64>, lapsed: bool) -> Option<&'static str> {
        match (from, to) {
            (a, b) if a == b => None,
            (None, Some(_)) => Some("taken"),
            (Some(_), Some(_)) => Some("handed_over"),
            (_, None) if lapsed => Some("lapsed"),
            (_, None) => Some("released"),
        }
    }
}

/// One thing to record.
// Unboxed on purpose: the loop sends records by value, without allocating.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
pub(crate) enum Record {
    /// A cycle: its snapshot, and the mode's demand before the safety layer (none when no mode
    /// was asked: a stop, no sample, the loop ending).
    State {
        snapshot: Snapshot,
        demand: Option<Drive>,
    },
    Event(TimedEvent),
    Lock(LockChange),
    /// A command as the supervisor received it (made off the loop, so it may allocate).
    Command {
        unix_time_ns: u64,
        command: Value,
    },
    /// A file of the run's context, as JSON: the calibration, the safety configuration, a run.
    Attachment {
        unix_time_ns: u64,
        name: String,
        value: Value,
    },
}

/// The loop's end of a recording: where its records go, the lock holder it last recorded, and
/// when it lets the recording end (a recording ends [`TAIL_S`] after the last stop or run end at
/// the earliest, so it shows how the arm came to rest). Sends only, never allocates.
#[derive(Debug, Default)]
pub(crate) struct Feed {
    sender: Option<SyncSender<Record>>,
    /// Records the queue refused since the recording started.
    dropped: u64,
    /// The loop's time of the last stop or end of a run or self-test, s.
    last_end_s: Option<f64>,
    /// The recording ends once the loop's time reaches this, s.
    end_at_s: Option<f64>,
    /// The live lock holder last recorded (`None` until the first cycle of a recording).
    holder: Option<Option<u64>>,
}

/// Samples a recording goes on for after a stop or the end of a run, s.
pub(crate) const TAIL_S: f64 = 1.0;

impl Feed {
    /// Starts feeding `sender` (a new recording), or, with `None`, lets the recording end at
    /// `time_s` or [`TAIL_S`] after the last stop or run end, whichever is later. The queue it
    /// let go of, if any, is the caller's to free.
    pub fn set(&mut self, sender: Option<SyncSender<Record>>, time_s: f64) -> Option<SyncSender<Record>> {
        match sender {
            Some(sender) => {
                let fresh = Self { sender: Some(sender), last_end_s: self.last_end_s, ..Self::default() };
                std::mem::replace(self, fresh).sender
            }
            None => {
                self.end_at_s = Some(self.last_end_s.map_or(time_s, |t| (t + TAIL_S).max(time_s)));
                None
            }
        }
    }

    pub fn record(&mut self, record: Record) {
        if let Record::Event(e) = &record
            && matches!(e.event, Event::Stopped { .. } | Event::RunFinished { .. } | Event::SelfTestFinished { .. })
        {
            self.last_end_s = Some(e.time_s);
        }
        if let Some(sender) = &self.sender
            && sender.try_send(record).is_err()
        {
            self.dropped += 1;
        }
    }

    /// Records the cycle's live lock `holder` if it changed (or the recording just began), with
    /// the heartbeat's age read before the holder (so a take in between cannot make a lapse
    /// look like a release).
    pub fn watch_lock(&mut self, at: (u64, f64, u64), holder: Option<u64>, heartbeat_age_ms: f64, lock: &LockWord) {
        if self.sender.is_none() {
            return;
        }
        let change = match self.holder {
            None => Some("held"),
            Some(from) => LockChange::between(from, holder, heartbeat_age_ms > lock.timeout_ms()),
        };
        let Some(change) = change else { return };
        let (cycle, time_s, unix_time_ns) = at;
        let from = self.holder.flatten();
        self.holder = Some(holder);
        self.record(Record::Lock(LockChange {
            cycle,
            time_s,
            unix_time_ns,
            change,
            from,
            to: holder,
            heartbeat_age_ms,
        }));
    }

    /// The end of the cycle at `time_s`: a recording whose end came lets go of its queue (the
    /// caller's to free).
    pub fn end_cycle(&mut self, time_s: f64) -> Option<SyncSender<Record>> {
        if self.end_at_s.is_some_and(|t| time_s >= t) {
            self.end_at_s = None;
            return self.sender.take();
        }
        None
    }

    pub fn dropped(&self) -> u64 {
        self.dropped
    }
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
    pub locks: u64,
    /// ROS 2 `JointState` messages (0 without [`RecordOptions::ros`]).
    pub joint_states: u64,
    pub attachments: u64,
}

/// A recording's channels. Another one (the lifecycle's states, say) is a variant here, its
/// row in [`Channel::spec`], and the [`Record`] that [`Writer::take`] routes to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Channel {
    State,
    Command,
    Mode,
    Fault,
    Event,
    Lock,
    JointStates,
}

/// A channel's topic and schema.
struct Spec {
    topic: &'static str,
    schema_name: &'static str,
    schema_encoding: &'static str,
    schema: &'static str,
    message_encoding: &'static str,
}

impl Channel {
    const ALL: [Channel; 7] = [
        Channel::State,
        Channel::Command,
        Channel::Mode,
        Channel::Fault,
        Channel::Event,
        Channel::Lock,
        Channel::JointStates,
    ];

    fn spec(self) -> Spec {
        let json = |topic, schema_name, schema| Spec {
            topic,
            schema_name,
            schema_encoding: "jsonschema",
            schema,
            message_encoding: "json",
        };
        match self {
            Channel::State => json("/cmk/state", "trajeto.cmk.State", STATE_SCHEMA),
            Channel::Command => json("/cmk/command", "trajeto.cmk.Command", COMMAND_SCHEMA),
            Channel::Mode => json("/cmk/mode", "trajeto.cmk.ModeChange", EVENT_SCHEMA),
            Channel::Fault => json("/cmk/fault", "trajeto.cmk.Fault", EVENT_SCHEMA),
            Channel::Event => json("/cmk/event", "trajeto.cmk.Event", EVENT_SCHEMA),
            Channel::Lock => json("/cmk/lock", "trajeto.cmk.LockChange", LOCK_SCHEMA),
            Channel::JointStates => Spec {
                topic: "/joint_states",
                schema_name: ros::SCHEMA_NAME,
                schema_encoding: "ros2msg",
                schema: ros::SCHEMA,
                message_encoding: "cdr",
            },
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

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
    "link_fault": {"type": ["object", "null"], "description": "why this cycle's read failed"},
    "measured": {"type": "boolean", "description": "this cycle read a fresh, valid sample; when false (a held cycle: a late or lost answer, or a failed read) every measured field is null"},
    "late_cycles": {"type": "integer", "description": "cycles so far without a fresh sample (outputs held) or whose period exceeded 1.5 × the nominal one"},
    "missed_cycles": {"type": "integer", "description": "cycles that never ran so far: the deadlines long periods passed without a cycle"},
    "max_period_ms": {"type": "number", "description": "the longest period so far"},
    "sample_age_ms": {"type": "number", "description": "age of the last valid sample at the cycle's start, from its request"},
    "slave_deg": {"type": ["array", "null"], "items": {"type": "number"}, "minItems": 6, "maxItems": 6},
    "master_deg": {"type": ["array", "null"], "items": {"type": "number"}, "minItems": 6, "maxItems": 6},
    "gripper_percent": {"type": ["number", "null"]},
    "rotation_deg": {"type": ["number", "null"]},
    "tcp": {"type": ["array", "null"], "items": {"type": "number"}, "minItems": 6, "maxItems": 6, "description": "x y z mm, psi theta phi deg"},
    "demand": {
      "type": ["object", "null"],
      "description": "what the mode asked for, before the safety layer (null: no mode was asked, the arm was stopped or not read)",
      "properties": {
        "drive": {"enum": ["off", "master", "computer", "loopback"]},
        "reference_deg": {"type": "array", "items": {"type": "number"}, "minItems": 6, "maxItems": 6},
        "gripper_percent": {"type": "number"},
        "rotation_rate_deg_s": {"type": "number"},
        "outputs": {"type": "object"}
      }
    },
    "reference_deg": {"type": "array", "items": {"type": "number"}, "minItems": 6, "maxItems": 6, "description": "the references the safety layer let through"},
    "tracking_error_deg": {"type": ["array", "null"], "items": {"type": "number"}, "minItems": 6, "maxItems": 6},
    "analog_in_v": {"type": ["array", "null"], "items": {"type": "number"}, "minItems": 16, "maxItems": 16},
    "analog_out_v": {"type": "array", "items": {"type": "number"}, "minItems": 8, "maxItems": 8},
    "digital_in": {"type": ["integer", "null"]},
    "digital_out": {"type": "integer"},
    "status": {"type": "object", "properties": {"mode": {"type": "string"}}},
    "lock_holder": {"type": ["integer", "null"]},
    "stop": {"type": ["object", "null"]},
    "lifecycle": {"enum": ["unconfigured", "inactive", "active", "error"], "description": "the loop's lifecycle state, as ros2_control names a hardware component's"},
    "dropped_records": {"type": "integer"},
    "dropped_events": {"type": "integer"}
  },
  "required": ["cycle", "time_s", "measured", "slave_deg", "reference_deg", "demand", "status"]
}"#;

const COMMAND_SCHEMA: &str = r#"{
  "$schema": "http://json-schema.org/draft-07/schema#",
  "title": "A command the supervisor received",
  "type": "object",
  "properties": {
    "unix_time_ns": {"type": "integer", "description": "when it was received (the log time may be a cycle later)"},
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

const LOCK_SCHEMA: &str = r#"{
  "$schema": "http://json-schema.org/draft-07/schema#",
  "title": "A change of the control lock's live holder",
  "type": "object",
  "properties": {
    "cycle": {"type": "integer"},
    "time_s": {"type": "number"},
    "unix_time_ns": {"type": "integer"},
    "change": {"enum": ["held", "taken", "handed_over", "released", "lapsed"], "description": "held: the holder when the recording began; lapsed: its heartbeat older than the timeout"},
    "from": {"type": ["integer", "null"]},
    "to": {"type": ["integer", "null"]},
    "heartbeat_age_ms": {"type": "number"}
  },
  "required": ["change", "from", "to"]
}"#;

/// The state's fields that are measurements: null in a cycle that read no valid sample.
const MEASURED_FIELDS: [&str; 8] = [
    "slave_deg",
    "master_deg",
    "gripper_percent",
    "rotation_deg",
    "tcp",
    "tracking_error_deg",
    "analog_in_v",
    "digital_in",
];

/// What a recording is of, for its metadata and its ROS channel.
#[derive(Debug, Clone)]
pub(crate) struct Context {
    pub robot: String,
    pub joint_names: Vec<String>,
    pub rate_hz: f64,
    pub clock: Clock,
}

/// A recording under way.
#[derive(Debug)]
pub(crate) struct Recorder {
    sender: SyncSender<Record>,
    thread: JoinHandle<()>,
    /// The recorder thread's result, once it closed the file.
    done: Receiver<Result<RecordingSummary, ControlError>>,
}

/// The `.part` file a recording is written to.
fn partial(path: &Path) -> PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(".part");
    path.with_file_name(name)
}

impl Recorder {
    /// Opens `path` (through its `.part` file, sealed at once) and starts the recorder thread.
    pub fn start(path: &Path, options: RecordOptions, context: Context) -> Result<Self, ControlError> {
        let fail = |source| ControlError::Recording { path: path.to_path_buf(), source };
        let part = partial(path);
        let file = File::create(&part).map_err(|e| trajeto_io::FileError::write(&part, e))?;
        let write_options = mcap::WriteOptions::new()
            .profile(if options.ros { "ros2" } else { "" })
            .library(concat!("trajeto ", env!("CARGO_PKG_VERSION")))
            // Each chunk is held in memory and written whole when the file is sealed.
            .disable_seeking(true);
        let mut mcap = write_options.create(SealedFile::new(file)).map_err(fail)?;
        let mut ids = [None; Channel::ALL.len()];
        for channel in Channel::ALL.into_iter().filter(|c| options.ros || *c != Channel::JointStates) {
            let spec = channel.spec();
            let schema =
                mcap.add_schema(spec.schema_name, spec.schema_encoding, spec.schema.as_bytes()).map_err(fail)?;
            ids[channel.index()] =
                Some(mcap.add_channel(schema, spec.topic, spec.message_encoding, &BTreeMap::new()).map_err(fail)?);
        }
        let metadata = BTreeMap::from([
            ("robot".to_string(), context.robot.clone()),
            ("rate_hz".to_string(), context.rate_hz.to_string()),
            ("clock".to_string(), "log_time: the loop's monotonic clock as Unix time, ns".to_string()),
            ("clock_epoch_unix_ns".to_string(), context.clock.unix_ns(0.0).to_string()),
            (
                "crash".to_string(),
                format!("sealed every {} ms: a crash loses at most that and the queue", SEAL_PERIOD.as_millis()),
            ),
        ]);
        mcap.write_metadata(&mcap::records::Metadata { name: "trajeto.recording".into(), metadata }).map_err(fail)?;
        mcap.flush().map_err(fail)?;
        let joint_states = options.ros.then(|| JointStates::new(context.joint_names));
        let writer = Writer {
            mcap,
            ids,
            counts: [0; Channel::ALL.len()],
            attachments: 0,
            last_log_ns: 0,
            held: VecDeque::new(),
            joint_states,
        };
        let (sender, records) = sync_channel(QUEUE);
        let (result, done) = sync_channel(1);
        let target = path.to_path_buf();
        let thread = std::thread::Builder::new()
            .name("trajeto-recorder".into())
            .spawn(move || {
                let _ = result.send(writer.run(records, &part, target));
            })
            .map_err(ControlError::Thread)?;
        Ok(Self { sender, thread, done })
    }

    pub fn sender(&self) -> SyncSender<Record> {
        self.sender.clone()
    }

    /// Waits for every sender to be gone (the loop's, after its tail, included) and the file
    /// closed, calling `meanwhile` every [`FINISH_POLL`] (the caller's heartbeat).
    pub fn finish(self, meanwhile: impl Fn()) -> Result<RecordingSummary, ControlError> {
        drop(self.sender);
        let result = loop {
            match self.done.recv_timeout(FINISH_POLL) {
                Ok(result) => break result,
                Err(RecvTimeoutError::Timeout) => meanwhile(),
                Err(RecvTimeoutError::Disconnected) => break Err(ControlError::NotRunning),
            }
        };
        let _ = self.thread.join();
        result
    }
}

/// The recorder thread's side.
struct Writer {
    mcap: mcap::Writer<SealedFile>,
    ids: [Option<u16>; Channel::ALL.len()],
    counts: [u64; Channel::ALL.len()],
    attachments: u64,
    /// The last message's log time: the next one is logged no earlier.
    last_log_ns: u64,
    /// Commands stamped after the last state, waiting for a state at least as late.
    held: VecDeque<(u64, Vec<u8>)>,
    joint_states: Option<JointStates>,
}

impl Writer {
    fn run(
        mut self,
        records: Receiver<Record>,
        part: &Path,
        target: PathBuf,
    ) -> Result<RecordingSummary, ControlError> {
        let fail = |source| ControlError::Recording { path: target.clone(), source };
        let mut seal_at = Instant::now() + SEAL_PERIOD;
        loop {
            match records.recv_timeout(seal_at.saturating_duration_since(Instant::now())) {
                Ok(record) => self.take(record).map_err(fail)?,
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => break,
            }
            if Instant::now() >= seal_at {
                self.mcap.flush().map_err(fail)?;
                seal_at = Instant::now() + SEAL_PERIOD;
            }
        }
        self.release(u64::MAX).map_err(fail)?;
        self.mcap.finish().map_err(fail)?;
        let file = self.mcap.into_inner().close().map_err(|e| trajeto_io::FileError::write(part, e))?;
        drop(file);
        std::fs::rename(part, &target).map_err(|e| trajeto_io::FileError::write(&target, e))?;
        let count = |c: Channel| self.counts[c.index()];
        Ok(RecordingSummary {
            path: target,
            states: count(Channel::State),
            commands: count(Channel::Command),
            modes: count(Channel::Mode),
            faults: count(Channel::Fault),
            events: count(Channel::Event),
            locks: count(Channel::Lock),
            joint_states: count(Channel::JointStates),
            attachments: self.attachments,
        })
    }

    fn take(&mut self, record: Record) -> Result<(), mcap::McapError> {
        match record {
            Record::State { snapshot, demand } => {
                let log_ns = snapshot.unix_time_ns;
                self.release(log_ns)?;
                self.write(Channel::State, log_ns, &state_message(&snapshot, demand))?;
                if let Some(data) = self.joint_states.as_mut().and_then(|j| j.encode(&snapshot)) {
                    self.write(Channel::JointStates, log_ns, &data)?;
                }
            }
            Record::Event(e) => {
                let channel = match e.event {
                    Event::ModeChanged { .. } => Channel::Mode,
                    Event::Stopped { .. } | Event::Refused { .. } => Channel::Fault,
                    _ => Channel::Event,
                };
                self.write(channel, e.unix_time_ns, &json_bytes(&e))?;
            }
            Record::Lock(change) => self.write(Channel::Lock, change.unix_time_ns, &json_bytes(&change))?,
            Record::Command { unix_time_ns, command } => {
                let data = json_bytes(&json!({
                    "unix_time_ns": unix_time_ns,
                    "command": command["command"],
                    "operator": command["operator"],
                    "detail": command["detail"],
                }));
                match unix_time_ns <= self.last_log_ns {
                    true => self.write(Channel::Command, unix_time_ns, &data)?,
                    false => self.held.push_back((unix_time_ns, data)),
                }
            }
            Record::Attachment { unix_time_ns, name, value } => {
                let attachment = mcap::Attachment {
                    log_time: unix_time_ns,
                    create_time: unix_time_ns,
                    name: format!("{name}.json"),
                    media_type: "application/json".into(),
                    data: json_bytes(&value).into(),
                };
                self.mcap.attach(&attachment)?;
                self.attachments += 1;
            }
        }
        Ok(())
    }

    /// Writes the held commands stamped at `log_ns` or before.
    fn release(&mut self, log_ns: u64) -> Result<(), mcap::McapError> {
        while let Some((t, _)) = self.held.front()
            && *t <= log_ns
        {
            let Some((t, data)) = self.held.pop_front() else { break };
            self.write(Channel::Command, t, &data)?;
        }
        Ok(())
    }

    /// One message, published at `publish_ns` and logged then or, if a later one is in the
    /// file already, at that one's time.
    fn write(&mut self, channel: Channel, publish_ns: u64, data: &[u8]) -> Result<(), mcap::McapError> {
        let Some(channel_id) = self.ids[channel.index()] else { return Ok(()) };
        let log_time = publish_ns.max(self.last_log_ns);
        let count = &mut self.counts[channel.index()];
        let header = MessageHeader { channel_id, sequence: *count as u32, log_time, publish_time: publish_ns };
        self.mcap.write_to_known_channel(&header, data)?;
        *count += 1;
        self.last_log_ns = log_time;
        Ok(())
    }
}

fn json_bytes(value: &impl Serialize) -> Vec<u8> {
    // The recorded types serialise to JSON without fail (no maps with non-string keys).
    serde_json::to_vec(value).unwrap_or_default()
}

/// The state channel's message: the snapshot and the mode's demand.
#[derive(Serialize)]
struct StateMessage<'a> {
    #[serde(flatten)]
    snapshot: &'a Snapshot,
    demand: Option<Demand>,
}

/// What a mode asked of the safety layer ([`Drive`]), as the recording has it.
#[derive(Serialize)]
#[serde(tag = "drive", rename_all = "snake_case")]
enum Demand {
    Off,
    Master,
    Computer { reference_deg: [f64; DOF], gripper_percent: f64, rotation_rate_deg_s: f64 },
    Loopback { outputs: OutputImage },
}

impl From<Drive> for Demand {
    fn from(drive: Drive) -> Self {
        match drive {
            Drive::Off => Demand::Off,
            Drive::Master => Demand::Master,
            Drive::Computer { reference_deg, gripper_percent, rotation_rate_deg_s } => {
                Demand::Computer { reference_deg, gripper_percent, rotation_rate_deg_s }
            }
            Drive::Loopback(outputs) => Demand::Loopback { outputs },
        }
    }
}

/// The state channel's message, its measurements null when the cycle read none.
fn state_message(snapshot: &Snapshot, demand: Option<Drive>) -> Vec<u8> {
    let message = StateMessage { snapshot, demand: demand.map(Demand::from) };
    if snapshot.measured {
        return json_bytes(&message);
    }
    // Rare (a failed read): through a JSON value, whose fields can be replaced.
    let Ok(Value::Object(mut state)) = serde_json::to_value(&message) else { return Vec::new() };
    for field in MEASURED_FIELDS {
        state.insert(field.into(), Value::Null);
    }
    json_bytes(&state)
}
