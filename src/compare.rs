//! Image comparison (to be written).
