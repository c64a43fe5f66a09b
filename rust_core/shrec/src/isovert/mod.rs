//! Isosurface vertex locations (section 6).
