//! Per-cube gradient selection (section 9).
