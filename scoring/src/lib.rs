//! ww-scoring: particle scoring against one camera's feature image (DESIGN.md section 5).
//!
//! Per frame, once: [`FeatureMaps`] (an exact distance transform of the feature pixels, and row
//! prefix sums of the feature, the distance and the "matched" flag). Per particle and part:
//! [`Scorer`] walks the rows the part's outline conic spans, counting inside and boundary runs
//! with prefix lookups, so a part costs O(rows) instead of O(area); [`reference`] is the
//! per-pixel definition it reproduces exactly. The hull probe's cells can be only classified
//! ([`classify`]): most from two pixel boxes around their outline, the rest counted.

pub mod classify;
pub mod dt;
pub mod maps;
pub mod reference;
mod runs;
pub mod score;
mod shared;
#[cfg(test)]
mod tests;

pub use maps::{DIST_SCALE, FeatureMaps};
pub use score::Scorer;
