//! How much memory a whole-volume extraction needs and how much the machine
//! has, so that a volume too large to hold is extracted block by block
//! instead of being killed by the kernel's OOM killer half way.

use std::path::Path;

/// Working memory per grid vertex of a whole-volume extraction beyond the
/// file's own bytes: the f32 scalars (4), the gradients read or computed
/// (12), the reliable gradients' scratch and the per-vertex tables of the
/// cube scan (16).
pub const WHOLE_BYTES_PER_VERTEX: usize = 32;

/// Overrides the memory the machine reports as available (bytes, or with K,
/// M or G): for tests, and for a job that must leave room to others.
pub const AVAILABLE_MEMORY_VAR: &str = "SHREC_AVAILABLE_MEMORY";

/// Share of the available memory a blocked extraction chosen here may use.
const BUDGET_SHARE: f64 = 0.75;

/// About what extracting the NRRD file at `path` whole takes: the file read
/// into memory, its samples decoded, and [`WHOLE_BYTES_PER_VERTEX`] per
/// vertex. None when the header cannot be read (the reader then says why).
pub fn whole_extraction_bytes(path: &Path) -> Option<usize> {
    let reader = shrec_io::NrrdSlabReader::open(path).ok()?;
    let file = std::fs::metadata(path).ok()?.len() as usize;
    let vertices = reader.grid().num_vertices();
    let samples = vertices.saturating_mul(reader.scalar_type().size_bytes());
    Some(
        file.saturating_add(samples)
            .saturating_add(vertices.saturating_mul(WHOLE_BYTES_PER_VERTEX)),
    )
}

/// The memory this process can still take: [`AVAILABLE_MEMORY_VAR`] if set,
/// otherwise the smaller of the kernel's MemAvailable and what the control
/// group's limit leaves. None when neither can be read.
pub fn available_bytes() -> Result<Option<usize>, String> {
    if let Ok(v) = std::env::var(AVAILABLE_MEMORY_VAR) {
        return crate::commands::parse_bytes(&v)
            .map(Some)
            .map_err(|e| format!("{AVAILABLE_MEMORY_VAR}: {e}"));
    }
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok().and_then(|s| {
        s.lines()
            .find_map(|l| l.strip_prefix("MemAvailable:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<usize>().ok())
            .map(|kb| kb.saturating_mul(1024))
    });
    let read = |p: &str| -> Option<usize> { std::fs::read_to_string(p).ok()?.trim().parse().ok() };
    let cgroup = read("/sys/fs/cgroup/memory.max")
        .map(|max| max.saturating_sub(read("/sys/fs/cgroup/memory.current").unwrap_or(0)));
    Ok(match (meminfo, cgroup) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    })
}

/// The budget for a blocked extraction when `needed` bytes do not fit in
/// `available`, or None when they do.
pub fn budget_when_short(needed: usize, available: usize) -> Option<usize> {
    (needed > available).then_some((available as f64 * BUDGET_SHARE) as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_budget_only_when_memory_is_short() {
        assert_eq!(budget_when_short(100, 200), None);
        assert_eq!(budget_when_short(400, 200), Some(150));
    }
}
