//! PNG frames in and out (8-bit RGB or grey), with errors that name the file.

use std::fs::File;
use std::io::{BufReader, BufWriter};
use std::path::{Path, PathBuf};

use thiserror::Error;

/// A PNG that could not be written or read.
#[derive(Debug, Error)]
pub enum ImageError {
    /// File system error.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// Not a PNG, or a corrupt one.
    #[error("{path}: not a readable PNG: {message}")]
    Decode {
        /// The file.
        path: PathBuf,
        /// What the decoder said.
        message: String,
    },
    /// An encoder error.
    #[error("{path}: cannot encode PNG: {message}")]
    Encode {
        /// The file.
        path: PathBuf,
        /// What the encoder said.
        message: String,
    },
}

/// An 8-bit image: `channels` bytes per pixel, rows top to bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// 1 (grey) or 3 (RGB).
    pub channels: u8,
    /// The pixels.
    pub data: Vec<u8>,
}

/// Writes an 8-bit grey (1 channel) or RGB (3 channels) PNG.
pub fn write_png(path: &Path, width: u32, height: u32, channels: u8, data: &[u8]) -> Result<(), ImageError> {
    let file = File::create(path).map_err(|source| ImageError::Io { path: path.to_owned(), source })?;
    encode_into(BufWriter::new(file), width, height, channels, data)
        .map_err(|message| ImageError::Encode { path: path.to_owned(), message })
}

/// Encodes an 8-bit grey or RGB PNG in memory (previews on the wire).
pub fn encode_png(width: u32, height: u32, channels: u8, data: &[u8]) -> Result<Vec<u8>, ImageError> {
    let mut out = Vec::new();
    encode_into(&mut out, width, height, channels, data)
        .map_err(|message| ImageError::Encode { path: "(memory)".into(), message })?;
    Ok(out)
}

fn encode_into<W: std::io::Write>(w: W, width: u32, height: u32, channels: u8, data: &[u8]) -> Result<(), String> {
    let mut encoder = png::Encoder::new(w, width, height);
    encoder.set_color(if channels == 1 { png::ColorType::Grayscale } else { png::ColorType::Rgb });
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(data).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())
}

/// Reads an 8-bit PNG as grey (1 channel) or RGB (3 channels); alpha is dropped, grey+alpha
/// becomes grey, palettes are expanded.
pub fn read_png(path: &Path) -> Result<Image, ImageError> {
    let dec = |message: String| ImageError::Decode { path: path.to_owned(), message };
    let file = File::open(path).map_err(|source| ImageError::Io { path: path.to_owned(), source })?;
    let mut decoder = png::Decoder::new(BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| dec(e.to_string()))?;
    let size = reader.output_buffer_size().ok_or_else(|| dec("image too large".into()))?;
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf).map_err(|e| dec(e.to_string()))?;
    buf.truncate(info.buffer_size());
    let (w, h) = (info.width, info.height);
    let n = w as usize * h as usize;
    let (channels, data) = match info.color_type {
        png::ColorType::Grayscale => (1, buf),
        png::ColorType::GrayscaleAlpha => (1, buf.chunks_exact(2).map(|p| p[0]).collect()),
        png::ColorType::Rgb => (3, buf),
        png::ColorType::Rgba => (3, buf.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect()),
        png::ColorType::Indexed => return Err(dec("palette was not expanded".into())),
    };
    if data.len() != n * usize::from(channels) {
        return Err(dec(format!("{} bytes for {w}x{h}x{channels}", data.len())));
    }
    Ok(Image { width: w, height: h, channels, data })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_rgb_and_grey() {
        let dir = std::env::temp_dir().join(format!("ww-sim-image-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let rgb: Vec<u8> = (0..4 * 3 * 3).map(|i| (i * 7) as u8).collect();
        write_png(&dir.join("a.png"), 4, 3, 3, &rgb).unwrap();
        assert_eq!(read_png(&dir.join("a.png")).unwrap(), Image { width: 4, height: 3, channels: 3, data: rgb });
        let grey = vec![0, 128, 255, 9];
        write_png(&dir.join("b.png"), 2, 2, 1, &grey).unwrap();
        assert_eq!(read_png(&dir.join("b.png")).unwrap().data, grey);
        std::fs::write(dir.join("c.png"), b"not a png").unwrap();
        assert!(read_png(&dir.join("c.png")).unwrap_err().to_string().contains("not a readable PNG"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
