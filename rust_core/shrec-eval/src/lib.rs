//! The measuring instrument of shrec: synthetic volumes with exact values and
//! gradients and their ideal meshes (SHREC paper section 13.1), the metrics of
//! sections 12 and 13.3, and the benchmark suite runner.

pub mod families;
pub mod metrics;
pub mod suite;
pub mod vec3;
