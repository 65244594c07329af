//! Analysis and figures.
