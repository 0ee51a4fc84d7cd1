//! Argument value parsers shared by the subcommands; their errors name what was expected, and
//! clap adds which argument it was.

use std::path::PathBuf;

use ww_model::config::Scheme;

/// The booth file used when `--booth` is not given.
pub const DEFAULT_BOOTH: &str = "config/booth.toml";

/// `--booth FILE`, defaulting to config/booth.toml.
#[derive(Debug, Clone, clap::Args)]
pub struct BoothArg {
    /// Booth configuration (cameras, body model, tracker).
    #[arg(long, value_name = "FILE", default_value = DEFAULT_BOOTH)]
    pub booth: PathBuf,
}

impl BoothArg {
    /// Loads and validates the booth file.
    pub fn load(&self) -> anyhow::Result<ww_model::config::Booth> {
        let booth = ww_model::config::Booth::load(&self.booth);
        if booth.is_err() && self.booth == std::path::Path::new(DEFAULT_BOOTH) && !self.booth.exists() {
            anyhow::bail!("{DEFAULT_BOOTH} not found: run ww from the repository root or pass --booth FILE");
        }
        Ok(booth?)
    }
}

/// `N` comma-separated finite numbers.
pub fn numbers<const N: usize>(s: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!("expected {N} comma-separated numbers, got {}", parts.len()));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p.parse::<f64>().map_err(|_| format!("{p:?} is not a number"))?;
        if !o.is_finite() {
            return Err(format!("{p:?} is not a finite number"));
        }
    }
    Ok(out)
}

/// `X,Y,Z`.
pub fn point3(s: &str) -> Result<[f64; 3], String> {
    numbers::<3>(s)
}

/// `U,V`.
pub fn pixel(s: &str) -> Result<[f64; 2], String> {
    numbers::<2>(s)
}

/// `NAME:U,V`.
pub fn named_pixel(s: &str) -> Result<(String, [f64; 2]), String> {
    let (name, uv) = s.split_once(':').ok_or_else(|| "expected NAME:U,V, e.g. left:320.5,240".to_owned())?;
    if name.is_empty() {
        return Err("the camera name before ':' is empty".into());
    }
    Ok((name.to_owned(), pixel(uv)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_names_problems() {
        assert_eq!(point3("1, 2.5,-3").unwrap(), [1.0, 2.5, -3.0]);
        assert!(point3("1,2").unwrap_err().contains("expected 3"));
        assert!(pixel("1,x").unwrap_err().contains("\"x\" is not a number"));
        assert!(pixel("1,inf").unwrap_err().contains("finite"));
        assert_eq!(named_pixel("left:1,2").unwrap(), ("left".to_owned(), [1.0, 2.0]));
        assert!(named_pixel("1,2").unwrap_err().contains("NAME:U,V"));
    }
}

/// The folder of the shipped scenarios.
pub const SCENARIO_DIR: &str = "config/scenarios";

/// `--scenario S`: a path to any scenario file, or the name of a shipped one (`gestures` means
/// config/scenarios/gestures.toml).
pub fn scenario(s: &str) -> Result<PathBuf, String> {
    let path = PathBuf::from(s);
    let is_name = !s.is_empty() && !s.contains(['/', '\\']) && path.extension().is_none();
    if path.exists() || !is_name {
        // A path: the scenario loader says what is wrong with it, with the file's name.
        return Ok(path);
    }
    let shipped = PathBuf::from(SCENARIO_DIR).join(format!("{s}.toml"));
    if shipped.exists() {
        return Ok(shipped);
    }
    let known = std::fs::read_dir(SCENARIO_DIR)
        .map(|dir| {
            let mut names: Vec<String> = dir
                .filter_map(|e| {
                    let p = e.ok()?.path();
                    (p.extension()? == "toml").then_some(())?;
                    p.file_stem()?.to_str().map(str::to_owned)
                })
                .collect();
            names.sort();
            names.join(", ")
        })
        .unwrap_or_default();
    if known.is_empty() {
        Err(format!("{s} is not a file (run ww from the repository root to use shipped scenario names)"))
    } else {
        Err(format!("{s} is neither a file nor a shipped scenario ({known})"))
    }
}

/// A particle-filter scheme on the command line.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum SchemeArg {
    /// Chained filters: root, shoulders, elbows (the thesis's scheme B).
    Decomposed,
    /// One filter over the whole upper body (scheme A).
    Whole,
}

impl From<SchemeArg> for Scheme {
    fn from(s: SchemeArg) -> Self {
        match s {
            SchemeArg::Decomposed => Self::Decomposed,
            SchemeArg::Whole => Self::Whole,
        }
    }
}
