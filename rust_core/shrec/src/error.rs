//! The one error type of the algorithm crate.

use thiserror::Error;

/// Everything that can go wrong inside the algorithm. Messages name the
/// offending value so a host can show them as they are.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    #[error("grid has {value} vertices along {axis}; at least 2 are needed")]
    GridTooThin { axis: char, value: usize },
    #[error("spacing along {axis} is {value}; it must be a positive finite number")]
    BadSpacing { axis: char, value: f64 },
    #[error("origin along {axis} is {value}; it must be finite")]
    BadOrigin { axis: char, value: f64 },
    #[error("grid dimensions {dims:?} overflow the addressable number of vertices")]
    DimsOverflow { dims: [usize; 3] },
    #[error("{what} has {got} values, expected {expected} (one per grid vertex)")]
    WrongLength {
        what: &'static str,
        got: usize,
        expected: usize,
    },
    #[error("a window of {values} scalars from layer {first} is not at least two whole layers of {layer} vertices within the grid's {layers}")]
    BadWindow {
        first: usize,
        values: usize,
        layer: usize,
        layers: usize,
    },
    #[error("{method} is not a dual method; blocked extraction needs one (shrec, mergesharp, dc or dualmc)")]
    NotDual { method: &'static str },
    #[error("reading the volume: {message}")]
    Source { message: String },
    #[error("a memory budget of {} is too small: the thinnest block and the mesh need about {}", ByteSize(*budget), ByteSize(*needed))]
    MemoryBudget { budget: usize, needed: usize },
    #[error("blocks disagree at cube layer {layer} with a halo of {halo} layers: the volume needs a wider halo")]
    BlockSeam { layer: usize, halo: usize },
    #[error("scalar value at vertex ({i}, {j}, {k}) is {value}; every scalar must be finite")]
    NonFiniteScalar {
        i: usize,
        j: usize,
        k: usize,
        value: f32,
    },
    #[error("isovalue {value} is not finite")]
    NonFiniteIsovalue { value: f64 },
    #[error("isovalue {value} is outside the data range [{min}, {max}]: the isosurface is empty")]
    IsovalueOutOfRange { value: f64, min: f64, max: f64 },
    #[error("the isosurface at isovalue {value} is empty (no active cube)")]
    EmptySurface { value: f64 },
    #[error("the mesh would have {count} vertices, more than 32-bit indices can address")]
    TooManyVertices { count: usize },
    #[error(
        "gradient neighbourhood k = {k} is not supported: k must be 3, 5, 7 or 9 (section 11)"
    )]
    UnsupportedNeighbourhood { k: usize },
    #[error("method {method} needs gradients: give a gradient volume on the same grid")]
    MissingGradients { method: &'static str },
    #[error("every gradient vector is zero or not finite, so none gives a direction: give the gradients of these scalars, or have them computed from the scalars (reliable or central)")]
    NoUsableGradients,
    #[error(
        "method {method} has no selection or merging stages to trace; use shrec or mergesharp"
    )]
    NoTrace { method: &'static str },
    #[error("a piece of a distributed extraction needs inside \"below\" or \"above\", resolved over the whole grid")]
    UnresolvedInside,
    #[error("piece core cube layers {}..{} are not within the held cube layers {}..{} of {layers}", core.0, core.1, held.0, held.1)]
    BadPieceCore {
        core: (usize, usize),
        held: (usize, usize),
        layers: usize,
    },
    #[error("cancelled")]
    Cancelled,
}

pub type Result<T> = std::result::Result<T, Error>;

/// A byte count in the unit a person reads at a glance: whole MiB from 1 MiB
/// on (as `--max-memory` is usually given), KiB or bytes below, where whole
/// MiB would print a budget of 0. Shared by the memory messages of the core
/// and its front ends, so one run never says the same size two ways.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ByteSize(pub usize);

impl std::fmt::Display for ByteSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            b if b >= 1 << 20 => write!(f, "{} MiB", b >> 20),
            b if b >= 1 << 10 => write!(f, "{} KiB", b >> 10),
            b => write!(f, "{b} bytes"),
        }
    }
}
