//! Per-cube gradient selection (section 9).

pub mod select;

pub use select::{
    check_neighbourhood, plane_at, GradientPlane, GradientSelector, EXACT_GRADIENT_NEIGHBOURHOOD,
    PLANE_BOX_HALF_WIDTH,
};
