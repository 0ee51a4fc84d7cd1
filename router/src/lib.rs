//! ww-router: Zenoh in router mode with the REST (HTTP, server-sent events) and remote-api
//! (websocket, for zenoh-ts) plugins linked statically, so one binary is the whole router and
//! plugin versions always match the router's.

use std::path::{Path, PathBuf};

use thiserror::Error;
use zenoh::config::WhatAmI;
use zenoh::internal::plugins::PluginsManager;
use zenoh::internal::runtime::RuntimeBuilder;

/// Why the router could not run.
#[derive(Debug, Error)]
pub enum RouterError {
    /// The configuration file is unusable.
    #[error("router configuration {path}: {message}")]
    Config {
        /// The file.
        path: PathBuf,
        /// What Zenoh said.
        message: String,
    },
    /// An override was refused.
    #[error("router configuration {key} = {value}: {message}")]
    Override {
        /// The key.
        key: String,
        /// The value.
        value: String,
        /// What Zenoh said.
        message: String,
    },
    /// A plugin's address cannot be bound (checked before Zenoh starts: its plugin loader
    /// panics when a required plugin fails to start).
    #[error("cannot serve the {plugin} on {addr} ({hint})")]
    PluginAddress {
        /// Which plugin.
        plugin: &'static str,
        /// The address it would listen on.
        addr: String,
        /// What to do about it.
        hint: String,
        /// Why the address could not be bound.
        #[source]
        source: std::io::Error,
    },
    /// The runtime failed to start (a listen endpoint in use, a plugin failing).
    #[error("cannot start the router: {message}")]
    Start {
        /// What Zenoh said.
        message: String,
    },
}

/// Overrides of the configuration file from the command line.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// Replace the listen endpoints.
    pub listen: Vec<String>,
    /// Replace the REST plugin's address (`127.0.0.1:8000`).
    pub rest: Option<String>,
    /// Replace the remote-api plugin's websocket address.
    pub websocket: Option<String>,
    /// The TLS listener's certificate and private key (PEM files), for `tls/...` endpoints.
    pub tls: Option<TlsFiles>,
}

/// A TLS listener's certificate chain and private key, PEM.
#[derive(Debug, Clone)]
pub struct TlsFiles {
    /// Certificate (chain) file.
    pub certificate: PathBuf,
    /// Private key file.
    pub private_key: PathBuf,
}

fn set(config: &mut zenoh::Config, key: &str, value: &str) -> Result<(), RouterError> {
    config.insert_json5(key, value).map_err(|e| RouterError::Override {
        key: key.into(),
        value: value.into(),
        message: e.to_string(),
    })
}

fn quoted(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_default()
}

/// Loads the router configuration and applies the overrides.
pub fn load_config(path: &Path, overrides: &Overrides) -> Result<zenoh::Config, RouterError> {
    let mut config = zenoh::Config::from_file(path)
        .map_err(|e| RouterError::Config { path: path.to_owned(), message: e.to_string() })?;
    if config.mode().is_none() {
        let _ = config.set_mode(Some(WhatAmI::Router));
    }
    if !overrides.listen.is_empty() {
        set(&mut config, "listen/endpoints", &serde_json::to_string(&overrides.listen).unwrap_or_default())?;
    }
    if let Some(rest) = &overrides.rest {
        set(&mut config, "plugins/rest/http_port", &quoted(rest))?;
    }
    if let Some(tls) = &overrides.tls {
        for (key, file) in [
            ("transport/link/tls/listen_certificate", &tls.certificate),
            ("transport/link/tls/listen_private_key", &tls.private_key),
        ] {
            if !file.is_file() {
                return Err(RouterError::Override {
                    key: key.into(),
                    value: file.display().to_string(),
                    message: "no such file (config/zenoh/make-test-certs.sh makes test certificates)".into(),
                });
            }
            set(&mut config, key, &quoted(&file.to_string_lossy()))?;
        }
    }
    if let Some(ws) = &overrides.websocket {
        set(&mut config, "plugins/remote_api/websocket_port", &quoted(ws))?;
    }
    for (plugin, what) in [("rest", "http_port"), ("remote_api", "websocket_port")] {
        if config.get_json(&format!("plugins/{plugin}/{what}")).is_err() {
            return Err(RouterError::Config {
                path: path.to_owned(),
                message: format!("plugins.{plugin}.{what} is missing"),
            });
        }
    }
    Ok(config)
}

/// Runs the router until `shutdown` resolves; `ready` is called once it listens.
pub async fn run(
    config: zenoh::Config,
    ready: impl FnOnce(),
    shutdown: impl std::future::Future<Output = ()>,
) -> Result<(), RouterError> {
    check_plugin_addresses(&config)?;
    let start = |e: zenoh::Error| RouterError::Start { message: e.to_string() };
    let mut plugins = PluginsManager::static_plugins_only();
    plugins.declare_static_plugin::<zenoh_plugin_rest::RestPlugin, &str>("rest", true);
    plugins.declare_static_plugin::<zenoh_plugin_remote_api::RemoteApiPlugin, &str>("remote_api", true);
    let mut runtime = RuntimeBuilder::new(config).plugins_manager(plugins).build().await.map_err(start)?;
    let session = zenoh::session::init(runtime.clone().into()).await.map_err(start)?;
    runtime.start().await.map_err(start)?;
    ready();
    shutdown.await;
    let _ = session.close().await;
    Ok(())
}

/// The plugins' addresses: (plugin, configuration key, command-line flag).
const PLUGIN_ADDRESSES: [(&str, &str, &str); 2] = [
    ("REST plugin", "plugins/rest/http_port", "--rest"),
    ("websocket (remote-api) plugin", "plugins/remote_api/websocket_port", "--websocket"),
];

/// Binds each plugin's address once and lets it go, so that a port already taken is an error
/// saying which and what to do, not the panic of Zenoh's plugin loader.
fn check_plugin_addresses(config: &zenoh::Config) -> Result<(), RouterError> {
    for (plugin, key, flag) in PLUGIN_ADDRESSES {
        let Some(addr) = config.get_json(key).ok().and_then(|json| bind_address(&json)) else { continue };
        if let Err(source) = std::net::TcpListener::bind(addr.as_str()) {
            let hint = if source.kind() == std::io::ErrorKind::AddrInUse {
                format!(
                    "in use: is another `ww router` or `ww demo` running? Stop it, or choose another address with {flag}"
                )
            } else {
                format!("choose another address with {flag}")
            };
            return Err(RouterError::PluginAddress { plugin, addr, hint, source });
        }
    }
    Ok(())
}

/// The socket address a plugin's setting names: `host:port`, or a bare port on every
/// interface (as the REST plugin reads it).
fn bind_address(json: &str) -> Option<String> {
    match serde_json::from_str::<serde_json::Value>(json).ok()? {
        serde_json::Value::Number(port) => port.as_u64().map(|p| format!("[::]:{p}")),
        serde_json::Value::String(s) if s.parse::<u16>().is_ok() => Some(format!("[::]:{s}")),
        serde_json::Value::String(s) => Some(s),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config_with(rest: &str, websocket: &str) -> zenoh::Config {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/zenoh/router.json5");
        let overrides =
            Overrides { rest: Some(rest.into()), websocket: Some(websocket.into()), ..Overrides::default() };
        load_config(&path, &overrides).expect("the shipped router configuration")
    }

    #[test]
    fn a_taken_plugin_port_is_an_error_naming_the_plugin_and_the_flag() {
        let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let taken_addr = taken.local_addr().unwrap().to_string();
        let free = || std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().to_string();
        let err = check_plugin_addresses(&config_with(&taken_addr, &free())).unwrap_err();
        let RouterError::PluginAddress { plugin, ref addr, ref source, .. } = err else { panic!("{err}") };
        assert_eq!((plugin, addr.as_str()), ("REST plugin", taken_addr.as_str()));
        assert_eq!(source.kind(), std::io::ErrorKind::AddrInUse);
        assert!(err.to_string().contains("--rest"), "{err}");
        let err = check_plugin_addresses(&config_with(&free(), &taken_addr)).unwrap_err();
        assert!(err.to_string().contains("websocket") && err.to_string().contains("--websocket"), "{err}");
        check_plugin_addresses(&config_with(&free(), &free())).expect("free ports pass");
    }

    #[test]
    fn a_bare_port_means_every_interface() {
        assert_eq!(bind_address("8000").as_deref(), Some("[::]:8000"));
        assert_eq!(bind_address("\"8000\"").as_deref(), Some("[::]:8000"));
        assert_eq!(bind_address("\"127.0.0.1:8000\"").as_deref(), Some("127.0.0.1:8000"));
        assert_eq!(bind_address("null"), None);
    }
}
