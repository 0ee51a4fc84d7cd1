//! ww-net: how every node joins the Zenoh network.
//!
//! One argument set for all nodes (`--connect`, `--listen`, `--mode`, `--prefix`,
//! `--zenoh-config`), the session configuration built from it, and small helpers for the JSON
//! payloads apps read. Defaults make a bare command work on one machine: connect to the router
//! on `tcp/127.0.0.1:7447`, listen only on loopback, no multicast scouting.

use std::path::PathBuf;

use serde::Serialize;
use thiserror::Error;
use ww_model::keys::{DEFAULT_PREFIX, KeyError, Keys};
use zenoh::Session;
use zenoh::bytes::Encoding;

/// Where nodes find the router by default.
pub const DEFAULT_ROUTER: &str = "tcp/127.0.0.1:7447";

/// Why a node could not join.
#[derive(Debug, Error)]
pub enum NetError {
    /// A configuration value was refused by Zenoh.
    #[error("zenoh configuration {key} = {value}: {message}")]
    Config {
        /// The key.
        key: String,
        /// The value.
        value: String,
        /// What Zenoh said.
        message: String,
    },
    /// The `--zenoh-config` file could not be used.
    #[error("zenoh configuration file {path}: {message}")]
    ConfigFile {
        /// The file.
        path: PathBuf,
        /// What Zenoh said.
        message: String,
    },
    /// The session could not be opened.
    #[error("cannot open a zenoh session (connect {endpoints}): {message}; is `ww router` running?")]
    Open {
        /// The endpoints tried.
        endpoints: String,
        /// What Zenoh said.
        message: String,
    },
    /// The prefix is unusable.
    #[error(transparent)]
    Prefix(#[from] KeyError),
    /// A put failed.
    #[error("cannot publish on {key}: {message}")]
    Put {
        /// The key.
        key: String,
        /// What Zenoh said.
        message: String,
    },
}

/// Zenoh session mode of a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    /// Client: everything through the router (the default). The booth is a star around its
    /// router: nodes on other PCs need not reach each other, and the router's access control
    /// sees every message. Reconnects when the router comes back.
    Client,
    /// Peer: also opens direct links to the other peers it learns of (they must be reachable:
    /// `--listen` on an address the others can reach), bypassing the router.
    Peer,
}

impl Mode {
    /// Zenoh's name for it.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Peer => "peer",
            Mode::Client => "client",
        }
    }
}

/// The arguments every node takes.
#[derive(Debug, Clone, clap::Args)]
pub struct ZenohArgs {
    /// Zenoh endpoint to connect to (repeatable) [default: tcp/127.0.0.1:7447].
    #[arg(long = "connect", value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// Endpoint to listen on (repeatable) [default for peers: tcp/127.0.0.1:0].
    #[arg(long = "listen", value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Session mode [default: the --zenoh-config file's, else client].
    #[arg(long, value_enum)]
    pub mode: Option<Mode>,
    /// Key-expression prefix of every resource.
    #[arg(long, default_value = DEFAULT_PREFIX)]
    pub prefix: String,
    /// A Zenoh JSON5 configuration to start from (credentials, TLS); the flags above override it.
    #[arg(long = "zenoh-config", value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// The CA certificate (PEM) that signed the router's TLS certificate, for `tls/...` endpoints.
    #[arg(long = "tls-ca", value_name = "FILE")]
    pub tls_ca: Option<PathBuf>,
}

impl Default for ZenohArgs {
    fn default() -> Self {
        Self {
            connect: Vec::new(),
            listen: Vec::new(),
            mode: None,
            prefix: DEFAULT_PREFIX.to_owned(),
            zenoh_config: None,
            tls_ca: None,
        }
    }
}

impl ZenohArgs {
    /// Arguments that connect to `endpoint` (tests, child processes).
    pub fn connecting_to(endpoint: &str) -> Self {
        Self { connect: vec![endpoint.to_owned()], ..Self::default() }
    }

    /// The endpoints to connect to.
    pub fn endpoints(&self) -> Vec<String> {
        if self.connect.is_empty() { vec![DEFAULT_ROUTER.to_owned()] } else { self.connect.clone() }
    }

    /// The key expressions under `--prefix`.
    pub fn keys(&self) -> Result<Keys, NetError> {
        Ok(Keys::new(&self.prefix)?)
    }

    /// The session configuration.
    pub fn zenoh_config(&self) -> Result<zenoh::Config, NetError> {
        let mut config = match &self.zenoh_config {
            Some(path) => zenoh::Config::from_file(path)
                .map_err(|e| NetError::ConfigFile { path: path.clone(), message: e.to_string() })?,
            None => zenoh::Config::default(),
        };
        // A configuration file's mode and endpoints stand unless a flag says otherwise: a secure
        // deployment's files make every node a client, so nothing bypasses the router's access
        // control over a direct peer link.
        let from_file = self.zenoh_config.is_some();
        let file_mode = if from_file { *config.mode() } else { None };
        // Set in the file: different from Zenoh's default (a per-mode map for listen).
        let default = zenoh::Config::default();
        let set_in_file = |key: &str| from_file && config.get_json(key).ok() != default.get_json(key).ok();
        let (file_connects, file_listens) = (set_in_file("connect/endpoints"), set_in_file("listen/endpoints"));
        let file_retry = set_in_file("connect/retry");
        let mode = self.mode.unwrap_or(match file_mode {
            Some(zenoh::config::WhatAmI::Peer) => Mode::Peer,
            _ => Mode::Client,
        });
        set(&mut config, "mode", &json(mode.name()))?;
        if !self.connect.is_empty() || !file_connects {
            set(&mut config, "connect/endpoints", &json(&self.endpoints()))?;
        }
        let listen = if self.listen.is_empty() && mode == Mode::Peer && !file_listens {
            vec!["tcp/127.0.0.1:0".to_owned()]
        } else {
            self.listen.clone()
        };
        if !listen.is_empty() {
            set(&mut config, "listen/endpoints", &json(&listen))?;
        }
        if !file_retry {
            // Back on the router within a second of its return (Zenoh's default backs off to 4 s).
            set(
                &mut config,
                "connect/retry",
                r#"{ period_init_ms: 250, period_max_ms: 1000, period_increase_factor: 2 }"#,
            )?;
        }
        if let Some(ca) = &self.tls_ca {
            if !ca.is_file() {
                return Err(NetError::ConfigFile { path: ca.clone(), message: "--tls-ca: no such file".into() });
            }
            set(&mut config, "transport/link/tls/root_ca_certificate", &json(&ca.to_string_lossy()))?;
        }
        set(&mut config, "scouting/multicast/enabled", "false")?;
        Ok(config)
    }

    /// Opens the session.
    pub async fn open(&self) -> Result<Session, NetError> {
        let config = self.zenoh_config()?;
        zenoh::open(config)
            .await
            .map_err(|e| NetError::Open { endpoints: self.endpoints().join(", "), message: e.to_string() })
    }
}

fn json<T: Serialize + ?Sized>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_default()
}

fn set(config: &mut zenoh::Config, key: &str, value: &str) -> Result<(), NetError> {
    config.insert_json5(key, value).map_err(|e| NetError::Config {
        key: key.to_owned(),
        value: value.to_owned(),
        message: e.to_string(),
    })
}

/// Publishes a value as JSON with Zenoh's JSON encoding (what apps in any language read).
pub async fn put_json<T: Serialize>(session: &Session, key: &str, value: &T) -> Result<(), NetError> {
    let body = serde_json::to_vec(value).map_err(|e| NetError::Put { key: key.to_owned(), message: e.to_string() })?;
    session
        .put(key, body)
        .encoding(Encoding::APPLICATION_JSON)
        .await
        .map_err(|e| NetError::Put { key: key.to_owned(), message: e.to_string() })
}

/// The multi-threaded runtime every node runs on (Zenoh does not support the current-thread
/// scheduler).
pub fn runtime() -> std::io::Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build()
}

/// A flag that turns true on Ctrl-C or SIGTERM, for nodes with a blocking main loop.
pub fn stop_on_signal() -> std::sync::Arc<std::sync::atomic::AtomicBool> {
    use std::sync::atomic::{AtomicBool, Ordering};
    let stop = std::sync::Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let spawned = std::thread::Builder::new().name("ww-signals".into()).spawn(move || {
        let Ok(rt) = tokio::runtime::Builder::new_current_thread().enable_all().build() else { return };
        rt.block_on(async {
            wait_for_signal().await;
            flag.store(true, Ordering::Relaxed);
        });
    });
    if spawned.is_err() {
        eprintln!("warning: no signal handler thread; stop with kill -9");
    }
    stop
}

/// Set by a supervising process (`ww demo`) on its children: a child stops when its standard
/// input closes, so it stops when the supervisor closes the pipe and also when the supervisor
/// dies, however it dies (no orphans).
pub const STOP_ON_STDIN_EOF: &str = "WW_STOP_ON_STDIN_EOF";

/// Resolves when standard input reaches its end, if [`STOP_ON_STDIN_EOF`] is set; never
/// otherwise.
async fn stdin_closed() {
    if std::env::var_os(STOP_ON_STDIN_EOF).is_none() {
        return std::future::pending().await;
    }
    let _ = tokio::task::spawn_blocking(|| std::io::copy(&mut std::io::stdin().lock(), &mut std::io::sink())).await;
}

/// Resolves on Ctrl-C or SIGTERM (or the supervisor's pipe closing, see [`STOP_ON_STDIN_EOF`]).
pub async fn wait_for_signal() {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{SignalKind, signal};
        match signal(SignalKind::terminate()) {
            Ok(mut term) => {
                tokio::select! {
                    _ = tokio::signal::ctrl_c() => {}
                    _ = term.recv() => {}
                    _ = stdin_closed() => {}
                }
            }
            Err(_) => {
                let _ = tokio::signal::ctrl_c().await;
            }
        }
    }
    #[cfg(not(unix))]
    {
        let _ = tokio::signal::ctrl_c().await;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_config_connects_to_the_local_router_without_multicast() {
        let c = ZenohArgs::default().zenoh_config().unwrap();
        assert_eq!(c.get_json("mode").unwrap(), "\"client\"");
        assert_eq!(c.get_json("connect/endpoints").unwrap(), "[\"tcp/127.0.0.1:7447\"]");
        let untouched = zenoh::Config::default().get_json("listen/endpoints").unwrap();
        assert_eq!(
            c.get_json("listen/endpoints").unwrap(),
            untouched,
            "Zenoh's per-mode map: a client listens nowhere"
        );
        assert_eq!(c.get_json("scouting/multicast/enabled").unwrap(), "false");
        let retry = c.get_json("connect/retry").unwrap();
        assert!(retry.contains("\"period_max_ms\":1000"), "{retry}");
        let peer = ZenohArgs { mode: Some(Mode::Peer), ..ZenohArgs::default() }.zenoh_config().unwrap();
        assert_eq!(peer.get_json("listen/endpoints").unwrap(), "[\"tcp/127.0.0.1:0\"]", "a peer on loopback");
    }

    #[test]
    fn a_config_files_mode_and_endpoints_stand_unless_a_flag_overrides_them() {
        let dir = std::env::temp_dir().join(format!("ww-net-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("peer.json5");
        std::fs::write(
            &file,
            r#"{ mode: "peer", connect: { endpoints: ["tls/booth.example:7447"] }, listen: { endpoints: ["tcp/10.0.0.5:7448"] } }"#,
        )
        .unwrap();
        let from_file = ZenohArgs { zenoh_config: Some(file.clone()), ..ZenohArgs::default() };
        let c = from_file.zenoh_config().unwrap();
        assert_eq!(c.get_json("mode").unwrap(), "\"peer\"");
        assert_eq!(c.get_json("connect/endpoints").unwrap(), "[\"tls/booth.example:7447\"]");
        assert_eq!(c.get_json("listen/endpoints").unwrap(), "[\"tcp/10.0.0.5:7448\"]");
        let overridden = ZenohArgs {
            mode: Some(Mode::Client),
            connect: vec!["tcp/10.0.0.1:7447".into()],
            zenoh_config: Some(file),
            ..ZenohArgs::default()
        };
        let c = overridden.zenoh_config().unwrap();
        assert_eq!(c.get_json("mode").unwrap(), "\"client\"");
        assert_eq!(c.get_json("connect/endpoints").unwrap(), "[\"tcp/10.0.0.1:7447\"]");
        // A file that sets neither mode nor endpoints: as without a file.
        let bare = dir.join("bare.json5");
        std::fs::write(&bare, "{ transport: { auth: { usrpwd: { user: \"u\", password: \"p\" } } } }").unwrap();
        let c = ZenohArgs { zenoh_config: Some(bare), ..ZenohArgs::default() }.zenoh_config().unwrap();
        assert_eq!(c.get_json("mode").unwrap(), "\"client\"");
        assert_eq!(c.get_json("connect/endpoints").unwrap(), "[\"tcp/127.0.0.1:7447\"]");
        assert_eq!(c.get_json("transport/auth/usrpwd/user").unwrap(), "\"u\"");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn bad_endpoint_and_prefix_are_reported() {
        let a = ZenohArgs { connect: vec!["nonsense".into()], ..ZenohArgs::default() };
        assert!(matches!(a.zenoh_config(), Err(NetError::Config { .. })), "{:?}", a.zenoh_config().err());
        let a = ZenohArgs { prefix: "ww/*".into(), ..ZenohArgs::default() };
        assert!(a.keys().is_err());
        let a = ZenohArgs { zenoh_config: Some("/nonexistent.json5".into()), ..ZenohArgs::default() };
        assert!(a.zenoh_config().unwrap_err().to_string().contains("/nonexistent.json5"));
    }
}
