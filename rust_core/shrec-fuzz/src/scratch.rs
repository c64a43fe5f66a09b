//! A scratch folder per thread for the harnesses that need files: the slab
//! reader and the NRRD writers only work on paths.

use std::path::{Path, PathBuf};

thread_local! {
    static DIR: PathBuf = create();
}

fn create() -> PathBuf {
    // Process and thread in the name: fuzzer workers and test threads must
    // not read each other's files.
    let thread = format!("{:?}", std::thread::current().id());
    let thread: String = thread.chars().filter(char::is_ascii_digit).collect();
    let dir = std::env::temp_dir().join(format!("shrec-fuzz-{}-{thread}", std::process::id()));
    std::fs::create_dir_all(&dir)
        .unwrap_or_else(|e| panic!("cannot create scratch folder {}: {e}", dir.display()));
    dir
}

/// Calls `f` with this thread's scratch folder.
pub(crate) fn with_dir<T>(f: impl FnOnce(&Path) -> T) -> T {
    DIR.with(|d| {
        // Made again after [`remove`], for a caller that goes on.
        if !d.is_dir() {
            std::fs::create_dir_all(d)
                .unwrap_or_else(|e| panic!("cannot create scratch folder {}: {e}", d.display()));
        }
        f(d)
    })
}

/// Removes this thread's scratch folder (the replay test cleans up; a
/// fuzzer process leaves its folder, which holds only its last inputs).
pub fn remove() {
    DIR.with(|d| {
        let _ = std::fs::remove_dir_all(d);
    });
}
