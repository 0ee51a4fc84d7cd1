//! ww-tracker: head and hands from all cameras (thesis section 4.3, DESIGN.md section 7).
//!
//! [`tracker::Tracker`] runs the decomposed scheme (root, then both shoulders, then both
//! elbows, one scoring round each) or the whole-body scheme, over SISR particle
//! [`filter::Filter`]s on the [`spaces`]; the [`likelihood`] turns the cameras' pooled counts
//! into scores; [`lengths`] measures the user online; [`proposals`] draw some arm explorers
//! toward the places of the silhouettes' [`hull`] the estimate leaves unexplained. The arms keep
//! [`clearance`] of each other. Each [`round`] of scoring goes through a
//! transport; the network side ([`node`], [`transport`]) is separate, so the logic runs the same
//! against in-process agents.

pub mod clearance;
pub mod filter;
pub mod hull;
pub mod lengths;
pub mod likelihood;
pub mod node;
pub mod output;
pub mod particles;
pub mod proposals;
pub mod reach;
pub mod round;
mod scores;
pub mod smoothing;
pub mod spaces;
pub mod tracker;
pub mod transport;
