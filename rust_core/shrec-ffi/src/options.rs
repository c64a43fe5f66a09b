//! The parameters a host passes, as JSON (the C functions) or as a struct
//! plus JSON (the C++ API): the common ones by name, everything else of the
//! core's [`Params`] under `"params"`.

use crate::error::FfiError;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use shrec::{Inside, Method, Params};

/// Where an extraction's gradients come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GradientSource {
    /// The host's gradient array when it gives one, else reliable gradients.
    #[default]
    Auto,
    /// The host's gradient array (exact gradients, 3x3x3 neighbourhood).
    Input,
    /// Reliable gradients from the scalars (section 9; 7x7x7 neighbourhood).
    Reliable,
    /// Central differences of the scalars (7x7x7 neighbourhood).
    Central,
}

/// An extraction's options. Every field may be left out.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExtractOptions {
    /// The isovalue; the middle of the data range when not given.
    pub isovalue: Option<f64>,
    pub method: Method,
    pub gradients: GradientSource,
    /// k of the k x k x k gradient neighbourhood (3, 5, 7 or 9); 3 with the
    /// host's gradients, 7 with computed ones when not given.
    pub neighbourhood: Option<usize>,
    /// The paper's epsilon of section 6.1: singular values at most this
    /// fraction of the largest count as zero.
    pub singular_value_threshold: Option<f64>,
    pub inside: Inside,
    /// Any other field of the core's parameters, nested as in its JSON.
    pub params: Value,
    /// The volume is one z slab of a larger grid, and only the triangles its
    /// core layers own are wanted ([`shrec::extract_piece`]).
    pub piece: Option<PieceOptions>,
    /// Threads for this run's parallel stages (default: the process's pool,
    /// one per core).
    pub threads: Option<usize>,
    /// For tests of the boundary: panic when the core reports this stage.
    pub debug_panic_at_stage: Option<String>,
}

/// Where a piece lies in the whole grid. The volume's `dims[2]` vertex
/// layers are layers `first_layer..` of a grid of `whole_layers`; its
/// origin is the whole grid's. `isovalue` and `inside` (below or above)
/// must be given: one piece cannot decide them for the whole.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PieceOptions {
    pub whole_layers: usize,
    pub first_layer: usize,
    /// Cube layers `core[0]..core[1]` of the whole grid owned by this piece.
    pub core: [usize; 2],
}

/// A remesh's options.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RemeshOptions {
    /// Cubes along the longest side of the mesh's box (200 when neither this
    /// nor `voxel_size` is given).
    pub cubes: Option<usize>,
    /// Cube edge length in the mesh's units, instead of `cubes`.
    pub voxel_size: Option<f64>,
    pub method: Method,
    /// Half-width of the distance band in cubes (default: what the
    /// extraction reads).
    pub band_cubes: Option<f64>,
    pub params: Value,
    /// As [`ExtractOptions::threads`].
    pub threads: Option<usize>,
    pub debug_panic_at_stage: Option<String>,
}

/// Cubes along the longest side when a remesh names no resolution, as the
/// command line's `shrec remesh`.
pub const DEFAULT_REMESH_CUBES: usize = 200;

/// Parse a JSON options text; an empty text means every default.
pub fn parse<T: for<'de> Deserialize<'de> + Default>(text: &str) -> Result<T, FfiError> {
    if text.trim().is_empty() {
        return Ok(T::default());
    }
    serde_json::from_str(text).map_err(|e| FfiError::error(format!("options JSON: {e}")))
}

/// The core's defaults with the host's `"params"` laid over them, every key
/// checked against the defaults so that a misspelt one is an error rather
/// than silently ignored.
pub fn core_params(overrides: &Value) -> Result<Params, FfiError> {
    let mut base = serde_json::to_value(Params::default())
        .map_err(|e| FfiError::error(format!("internal: parameters to JSON: {e}")))?;
    lay_over(&mut base, overrides, "params")?;
    serde_json::from_value(base).map_err(|e| FfiError::error(format!("options JSON: params: {e}")))
}

fn lay_over(base: &mut Value, over: &Value, path: &str) -> Result<(), FfiError> {
    let over = match over {
        Value::Null => return Ok(()),
        Value::Object(m) => m,
        _ => {
            return Err(FfiError::error(format!(
                "options JSON: {path} must be an object"
            )))
        }
    };
    let Value::Object(base) = base else {
        return Err(FfiError::error(format!(
            "options JSON: {path} is not a group of parameters"
        )));
    };
    for (k, v) in over {
        let at = format!("{path}.{k}");
        let slot = base
            .get_mut(k)
            .ok_or_else(|| FfiError::error(format!("options JSON: unknown parameter {at}")))?;
        if v.is_object() && slot.is_object() {
            lay_over(slot, v, &at)?;
        } else {
            *slot = v.clone();
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_text_is_every_default() {
        assert_eq!(
            parse::<ExtractOptions>("  ").unwrap(),
            ExtractOptions::default()
        );
    }

    #[test]
    fn unknown_keys_are_named() {
        let e = parse::<ExtractOptions>(r#"{"isovalu": 1}"#).unwrap_err();
        assert!(
            e.message
                .starts_with("options JSON: unknown field `isovalu`"),
            "{}",
            e.message
        );
        let v: Value = serde_json::from_str(r#"{"merge": {"no_such": 1}}"#).unwrap();
        assert_eq!(
            core_params(&v).unwrap_err().message,
            "options JSON: unknown parameter params.merge.no_such"
        );
        let v: Value = serde_json::from_str(r#"{"isovert": 3}"#).unwrap();
        assert!(core_params(&v)
            .unwrap_err()
            .message
            .starts_with("options JSON: params:"));
    }

    #[test]
    fn nested_parameters_override_one_field() {
        let v: Value =
            serde_json::from_str(r#"{"isovert": {"singular_value_threshold": 0.25}}"#).unwrap();
        let p = core_params(&v).unwrap();
        assert_eq!(p.isovert.singular_value_threshold, 0.25);
        let mut expected = Params::default();
        expected.isovert.singular_value_threshold = 0.25;
        assert_eq!(p, expected);
    }
}
