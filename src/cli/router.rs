//! `ww router`.

use std::path::PathBuf;
use std::process::ExitCode;

/// Zenoh router arguments.
#[derive(Debug, clap::Args)]
pub struct RouterArgs {
    /// Router configuration (JSON5).
    #[arg(long, default_value = "config/zenoh/router.json5")]
    config: PathBuf,
    /// Listen on this endpoint instead (repeatable), e.g. tcp/0.0.0.0:7447.
    #[arg(long = "listen", value_name = "ENDPOINT")]
    listen: Vec<String>,
    /// The REST plugin's address instead, e.g. 127.0.0.1:8000.
    #[arg(long, value_name = "ADDR")]
    rest: Option<String>,
    /// The remote-api (websocket) plugin's address instead, e.g. 127.0.0.1:10000.
    #[arg(long, value_name = "ADDR")]
    websocket: Option<String>,
    /// Certificate (PEM) of the TLS listener (`--listen tls/HOST:PORT`); needs --tls-key.
    #[arg(long, value_name = "FILE", requires = "tls_key")]
    tls_cert: Option<PathBuf>,
    /// Private key (PEM) of the TLS listener; needs --tls-cert.
    #[arg(long, value_name = "FILE", requires = "tls_cert")]
    tls_key: Option<PathBuf>,
}

impl RouterArgs {
    pub fn run(self) -> anyhow::Result<ExitCode> {
        let tls = self
            .tls_cert
            .zip(self.tls_key)
            .map(|(certificate, private_key)| ww_router::TlsFiles { certificate, private_key });
        let overrides = ww_router::Overrides { listen: self.listen, rest: self.rest, websocket: self.websocket, tls };
        let config = ww_router::load_config(&self.config, &overrides)?;
        let endpoints = config.get_json("listen/endpoints").unwrap_or_default();
        let rt = ww_net::runtime()?;
        rt.block_on(ww_router::run(config, || eprintln!("router: ready, listening on {endpoints}"), async {
            ww_net::wait_for_signal().await;
            eprintln!("router: stopping");
        }))?;
        Ok(ExitCode::SUCCESS)
    }
}
