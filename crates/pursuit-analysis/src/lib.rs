//! Analysis and figures of pursuit-evasion games.
//!
//! Now: [`render`], one game drawn in the paper's style as PNG and SVG, and [`figures`] of
//! measured results. The action taxonomy,
//! behaviours, clustering and strategies of the paper come in this crate too.

pub mod analysis;
pub mod behaviours;
pub mod cluster;
pub mod features;
pub mod figure;
pub mod figures;
pub mod labels;
pub mod render;
pub mod report;
pub mod strategies;
pub mod taxonomy;
