//! ww-eval: `ww eval`. A scenario replayed in lockstep through in-process camera agents (the
//! same pipeline and scoring service as `ww agent`) and the tracker, every frame measured
//! against the synthetic booth's truth with the thesis's measures, reported beside the
//! thesis's own numbers, as JSON and as plots; and each stage's CPU a frame ([`budget`]).

pub mod budget;
pub mod local;
pub mod metrics;
pub mod plot;
pub mod report;
pub mod run;
