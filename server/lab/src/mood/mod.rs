//! The mood model's data and evaluation (the runtime model is `raybeat_core::mood`).
//!
//! * [`corpus`]    the rendered data set: features of every rendering
//! * [`calibrate`] fitting the energy and valence calibrations on the training rows
//! * [`dataset`]   the CSV of labelled feature rows and its fixed train/test split
//! * [`eval`]      held-out accuracy of the MLP and the baselines, key MIREX scores
//! * [`baselines`] logistic regression and nearest centroid, for comparison
//! * [`key_score`] the MIREX key score
//! * [`variants`]  tempo and key method comparison on the training renderings only
//! * [`autocorr_tempo`] the window autocorrelation tempo the features used before
//!   `raybeat_core::mood::window_tempo` (kept for the comparison in `variants`)

pub mod autocorr_tempo;
pub mod baselines;
pub mod calibrate;
pub mod corpus;
pub mod dataset;
pub mod eval;
pub mod key_score;
pub mod variants;
