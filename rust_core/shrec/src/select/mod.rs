//! Selection of 0D and 1D feature cubes (section 7).
