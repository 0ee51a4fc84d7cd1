//! Joint positions over time from CSV: `t_s` then `{joint}_{x,y,z}` columns. Errors give the
//! file and line.

use std::path::{Path, PathBuf};

use glam::DVec3;
use thiserror::Error;

use super::clip::{JointTrack, SEMANTIC_JOINTS, SemanticJoint};
use crate::scenario::{Units, UpAxis};

/// A CSV file that cannot be used.
#[derive(Debug, Error)]
pub enum CsvError {
    /// The file could not be read.
    #[error("cannot read CSV motion {path}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A line is malformed.
    #[error("{path}:{line}: {problem}")]
    Line {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        problem: String,
    },
}

/// Joints the CSV must have (palms are optional and not needed for directions).
const REQUIRED: [(&str, SemanticJoint); 8] = [
    ("head", SemanticJoint::Head),
    ("neck", SemanticJoint::Neck),
    ("left_shoulder", SemanticJoint::LeftShoulder),
    ("left_elbow", SemanticJoint::LeftElbow),
    ("left_wrist", SemanticJoint::LeftWrist),
    ("right_shoulder", SemanticJoint::RightShoulder),
    ("right_elbow", SemanticJoint::RightElbow),
    ("right_wrist", SemanticJoint::RightWrist),
];

/// Reads a CSV motion into joint tracks in booth orientation (y up), millimetres.
pub fn load(path: &Path, units: Units, up: UpAxis) -> Result<JointTrack, CsvError> {
    let text = std::fs::read_to_string(path).map_err(|source| CsvError::Read { path: path.to_owned(), source })?;
    parse(&text, path, units, up)
}

/// Parses CSV text; `path` names it in errors.
pub fn parse(text: &str, path: &Path, units: Units, up: UpAxis) -> Result<JointTrack, CsvError> {
    let err = |line: usize, problem: String| CsvError::Line { path: path.to_owned(), line, problem };
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (header_line, header) =
        lines.next().ok_or_else(|| err(1, "the file is empty; expected a header line".into()))?;
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    if columns.first() != Some(&"t_s") {
        return Err(err(
            header_line + 1,
            format!("the first column must be t_s, found {:?}", columns.first().unwrap_or(&"")),
        ));
    }
    let mut index = Vec::new();
    for (name, joint) in REQUIRED {
        let mut axes = [0usize; 3];
        for (a, axis) in ["x", "y", "z"].iter().enumerate() {
            let col = format!("{name}_{axis}");
            axes[a] = columns
                .iter()
                .position(|c| *c == col)
                .ok_or_else(|| err(header_line + 1, format!("column {col} is missing")))?;
        }
        index.push((joint, axes));
    }
    let scale = units.to_mm();
    let mut times_s = Vec::new();
    let mut frames = Vec::new();
    for (i, line) in lines {
        let n = i + 1;
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != columns.len() {
            return Err(err(n, format!("{} values, but the header has {} columns", cells.len(), columns.len())));
        }
        let num = |c: usize| -> Result<f64, CsvError> {
            cells[c]
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(n, format!("column {} is {:?}, not a number", columns[c], cells[c])))
        };
        let t = num(0)?;
        if let Some(&prev) = times_s.last().filter(|&&prev| t <= prev) {
            return Err(err(n, format!("t_s {t} is not after the previous row's {prev}")));
        }
        let mut frame = [None; SEMANTIC_JOINTS];
        for (joint, axes) in &index {
            let raw = DVec3::new(num(axes[0])?, num(axes[1])?, num(axes[2])?) * scale;
            frame[joint.index()] = Some(match up {
                UpAxis::Y => raw,
                UpAxis::Z => DVec3::new(raw.x, raw.z, -raw.y),
            });
        }
        times_s.push(t);
        frames.push(frame);
    }
    if frames.is_empty() {
        return Err(err(header_line + 1, "no data rows after the header".into()));
    }
    Ok(JointTrack { times_s, frames })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> String {
        let mut h = vec!["t_s".to_owned()];
        for j in [
            "head",
            "neck",
            "left_shoulder",
            "left_elbow",
            "left_wrist",
            "right_shoulder",
            "right_elbow",
            "right_wrist",
        ] {
            for a in ["x", "y", "z"] {
                h.push(format!("{j}_{a}"));
            }
        }
        h.join(",")
    }

    #[test]
    fn parses_units_and_up_axis() {
        let row: Vec<String> = std::iter::once("0.0".to_owned()).chain((0..24).map(|i| i.to_string())).collect();
        let text = format!("{}\n{}\n", header(), row.join(","));
        let t = parse(&text, Path::new("m.csv"), Units::Cm, UpAxis::Z).unwrap();
        // head = (0, 1, 2) cm, z up -> (0, 2, -1) cm -> mm
        assert_eq!(t.frames[0][SemanticJoint::Head.index()], Some(DVec3::new(0.0, 20.0, -10.0)));
        assert_eq!(t.frames[0][SemanticJoint::Hips.index()], None);
    }

    #[test]
    fn malformed_lines_name_file_and_line() {
        let good: Vec<String> = std::iter::once("0.0".to_owned()).chain((0..24).map(|i| i.to_string())).collect();
        let mut bad = good.clone();
        bad[0] = "0.1".into();
        bad[5] = "x".into();
        let text = format!("{}\n{}\n{}\n", header(), good.join(","), bad.join(","));
        let e = parse(&text, Path::new("m.csv"), Units::Mm, UpAxis::Y).unwrap_err().to_string();
        assert_eq!(e, "m.csv:3: column neck_y is \"x\", not a number");
        let text = format!("{}\n{}\n", header(), &good[..10].join(","));
        let e = parse(&text, Path::new("m.csv"), Units::Mm, UpAxis::Y).unwrap_err().to_string();
        assert_eq!(e, "m.csv:2: 10 values, but the header has 25 columns");
        let e = parse("t_s,head_x\n", Path::new("m.csv"), Units::Mm, UpAxis::Y).unwrap_err().to_string();
        assert!(e.contains("column head_y is missing"), "{e}");
    }
}
