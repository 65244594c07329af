//! Figures for every crate: one [`figure::Figure`] mechanism that writes PNG and SVG (fonts
//! embedded), the colours all figures share, one game drawn as the paper draws trajectories (a 3-D game in perspective beside its
//! three projections),
//! the learning curves of a training run and the exploitability figure.
//!
//! It depends on the game crate only, so training, the solver's commands and the analysis
//! all draw with it without depending on one another; the analysis figures (Figs. 6-13) live
//! in `pursuit-analysis`, beside what they show.

pub mod bars;
pub mod colours;
pub mod curves;
pub mod distribution;
pub mod exploit;
pub mod figure;
pub mod inspect;
pub mod render;
pub mod render3d;
