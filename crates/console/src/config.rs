//! What the console is started with.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

use trajeto_control::Realtime;

use crate::token::Token;

/// The server's settings; the command line fills them from its flags.
#[derive(Debug, Clone)]
pub struct Config {
    /// Where to listen. Default 127.0.0.1:8080; port 0 takes any free port.
    pub bind: SocketAddr,
    /// Every file the console reads or writes is inside it (default the current directory).
    pub root: PathBuf,
    /// Files to open at start, relative to the root or absolute inside it. The first
    /// trajectory among them is what a new Simula tab shows; without one, the built-in demo.
    pub open: Vec<PathBuf>,
    /// The robot, for trajectories whose header names none.
    pub robot: Option<String>,
    /// A URDF robot's last link, for that robot (see `trajeto_app::Given::tip`).
    pub tip: Option<String>,
    /// A cell to use instead of the one a trajectory's header names.
    pub cell: Option<PathBuf>,
    pub token: Token,
    pub limits: ServerLimits,
    /// The supervisor behind the CMK pages; none: the console has no CMK pages.
    pub cmk: Option<CmkConfig>,
}

/// Where the supervisor's I/O is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IoLink {
    /// A virtual Kraft rig started in process on a free loopback port, reached through the
    /// real Modbus TCP driver like any device (the demo, and what `trajeto serve` runs
    /// without `--io`).
    VirtualRig,
    /// A remote I/O module or an external rig (`trajeto rig`).
    Modbus(SocketAddr),
}

/// The supervisor of the CMK pages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CmkConfig {
    pub io: IoLink,
    /// The link budget: the longest the arm moves on a stale sample (a late or lost answer
    /// holds the outputs last approved; none valid for this long stops the arm). Default
    /// 100 ms, as `trajeto run`'s.
    pub request_timeout: Duration,
    /// The lock holder's page beats every half second; without a beat for this long the lock
    /// lapses and an arm the computer drives stops. Default 3 s.
    pub heartbeat_timeout: Duration,
    /// The control loop's rate, Hz. Default 100.
    pub rate_hz: f64,
    /// Most operators registered at once. Default 1,024: above the connection cap
    /// ([`ServerLimits::max_connections`]), so the pages' WebSockets alone never fill the table;
    /// a full table forgets its longest idle operator with no page and no lock.
    pub max_operators: usize,
    /// An operator no page's WebSocket names is forgotten this long after its last request (or
    /// its page's socket closing). Default 30 s: a page that reloads or reconnects keeps its
    /// operator, a client without a page stays while it sends anything.
    pub operator_lease: Duration,
    /// The control loop's scheduling (default: none asked).
    pub realtime: Realtime,
    /// The pages' MCAP recordings also carry the joints as ROS 2 `/joint_states`. Default off.
    pub ros: bool,
    /// The busy wait that ends each control period, µs (`ControllerConfig::spin_us`). Default 0.
    pub spin_us: u64,
}

impl CmkConfig {
    /// The defaults, on `io`.
    pub fn new(io: IoLink) -> Self {
        Self {
            io,
            request_timeout: Duration::from_millis(100),
            heartbeat_timeout: Duration::from_secs(3),
            rate_hz: 100.0,
            max_operators: 1024,
            operator_lease: Duration::from_secs(30),
            realtime: Realtime::default(),
            ros: false,
            spin_us: 0,
        }
    }
}

/// Bounds at the edge of the server.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServerLimits {
    /// Largest request body, bytes. Default 8 MiB (a cell or task edited in the page).
    pub max_body_bytes: usize,
    /// Longest a request may take. Default 120 s (a plan answers when it is done).
    pub request_time: Duration,
    /// Longest a plan or a check may run. Default 100 s, inside the request's time.
    pub job_time: Duration,
    /// Most tabs with a session at once. Default 64.
    pub max_sessions: usize,
    /// A session with no page connected is dropped after this long. Default 30 min.
    pub session_idle: Duration,
    /// Most HTTP connections at once (WebSockets included); fewer when the process's limit
    /// on open files leaves less beside the 256 descriptors kept for the rest (the in-process
    /// rig and its link, files). While all are taken the server accepts nothing. Default 512
    /// (a tab holds a few: its requests and its WebSocket).
    pub max_connections: usize,
    /// A connection that sends no whole request head within this long of connecting (or of
    /// its last answer) is closed. Default 10 s.
    pub header_read_timeout: Duration,
}

impl Default for ServerLimits {
    fn default() -> Self {
        Self {
            max_body_bytes: 8 << 20,
            request_time: Duration::from_secs(120),
            job_time: Duration::from_secs(100),
            max_sessions: 64,
            session_idle: Duration::from_secs(30 * 60),
            max_connections: 512,
            header_read_timeout: Duration::from_secs(10),
        }
    }
}

impl Config {
    /// The defaults of `trajeto serve`, with `token` (and no supervisor: the command line
    /// adds one).
    pub fn new(token: Token) -> Self {
        Self {
            bind: SocketAddr::from(([127, 0, 0, 1], 8080)),
            root: PathBuf::from("."),
            open: Vec::new(),
            robot: None,
            tip: None,
            cell: None,
            token,
            limits: ServerLimits::default(),
            cmk: None,
        }
    }

    /// True when the address listens beyond this machine (0.0.0.0, ::, or a public address).
    pub fn reachable_from_network(&self) -> bool {
        !self.bind.ip().is_loopback()
    }
}
