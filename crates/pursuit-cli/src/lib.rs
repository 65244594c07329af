//! The pursuit command line.
