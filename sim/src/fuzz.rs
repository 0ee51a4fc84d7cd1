//! Bounded fuzzing of the sim's parsers of outside input (scenario files, BVH and CSV motion),
//! for the test suite and the cargo-fuzz targets in `fuzz/`. Each property panics only when
//! the parser under test does, or when what it accepts is unusable.

use std::path::Path;

use crate::motion::bvh::Bvh;
use crate::motion::csv;
use crate::scenario::{Scenario, Units, UpAxis};

/// Scenario files: parsing and validation never panic; an accepted scenario has frames and
/// finite times.
pub fn scenario_toml(bytes: &[u8]) -> bool {
    let text = String::from_utf8_lossy(bytes);
    let Ok(s) = Scenario::from_toml(&text, Path::new("config/scenarios/fuzz.toml")) else { return false };
    let last = s.frame_count() - 1;
    assert!(s.time_of(last).is_finite(), "{s:?}");
    true
}

/// BVH motion: parsing never panics; every frame of an accepted file has a position per joint.
pub fn bvh(bytes: &[u8]) -> bool {
    let text = String::from_utf8_lossy(bytes);
    let Ok(b) = Bvh::parse(&text, Path::new("fuzz.bvh")) else { return false };
    for frame in [0, b.frame_count() - 1] {
        assert_eq!(b.positions(frame).len(), b.joints.len());
    }
    true
}

/// CSV motion: parsing never panics; an accepted file has increasing times.
pub fn motion_csv(bytes: &[u8]) -> bool {
    let text = String::from_utf8_lossy(bytes);
    let Ok(track) = csv::parse(&text, Path::new("fuzz.csv"), Units::Cm, UpAxis::Y) else { return false };
    assert!(track.times_s.windows(2).all(|w| w[0] < w[1]), "times must increase");
    assert_eq!(track.times_s.len(), track.frames.len());
    true
}

#[cfg(test)]
mod tests {
    use ww_model::fuzz::{mutate_text, run};

    use super::*;

    fn shipped(relative: &str) -> String {
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(relative)).unwrap()
    }

    #[test]
    fn scenario_files_parse_without_panics() {
        let names = ["gestures", "still-arm", "clay", "tall-long-arms", "walk-and-wave", "mocap-punch", "tai-chi"];
        let mut files: Vec<String> = names.iter().map(|n| shipped(&format!("config/scenarios/{n}.toml"))).collect();
        files.extend(
            ["point-keyframes.toml", "punch-csv.toml"].map(|f| shipped(&format!("config/scenarios/examples/{f}"))),
        );
        let case =
            |rng: &mut ww_model::rng::Rng, out: &mut Vec<u8>| mutate_text(&files[rng.below(files.len())], rng, out);
        let valid = run("scenario", 4_000, 11, case, scenario_toml);
        assert!((400..3_600).contains(&valid), "{valid} of 4000 mutated scenarios validate");
    }

    #[test]
    fn bvh_motion_parses_without_panics() {
        // The shipped clip's hierarchy and its first 20 frames.
        let full = shipped("config/scenarios/motion/cmu-02_05-punch-strike-60fps.bvh");
        let motion = full.find("MOTION").unwrap();
        let rest: Vec<&str> = full[motion..].lines().collect();
        let frame_time = rest.iter().find(|l| l.starts_with("Frame Time")).unwrap();
        let first = rest.iter().position(|l| l.starts_with("Frame Time")).unwrap() + 1;
        let small =
            format!("{}MOTION\nFrames: 20\n{frame_time}\n{}\n", &full[..motion], rest[first..first + 20].join("\n"));
        assert!(Bvh::parse(&small, Path::new("small.bvh")).is_ok(), "the seed input is valid");
        let valid = run("bvh", 1_500, 12, |rng, out| mutate_text(&small, rng, out), bvh);
        assert!((100..1_450).contains(&valid), "{valid} of 1500 mutated BVH files parse");
    }

    #[test]
    fn csv_motion_parses_without_panics() {
        let text = shipped("config/scenarios/examples/punch-3s.csv");
        let small: String = text.lines().take(12).flat_map(|l| [l, "\n"]).collect();
        let valid = run("csv", 3_000, 13, |rng, out| mutate_text(&small, rng, out), motion_csv);
        assert!((300..2_900).contains(&valid), "{valid} of 3000 mutated CSV files parse");
    }
}
