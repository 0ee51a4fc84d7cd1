//! `ww viewer`: the live web page of the booth (the page talks to the router's REST plugin).

use std::net::SocketAddr;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Context;
use ww_camera_agent::plugin::shipped;
use ww_viewer::{BoothView, PluginFile, Viewer};

use super::args::BoothArg;

/// Viewer arguments.
#[derive(Debug, clap::Args)]
pub struct ViewerArgs {
    /// Where to serve the page (port 0: any free port; the ready line says which).
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1:8080")]
    listen: SocketAddr,
    /// The router's REST plugin as the browser reaches it.
    #[arg(long, value_name = "URL", default_value = "http://127.0.0.1:8000")]
    rest: String,
    /// Key-expression prefix of every resource.
    #[arg(long, default_value = ww_model::keys::DEFAULT_PREFIX)]
    prefix: String,
    #[command(flatten)]
    booth: BoothArg,
}

impl ViewerArgs {
    pub fn run(self) -> anyhow::Result<ExitCode> {
        let booth = self.booth.load()?;
        let keys = ww_model::keys::Keys::new(&self.prefix)?;
        let plugins = shipped::ALL.iter().map(|&(name, wasm)| PluginFile { name: name.to_owned(), wasm }).collect();
        let viewer = Arc::new(Viewer::new(BoothView::of(&booth, &keys, &self.rest), plugins)?);
        let rt = ww_net::runtime().context("cannot start the viewer's runtime")?;
        rt.block_on(async move {
            let listener = tokio::net::TcpListener::bind(self.listen).await.with_context(|| {
                format!("cannot listen on {} (is another viewer running? try --listen)", self.listen)
            })?;
            let addr = listener.local_addr().context("no local address")?;
            eprintln!("viewer: ready, open http://{addr} (REST {})", self.rest);
            ww_viewer::serve(listener, viewer, ww_net::wait_for_signal()).await?;
            eprintln!("viewer: stopped");
            anyhow::Ok(ExitCode::SUCCESS)
        })
    }
}
