//! Merging isosurface vertices with feature vertices (section 8).
