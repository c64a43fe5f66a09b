//! The C ABI that every host uses.
//!
//! - [`bridge`]: the C++ API, a `cxx` bridge (`shrec/shrec.hpp`), for the
//!   VTK filter, the ParaView plugin and the MeshLab plugin, which link the
//!   staticlib.
//! - [`c_api`]: `extern "C"` functions (`shrec.h`) for ctypes (the Blender
//!   addon loads the cdylib) and C programs.
//!
//! Both take borrowed buffers (a volume's samples in any of six types, its
//! optional gradients, or a triangle mesh), convert them in one pass, run
//! the core ([`run`]) and hand back the mesh and its statistics. Both catch
//! every panic ([`error::guarded`]) and report errors with the core's
//! message; a cancelled run has its own status and the message "cancelled".
//!
//! This is the only crate of the workspace with `unsafe` code: reading the
//! host's pointers in [`c_api`]. Each block states why it is sound.
#![allow(unsafe_code)]

pub mod bridge;
pub mod c_api;
pub mod error;
pub mod input;
pub mod options;
pub mod run;
pub mod worker;

pub use error::{FfiError, Status};
