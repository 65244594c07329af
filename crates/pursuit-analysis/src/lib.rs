//! The paper's behaviour analysis of pursuit-evasion games, and its figures.
//!
//! [`taxonomy`] labels single and cooperative pursuit actions (Eqs. 26-30), [`labels`] applies
//! it to games, [`behaviours`] finds organised action sequences, [`features`] and [`cluster`]
//! group games into clusters that [`strategies`] names, [`analysis`] runs it all,
//! [`outputs`] writes it out and [`tables`] reads back what other stages need; [`figures`]
//! draws the paper's figures with `pursuit-plot`. (Numbers over seeds and their intervals are
//! the sweep model's, `pursuit::uncertainty`.)

pub mod analysis;
pub mod behaviours;
pub mod cluster;
mod distinct;
pub mod features;
pub mod figures;
pub mod kmeans;
pub mod labels;
pub mod neighbours;
pub mod outputs;
mod sparse;
pub mod strategies;
pub mod tables;
pub mod taxonomy;
pub mod tsne;
