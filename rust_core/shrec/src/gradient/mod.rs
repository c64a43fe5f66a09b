//! Per-cube gradient selection (section 9).

pub mod estimate;
pub mod select;

pub use estimate::{
    central_differences, reliable_gradients, reliable_gradients_for_extraction,
    reliable_gradients_near, ReliabilityTest, ReliableParams,
};
pub use select::{
    check_neighbourhood, plane_at, GradientPlane, GradientSelector, DEFAULT_COMPUTED_NEIGHBOURHOOD,
    EXACT_GRADIENT_NEIGHBOURHOOD, PLANE_BOX_HALF_WIDTH,
};
