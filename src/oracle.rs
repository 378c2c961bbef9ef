//! The CPU oracle (to be written).
