//! BVH motion capture: parser and forward kinematics. Errors give the file and line.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glam::{DMat3, DVec3};
use thiserror::Error;

use super::clip::{JointTrack, SEMANTIC_JOINTS, SemanticJoint};

/// A BVH file that cannot be used.
#[derive(Debug, Error)]
pub enum BvhError {
    /// The file could not be read.
    #[error("cannot read BVH clip {path}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not valid BVH.
    #[error("{path}:{line}: {problem}")]
    Syntax {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        problem: String,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Channel {
    XPosition,
    YPosition,
    ZPosition,
    XRotation,
    YRotation,
    ZRotation,
}

/// One joint of the hierarchy.
#[derive(Debug, Clone, PartialEq)]
pub struct BvhJoint {
    /// Its name.
    pub name: String,
    /// Index of the parent joint.
    pub parent: Option<usize>,
    /// Offset from the parent, clip units.
    pub offset: DVec3,
    channels: Vec<Channel>,
    first_channel: usize,
}

/// A parsed clip.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    /// Joints in file order (parents before children).
    pub joints: Vec<BvhJoint>,
    /// Time between frames, s.
    pub frame_time_s: f64,
    channel_count: usize,
    values: Vec<f64>,
    frame_count: usize,
}

struct Tokens<'a> {
    path: &'a Path,
    words: Vec<(usize, &'a str)>,
    pos: usize,
}

impl<'a> Tokens<'a> {
    fn err(&self, problem: impl Into<String>) -> BvhError {
        let line = self.words.get(self.pos.min(self.words.len().saturating_sub(1))).map_or(1, |w| w.0);
        BvhError::Syntax { path: self.path.to_owned(), line, problem: problem.into() }
    }

    fn next(&mut self) -> Result<&'a str, BvhError> {
        let w = self.words.get(self.pos).map(|w| w.1).ok_or_else(|| self.err("unexpected end of file"))?;
        self.pos += 1;
        Ok(w)
    }

    fn expect(&mut self, want: &str) -> Result<(), BvhError> {
        let got = self.next()?;
        if got != want {
            self.pos -= 1;
            return Err(self.err(format!("expected {want:?}, found {got:?}")));
        }
        Ok(())
    }

    fn number(&mut self) -> Result<f64, BvhError> {
        let w = self.next()?;
        w.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
            self.pos -= 1;
            self.err(format!("expected a number, found {w:?}"))
        })
    }
}

impl Bvh {
    /// Reads and parses a file.
    pub fn load(path: &Path) -> Result<Self, BvhError> {
        let text = std::fs::read_to_string(path).map_err(|source| BvhError::Read { path: path.to_owned(), source })?;
        Self::parse(&text, path)
    }

    /// Parses BVH text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, BvhError> {
        let words = text.lines().enumerate().flat_map(|(i, l)| l.split_whitespace().map(move |w| (i + 1, w))).collect();
        let mut t = Tokens { path, words, pos: 0 };
        t.expect("HIERARCHY")?;
        t.expect("ROOT")?;
        let mut joints = Vec::new();
        let mut channel_count = 0;
        parse_joint(&mut t, None, &mut joints, &mut channel_count)?;
        t.expect("MOTION")?;
        t.expect("Frames:")?;
        let frames = t.number()?;
        if frames < 1.0 || frames.fract() != 0.0 {
            t.pos -= 1;
            return Err(t.err(format!("frame count {frames} must be a positive whole number")));
        }
        let frame_count = frames as usize;
        t.expect("Frame")?;
        t.expect("Time:")?;
        let frame_time_s = t.number()?;
        if frame_time_s <= 0.0 {
            t.pos -= 1;
            return Err(t.err("frame time must be above 0"));
        }
        let needed = frame_count * channel_count;
        let mut values = Vec::with_capacity(needed);
        for _ in 0..needed {
            values.push(t.number().map_err(|e| match e {
                BvhError::Syntax { path, line, problem } if problem == "unexpected end of file" => BvhError::Syntax {
                    path,
                    line,
                    problem: format!("the file ends before {frame_count} frames of {channel_count} channels"),
                },
                e => e,
            })?);
        }
        if t.pos < t.words.len() {
            return Err(t.err(format!("more values than {frame_count} frames of {channel_count} channels")));
        }
        Ok(Self { joints, frame_time_s, channel_count, values, frame_count })
    }

    /// Number of frames.
    pub fn frame_count(&self) -> usize {
        self.frame_count
    }

    /// World positions of every joint at one frame (clip units).
    pub fn positions(&self, frame: usize) -> Vec<DVec3> {
        let vals = &self.values[frame * self.channel_count..(frame + 1) * self.channel_count];
        let mut rot = vec![DMat3::IDENTITY; self.joints.len()];
        let mut pos = vec![DVec3::ZERO; self.joints.len()];
        for (i, j) in self.joints.iter().enumerate() {
            let mut offset = j.offset;
            let mut local = DMat3::IDENTITY;
            for (k, c) in j.channels.iter().enumerate() {
                let v = vals[j.first_channel + k];
                match c {
                    Channel::XPosition => offset.x += v,
                    Channel::YPosition => offset.y += v,
                    Channel::ZPosition => offset.z += v,
                    Channel::XRotation => local *= DMat3::from_rotation_x(v.to_radians()),
                    Channel::YRotation => local *= DMat3::from_rotation_y(v.to_radians()),
                    Channel::ZRotation => local *= DMat3::from_rotation_z(v.to_radians()),
                }
            }
            match j.parent {
                Some(p) => {
                    pos[i] = pos[p] + rot[p] * offset;
                    rot[i] = rot[p] * local;
                }
                None => {
                    pos[i] = offset;
                    rot[i] = local;
                }
            }
        }
        pos
    }

    /// The tracks of the mapped joints. Errors name a mapped joint the clip lacks.
    pub fn tracks(&self, map: &BTreeMap<SemanticJoint, String>) -> Result<JointTrack, String> {
        let mut index = [None; SEMANTIC_JOINTS];
        for (joint, name) in map {
            let i =
                self.joints.iter().position(|j| &j.name == name).ok_or_else(|| {
                    format!("joint {:?} maps to {name:?}, which the clip does not have", joint.name())
                })?;
            index[joint.index()] = Some(i);
        }
        let frames = (0..self.frame_count)
            .map(|f| {
                let p = self.positions(f);
                index.map(|i| i.map(|i| p[i]))
            })
            .collect();
        let times_s = (0..self.frame_count).map(|f| f as f64 * self.frame_time_s).collect();
        Ok(JointTrack { times_s, frames })
    }
}

fn parse_joint(
    t: &mut Tokens<'_>,
    parent: Option<usize>,
    joints: &mut Vec<BvhJoint>,
    channel_count: &mut usize,
) -> Result<(), BvhError> {
    let name = t.next()?.to_owned();
    if joints.iter().any(|j| j.name == name) {
        t.pos -= 1;
        return Err(t.err(format!("joint {name:?} appears twice")));
    }
    t.expect("{")?;
    t.expect("OFFSET")?;
    let offset = DVec3::new(t.number()?, t.number()?, t.number()?);
    t.expect("CHANNELS")?;
    let n = t.number()?;
    if !(0.0..=6.0).contains(&n) || n.fract() != 0.0 {
        t.pos -= 1;
        return Err(t.err(format!("channel count {n} must be 0 to 6")));
    }
    let mut channels = Vec::new();
    for _ in 0..n as usize {
        let c = match t.next()? {
            "Xposition" => Channel::XPosition,
            "Yposition" => Channel::YPosition,
            "Zposition" => Channel::ZPosition,
            "Xrotation" => Channel::XRotation,
            "Yrotation" => Channel::YRotation,
            "Zrotation" => Channel::ZRotation,
            other => {
                t.pos -= 1;
                return Err(t.err(format!("unknown channel {other:?}")));
            }
        };
        channels.push(c);
    }
    let me = joints.len();
    joints.push(BvhJoint { name, parent, offset, first_channel: *channel_count, channels });
    *channel_count += joints[me].channels.len();
    loop {
        match t.next()? {
            "JOINT" => parse_joint(t, Some(me), joints, channel_count)?,
            "End" => {
                t.expect("Site")?;
                t.expect("{")?;
                t.expect("OFFSET")?;
                for _ in 0..3 {
                    t.number()?;
                }
                t.expect("}")?;
            }
            "}" => return Ok(()),
            other => {
                t.pos -= 1;
                return Err(t.err(format!("expected JOINT, End Site or }}, found {other:?}")));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 100 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Chest
  {
    OFFSET 0 50 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    End Site
    {
      OFFSET 0 10 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 0 0 0 0 0 0 0 0
10 0 0 90 0 0 0 0 0
";

    #[test]
    fn parses_and_runs_forward_kinematics() {
        let b = Bvh::parse(SMALL, Path::new("small.bvh")).unwrap();
        assert_eq!(b.frame_count(), 2);
        assert_eq!(b.joints[1].parent, Some(0));
        let p0 = b.positions(0);
        assert!((p0[1] - DVec3::new(0.0, 150.0, 0.0)).length() < 1e-12);
        // Frame 1: the root moves 10 in x and turns 90 degrees about z, so the chest points -x.
        let p1 = b.positions(1);
        assert!((p1[0] - DVec3::new(10.0, 100.0, 0.0)).length() < 1e-12);
        assert!((p1[1] - DVec3::new(-40.0, 100.0, 0.0)).length() < 1e-9, "{}", p1[1]);
    }

    #[test]
    fn errors_give_the_line() {
        let bad = SMALL.replace("CHANNELS 3 Zrotation", "CHANNELS 3 Wrotation");
        let e = Bvh::parse(&bad, Path::new("x.bvh")).unwrap_err().to_string();
        assert_eq!(e, "x.bvh:9: unknown channel \"Wrotation\"");
        let short = SMALL.replace("10 0 0 90 0 0 0 0 0\n", "10 0 0\n");
        let e = Bvh::parse(&short, Path::new("x.bvh")).unwrap_err().to_string();
        assert!(e.contains("ends before 2 frames of 9 channels"), "{e}");
        let nan = SMALL.replace("Frame Time: 0.5", "Frame Time: abc");
        assert_eq!(
            Bvh::parse(&nan, Path::new("x.bvh")).unwrap_err().to_string(),
            "x.bvh:18: expected a number, found \"abc\""
        );
    }
}
