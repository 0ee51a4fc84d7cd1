//! Running a plugin over a PNG sequence (`ww plugin run`): every frame in name order through one
//! instance (so stateful plugins see the sequence), one feature PNG out per frame.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use thiserror::Error;
use ww_sim::image::{ImageError, read_png, write_png};

use super::{PluginCode, PluginEngine, PluginError, PluginInstance};

/// Why a batch run stopped.
#[derive(Debug, Error)]
pub enum BatchError {
    /// The input folder could not be listed.
    #[error("cannot read the folder {path}")]
    Folder {
        /// The folder.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// No PNG in the input folder.
    #[error("{path} holds no .png files")]
    Empty {
        /// The folder.
        path: PathBuf,
    },
    /// A frame could not be read or written.
    #[error(transparent)]
    Image(#[from] ImageError),
    /// A frame's size differs from the first one's.
    #[error("{path}: {got} differs from the first frame's {expected}")]
    Size {
        /// The frame.
        path: PathBuf,
        /// Its size.
        got: String,
        /// The first frame's.
        expected: String,
    },
    /// The plugin refused to start or failed on a frame.
    #[error("{context}: {source}")]
    Plugin {
        /// Which frame or step.
        context: String,
        /// The plugin's error.
        #[source]
        source: PluginError,
    },
}

/// What a batch run did.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchReport {
    /// Frames processed.
    pub frames: usize,
    /// Feature pixels on, over all frames.
    pub pixels_on: u64,
    /// Mean time per frame in the plugin, ms.
    pub mean_ms: f64,
}

/// The `.png` files of a folder, sorted by name.
pub fn png_files(dir: &Path) -> Result<Vec<PathBuf>, BatchError> {
    let entries = std::fs::read_dir(dir).map_err(|source| BatchError::Folder { path: dir.to_owned(), source })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(BatchError::Empty { path: dir.to_owned() });
    }
    Ok(files)
}

/// Runs `code` over every PNG of `input` and writes the feature images to `out` under the same
/// names.
pub fn run_sequence(
    engine: &PluginEngine,
    code: &Arc<PluginCode>,
    input: &Path,
    out: &Path,
    params: &[u8],
) -> Result<BatchReport, BatchError> {
    let files = png_files(input)?;
    std::fs::create_dir_all(out).map_err(|source| BatchError::Folder { path: out.to_owned(), source })?;
    let first = read_png(&files[0])?;
    let (w, h, ch) = (first.width, first.height, first.channels);
    let mut instance = PluginInstance::start(engine, code, w, h, u32::from(ch), params).map_err(|source| {
        BatchError::Plugin { context: format!("starting {} for {w}x{h}x{ch}", code.info.name), source }
    })?;
    let mut report = BatchReport { frames: 0, pixels_on: 0, mean_ms: 0.0 };
    let mut total = std::time::Duration::ZERO;
    for (i, path) in files.iter().enumerate() {
        let img = if i == 0 { first.clone() } else { read_png(path)? };
        if (img.width, img.height, img.channels) != (w, h, ch) {
            return Err(BatchError::Size {
                path: path.clone(),
                got: format!("{}x{}x{}", img.width, img.height, img.channels),
                expected: format!("{w}x{h}x{ch}"),
            });
        }
        let start = std::time::Instant::now();
        let feature = instance
            .process(&img.data)
            .map_err(|source| BatchError::Plugin { context: format!("frame {}", path.display()), source })?;
        total += start.elapsed();
        report.pixels_on += feature.iter().filter(|&&v| v != 0).count() as u64;
        let name = path.file_name().map_or_else(|| format!("frame_{i:05}.png").into(), ToOwned::to_owned);
        write_png(&out.join(name), w, h, 1, feature)?;
        report.frames += 1;
    }
    report.mean_ms = total.as_secs_f64() * 1000.0 / report.frames as f64;
    Ok(report)
}
