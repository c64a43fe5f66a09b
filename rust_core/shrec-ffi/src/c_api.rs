//! `extern "C"` functions for ctypes and C hosts (`include/shrec.h`).
//!
//! Every function runs inside [`guarded`], so no panic unwinds into the
//! caller; a failed call returns a status code and leaves its message in
//! [`shrec_last_error`] for the calling thread. Results live behind an opaque
//! handle that the caller copies out of into its own buffers and frees with
//! [`shrec_result_free`].

use crate::error::{guarded, FfiError, Status};
use crate::input::{ScalarType, VolumeInput};
use crate::options::{parse, ExtractOptions, RemeshOptions};
use crate::run::{self, Output};
use shrec::Progress;
use std::cell::RefCell;
use std::ffi::{c_char, c_int, c_void, CStr, CString};

/// Raised whenever the functions or their meaning change in a way a caller
/// compiled against an older `shrec.h` would notice.
pub const ABI_VERSION: u32 = 1;

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    // A message never holds a NUL of its own; one from a host's text is
    // shown as a space rather than cutting the message short.
    let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = text);
}

/// The result of a successful run.
#[derive(Debug)]
pub struct ShrecResult {
    output: Output,
    feature_kinds: Vec<u8>,
    stats_json: CString,
}

impl ShrecResult {
    fn new(output: Output) -> Self {
        let stats = serde_json::to_string(&output.stats).unwrap_or_default();
        Self {
            feature_kinds: output.feature_kinds(),
            stats_json: CString::new(stats).unwrap_or_default(),
            output,
        }
    }
}

/// The host's progress callback: `(user_data, stage, fraction)`, returning
/// non-zero to cancel.
pub type ProgressFn = Option<
    unsafe extern "C" fn(user_data: *mut c_void, stage: *const c_char, fraction: f64) -> c_int,
>;

struct CProgress {
    callback: ProgressFn,
    user_data: *mut c_void,
}

impl Progress for CProgress {
    fn report(&mut self, stage: &str, fraction: f64) -> bool {
        let Some(callback) = self.callback else {
            return true;
        };
        let stage = CString::new(stage).unwrap_or_default();
        // SAFETY: the host handed us this function and its user data for the
        // duration of the call we are inside; `stage` outlives the call.
        unsafe { callback(self.user_data, stage.as_ptr(), fraction) == 0 }
    }
}

/// The status of `r`, with its message kept for [`shrec_last_error`].
fn status_of<T>(r: &Result<T, FfiError>) -> c_int {
    match r {
        Ok(_) => {
            set_last_error("");
            Status::Ok as c_int
        }
        Err(e) => {
            set_last_error(&e.message);
            e.status as c_int
        }
    }
}

/// `len` elements at `ptr`, checked for null and alignment.
///
/// # Safety
/// A non-null `ptr` must point to `len` initialised elements that stay valid
/// and unchanged for the lifetime `'a` the caller picks (the current call).
unsafe fn borrowed<'a, T>(ptr: *const T, len: usize, what: &str) -> Result<&'a [T], FfiError> {
    if ptr.is_null() {
        return if len == 0 {
            Ok(&[])
        } else {
            Err(FfiError::invalid(format!("{what} is a null pointer")))
        };
    }
    if !ptr.is_aligned() {
        return Err(FfiError::invalid(format!(
            "{what} is not aligned to {} bytes",
            std::mem::align_of::<T>()
        )));
    }
    if len
        .checked_mul(std::mem::size_of::<T>())
        .is_none_or(|b| b > isize::MAX as usize)
    {
        return Err(FfiError::invalid(format!(
            "{what} of {len} elements is too large"
        )));
    }
    // SAFETY: non-null, aligned, within isize::MAX bytes; the caller vouches
    // for the length and validity (see this function's contract).
    Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
}

/// Three values at `ptr`.
///
/// # Safety
/// As [`borrowed`] with a length of 3.
unsafe fn triple<T: Copy>(ptr: *const T, what: &str) -> Result<[T; 3], FfiError> {
    // SAFETY: forwarded contract.
    let s = unsafe { borrowed(ptr, 3, what)? };
    if s.is_empty() {
        return Err(FfiError::invalid(format!("{what} is a null pointer")));
    }
    Ok([s[0], s[1], s[2]])
}

/// The options text at `ptr` (NULL: every default).
///
/// # Safety
/// A non-null `ptr` must point to a NUL-terminated string.
unsafe fn options_text<'a>(ptr: *const c_char) -> Result<&'a str, FfiError> {
    if ptr.is_null() {
        return Ok("");
    }
    // SAFETY: the caller's contract: a NUL-terminated string.
    unsafe { CStr::from_ptr(ptr) }
        .to_str()
        .map_err(|e| FfiError::invalid(format!("options JSON is not UTF-8: {e}")))
}

/// Run `job` with the host's callback and hand its result to the caller
/// through `out`.
///
/// # Safety
/// `out` must be null or point to writable storage for one pointer; the
/// callback and its user data as documented in `shrec.h`.
unsafe fn run_into(
    out: *mut *mut ShrecResult,
    callback: ProgressFn,
    user_data: *mut c_void,
    job: impl FnOnce(&mut dyn Progress) -> Result<Output, FfiError>,
) -> c_int {
    if out.is_null() {
        return status_of::<()>(&Err(FfiError::invalid(
            "result pointer (out) is a null pointer",
        )));
    }
    let mut sink = CProgress {
        callback,
        user_data,
    };
    let result = guarded(|| job(&mut sink)).map(|o| Box::into_raw(Box::new(ShrecResult::new(o))));
    let status = status_of(&result);
    // SAFETY: non-null (checked above) and the caller's to write.
    unsafe { *out = result.unwrap_or(std::ptr::null_mut()) };
    status
}

/// The ABI version of this library ([`ABI_VERSION`]).
#[no_mangle]
pub extern "C" fn shrec_abi_version() -> u32 {
    ABI_VERSION
}

/// The library's version, e.g. "0.1.0"; a static string.
#[no_mangle]
pub extern "C" fn shrec_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// The message of the last failed call on this thread ("" after a success);
/// valid until the next call of this library on this thread.
#[no_mangle]
pub extern "C" fn shrec_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// Extract the isosurface of a borrowed volume. See `shrec.h`.
///
/// # Safety
/// Pointers as documented in `shrec.h`: each non-null one valid for the
/// number of elements given, for the duration of the call.
#[no_mangle]
pub unsafe extern "C" fn shrec_extract(
    scalars: *const c_void,
    scalar_count: usize,
    scalar_type: c_int,
    dims: *const usize,
    spacing: *const f64,
    origin: *const f64,
    gradients: *const f32,
    gradient_count: usize,
    options_json: *const c_char,
    progress: ProgressFn,
    user_data: *mut c_void,
    out: *mut *mut ShrecResult,
) -> c_int {
    let job = |sink: &mut dyn Progress| {
        let scalar_type = ScalarType::from_code(scalar_type)?;
        let bytes = scalar_count
            .checked_mul(scalar_type.size())
            .ok_or_else(|| FfiError::invalid("scalar array is too large"))?;
        // SAFETY (all four): the caller's contract in shrec.h.
        let volume = VolumeInput {
            bytes: unsafe { borrowed(scalars.cast::<u8>(), bytes, "scalar array")? },
            scalar_type,
            dims: unsafe { triple(dims, "dims")? },
            spacing: unsafe { triple(spacing, "spacing")? },
            origin: unsafe { triple(origin, "origin")? },
        };
        if volume.bytes.is_empty() {
            return Err(FfiError::invalid("scalar array is empty or a null pointer"));
        }
        // SAFETY: the caller's contract in shrec.h.
        let gradients = unsafe { borrowed(gradients, gradient_count, "gradient array")? };
        let gradients = (!gradients.is_empty()).then_some(gradients);
        // SAFETY: the caller's contract in shrec.h.
        let options: ExtractOptions = parse(unsafe { options_text(options_json)? })?;
        run::extract(&volume, gradients, &options, sink)
    };
    // SAFETY: the caller's contract in shrec.h.
    unsafe { run_into(out, progress, user_data, job) }
}

/// The path at `ptr` (NULL: none).
///
/// # Safety
/// A non-null `ptr` must point to a NUL-terminated string.
unsafe fn path_arg<'a>(
    ptr: *const c_char,
    what: &str,
) -> Result<Option<&'a std::path::Path>, FfiError> {
    if ptr.is_null() {
        return Ok(None);
    }
    // SAFETY: the caller's contract: a NUL-terminated string.
    let text = unsafe { CStr::from_ptr(ptr) }
        .to_str()
        .map_err(|e| FfiError::invalid(format!("{what} is not UTF-8: {e}")))?;
    Ok(Some(std::path::Path::new(text)))
}

/// Extract the isosurface of a NRRD file. See `shrec.h`.
///
/// # Safety
/// Strings as documented in `shrec.h`.
#[no_mangle]
pub unsafe extern "C" fn shrec_extract_file(
    path: *const c_char,
    gradient_path: *const c_char,
    options_json: *const c_char,
    progress: ProgressFn,
    user_data: *mut c_void,
    out: *mut *mut ShrecResult,
) -> c_int {
    let job = |sink: &mut dyn Progress| {
        // SAFETY (all three): the caller's contract in shrec.h.
        let path = unsafe { path_arg(path, "path")? }
            .ok_or_else(|| FfiError::invalid("path is a null pointer"))?;
        let gradient_path = unsafe { path_arg(gradient_path, "gradient path")? };
        let options: ExtractOptions = parse(unsafe { options_text(options_json)? })?;
        run::extract_file(path, gradient_path, &options, sink)
    };
    // SAFETY: the caller's contract in shrec.h.
    unsafe { run_into(out, progress, user_data, job) }
}

/// Rebuild a borrowed triangle mesh with sharp features kept. See `shrec.h`.
///
/// # Safety
/// Pointers as documented in `shrec.h`.
#[no_mangle]
pub unsafe extern "C" fn shrec_remesh(
    positions: *const f32,
    position_count: usize,
    triangles: *const u32,
    index_count: usize,
    options_json: *const c_char,
    progress: ProgressFn,
    user_data: *mut c_void,
    out: *mut *mut ShrecResult,
) -> c_int {
    let job = |sink: &mut dyn Progress| {
        // SAFETY (all three): the caller's contract in shrec.h.
        let positions = unsafe { borrowed(positions, position_count, "position array")? };
        let triangles = unsafe { borrowed(triangles, index_count, "triangle index array")? };
        let options: RemeshOptions = parse(unsafe { options_text(options_json)? })?;
        run::remesh(positions, triangles, &options, sink)
    };
    // SAFETY: the caller's contract in shrec.h.
    unsafe { run_into(out, progress, user_data, job) }
}

/// The result behind `r`, or the error for a null handle.
///
/// # Safety
/// `r` must be null or a handle from this library not yet freed.
unsafe fn handle<'a>(r: *const ShrecResult) -> Result<&'a ShrecResult, FfiError> {
    // SAFETY: the caller's contract: a live handle or null.
    unsafe { r.as_ref() }.ok_or_else(|| FfiError::invalid("result handle is a null pointer"))
}

/// Copy the part `data` of the result behind `r` into the caller's buffer
/// of `len` elements.
///
/// # Safety
/// `r` must be null or a live handle; `buffer` null or valid for writing
/// `len` elements.
unsafe fn copy_out<T: Copy>(
    r: *const ShrecResult,
    data: impl FnOnce(&ShrecResult) -> &[T],
    buffer: *mut T,
    len: usize,
    what: &str,
) -> c_int {
    let r = guarded(|| {
        // SAFETY: the caller's contract.
        let data = data(unsafe { handle(r) }?);
        if len < data.len() {
            return Err(FfiError::invalid(format!(
                "{what} buffer holds {len} values, the mesh needs {}",
                data.len()
            )));
        }
        if data.is_empty() {
            return Ok(());
        }
        if buffer.is_null() {
            return Err(FfiError::invalid(format!(
                "{what} buffer is a null pointer"
            )));
        }
        if !buffer.is_aligned() {
            return Err(FfiError::invalid(format!("{what} buffer is not aligned")));
        }
        // SAFETY: the buffer is non-null, aligned and holds at least
        // `data.len()` elements (caller's contract); it cannot overlap our
        // own allocation.
        unsafe { std::ptr::copy_nonoverlapping(data.as_ptr(), buffer, data.len()) };
        Ok(())
    });
    status_of(&r)
}

/// Number of vertices of the result's mesh (0 for a null handle).
///
/// # Safety
/// `r` must be null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn shrec_result_vertex_count(r: *const ShrecResult) -> usize {
    // SAFETY: the caller's contract.
    unsafe { handle(r) }.map_or(0, |r| r.output.mesh.num_vertices())
}

/// Number of triangles of the result's mesh (0 for a null handle).
///
/// # Safety
/// `r` must be null or a live handle.
#[no_mangle]
pub unsafe extern "C" fn shrec_result_triangle_count(r: *const ShrecResult) -> usize {
    // SAFETY: the caller's contract.
    unsafe { handle(r) }.map_or(0, |r| r.output.mesh.num_triangles())
}

/// Copy the positions (x, y, z per vertex) into `buffer` of `len` floats.
///
/// # Safety
/// `r` a live handle or null; `buffer` valid for `len` floats.
#[no_mangle]
pub unsafe extern "C" fn shrec_result_copy_positions(
    r: *const ShrecResult,
    buffer: *mut f32,
    len: usize,
) -> c_int {
    // SAFETY: the caller's contract.
    unsafe {
        copy_out(
            r,
            |r| r.output.mesh.positions.as_flattened(),
            buffer,
            len,
            "position",
        )
    }
}

/// Copy the triangles (three vertex indices each, counter-clockwise seen
/// from outside) into `buffer` of `len` indices.
///
/// # Safety
/// `r` a live handle or null; `buffer` valid for `len` indices.
#[no_mangle]
pub unsafe extern "C" fn shrec_result_copy_triangles(
    r: *const ShrecResult,
    buffer: *mut u32,
    len: usize,
) -> c_int {
    // SAFETY: the caller's contract.
    unsafe {
        copy_out(
            r,
            |r| r.output.mesh.triangles.as_flattened(),
            buffer,
            len,
            "triangle",
        )
    }
}

/// Copy the feature kind of each vertex (0 smooth, 1 edge, 2 corner).
///
/// # Safety
/// `r` a live handle or null; `buffer` valid for `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn shrec_result_copy_feature_kinds(
    r: *const ShrecResult,
    buffer: *mut u8,
    len: usize,
) -> c_int {
    // SAFETY: the caller's contract.
    unsafe { copy_out(r, |r| &r.feature_kinds, buffer, len, "feature kind") }
}

/// The statistics as JSON: copies at most `len - 1` bytes and a NUL into
/// `buffer` and returns the text's full length (without the NUL), so a
/// first call with `len` 0 asks for the size.
///
/// # Safety
/// `r` a live handle or null; `buffer` null or valid for `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn shrec_result_stats_json(
    r: *const ShrecResult,
    buffer: *mut c_char,
    len: usize,
) -> usize {
    // SAFETY: the caller's contract.
    let Ok(r) = (unsafe { handle(r) }) else {
        return 0;
    };
    let text = r.stats_json.as_bytes();
    if !buffer.is_null() && len > 0 {
        let n = text.len().min(len - 1);
        // SAFETY: `buffer` holds `len > n` bytes (caller's contract).
        unsafe {
            std::ptr::copy_nonoverlapping(text.as_ptr().cast::<c_char>(), buffer, n);
            *buffer.add(n) = 0;
        }
    }
    text.len()
}

/// Free a result (null is fine).
///
/// # Safety
/// `r` must be null or a handle from this library, not freed before.
#[no_mangle]
pub unsafe extern "C" fn shrec_result_free(r: *mut ShrecResult) {
    if !r.is_null() {
        // SAFETY: made by Box::into_raw in `deliver` and not freed before
        // (caller's contract). Dropping cannot panic.
        drop(unsafe { Box::from_raw(r) });
    }
}
