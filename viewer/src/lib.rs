//! ww-viewer: the live web viewer of the booth. It serves one page (HTML, JavaScript and CSS,
//! no build step) and the booth's cameras as JSON; the page talks Zenoh itself, through the
//! router's REST plugin: server-sent events to watch the tracker, the previews and the feature
//! images, and a POST query to swap a camera's plugin.

mod booth;
mod server;

pub use booth::{BoothView, CameraView, Streams};
pub use server::{PluginFile, Viewer, ViewerError, app, serve};
