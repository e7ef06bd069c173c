//! Resource bounds: how much memory `pwac` lets itself use, and what the big structures cost.
//!
//! A run that asks for too much (a high `--order`, a fine `--inputs-grid`, a huge
//! `--max-transitions`) must stop with a diagnostic before it allocates, not be killed by the
//! allocator (`memory allocation … failed`, SIGABRT). The allocator cannot be asked politely,
//! so the construction estimates its memory from the counts it keeps anyway (cells,
//! transitions, input classes) with the per-item costs below, and stops when the estimate
//! passes the budget. The default budget is half of what the process may use: the smallest
//! of the physical memory, the address-space limit (`ulimit -v`) and the cgroup limit.

/// Estimated bytes per transition while A_M is built and solved: the transition (32 bytes),
/// its input set (shared with every transition, class and controller entry that has the same
/// one, `polytope::SharedPolytopes`) and below the last order its pair with its Bisim set.
/// Measured peak RSS per transition of the build (`cargo bench --bench memory`): 157 bytes
/// on the 2-D polygon kernel (`examples/pola2013.pwa` at order 6: 1,262,546 transitions,
/// 198 MB), 93 on a 3-D engine build whose input sets repeat (uniform order 2 of
/// `benches/data/nd/mpt_pwa3d_w.pwa`: 558,826 transitions, 52 MB), and 428 at order 2 of a
/// random 4-D two-input system where nearly every input set is distinct
/// (`tests/nd/r21_missing_pairs.pwa`); the estimate takes the worst and rounds up.
pub const BYTES_PER_TRANSITION: usize = 512;

/// Estimated bytes per cell of one order: its polytope, box and key, its pre-sets per mode
/// and its emitted `Cell` (exits included).
pub const BYTES_PER_CELL: usize = 4096;

/// Estimated bytes per (cell, input class) pair of the game: the class's successor set
/// (a few cell ids) and its polytope.
pub const BYTES_PER_CLASS_ENTRY: usize = 256;

/// Estimated bytes per product state `(cell, automaton state)` of the game: its rank, and
/// for a winning one its entry (the input polytopes of its allowed classes and its
/// successors). Measured peaks: `F a0 & … & F a11` and `F a0 & … & F a15` on the 16 cells
/// of `benches/data/grid16.pwa` (65,536 and 1,048,576 product states, nearly all winning)
/// take about 1.8 and 2.3 KB per product state.
pub const BYTES_PER_PRODUCT_STATE: usize = 2048;

/// Used when the machine's memory cannot be read (not Linux, no `/proc`).
pub const FALLBACK_MEMORY: usize = 8 << 30;

/// The smallest `--max-memory` accepted: below it not even the small examples fit.
pub const MIN_MAX_MEMORY: usize = 16 << 20;

/// The default memory budget: half of the memory this process may use (see the module
/// comment), so that what the estimates miss (allocator slack, thread stacks, the output
/// being written) still fits.
pub fn default_max_memory() -> usize {
    usable_memory() / 2
}

/// The smallest of the physical memory, the address-space limit and the cgroup v2 limit,
/// or [`FALLBACK_MEMORY`] when none can be read.
pub fn usable_memory() -> usize {
    let mut best: Option<usize> = None;
    let mut take = |v: Option<usize>| {
        if let Some(v) = v {
            best = Some(best.map_or(v, |b| b.min(v)));
        }
    };
    take(meminfo_total());
    take(address_space_limit());
    take(cgroup_limit());
    best.unwrap_or(FALLBACK_MEMORY)
}

/// `MemTotal` of `/proc/meminfo`, in bytes.
fn meminfo_total() -> Option<usize> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kb: usize = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

/// The soft "Max address space" of `/proc/self/limits` (what `ulimit -v` sets), in bytes.
fn address_space_limit() -> Option<usize> {
    let text = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = text.lines().find(|l| l.starts_with("Max address space"))?;
    let soft = line
        .trim_start_matches("Max address space")
        .split_whitespace()
        .next()?;
    soft.parse().ok()
}

/// `memory.max` of the process's cgroup (v2), in bytes; `None` when unlimited or unknown.
fn cgroup_limit() -> Option<usize> {
    let text = std::fs::read_to_string("/sys/fs/cgroup/memory.max").ok()?;
    text.trim().parse().ok()
}

/// Bytes as a short human-readable figure in binary units (`1.5 GiB`, `300 MiB`), the units
/// `--max-memory` reads.
pub fn human_bytes(b: usize) -> String {
    let f = b as f64;
    if b >= 1 << 30 {
        format!("{:.1} GiB", f / (1u64 << 30) as f64)
    } else if b >= 1 << 20 {
        format!("{:.0} MiB", f / (1u64 << 20) as f64)
    } else if b >= 1 << 10 {
        format!("{:.0} KiB", f / 1024.0)
    } else {
        format!("{b} bytes")
    }
}

/// Parses a size such as `4G`, `512M`, `800000K` or `1073741824` (binary units, case
/// insensitive, an optional trailing `B`).
pub fn parse_size(s: &str) -> Result<usize, String> {
    let t = s.trim();
    let t = t
        .strip_suffix(['b', 'B'])
        .filter(|r| r.ends_with(|c: char| c.is_ascii_alphabetic()))
        .unwrap_or(t);
    let (num, shift) = match t.chars().last() {
        Some('k' | 'K') => (&t[..t.len() - 1], 10),
        Some('m' | 'M') => (&t[..t.len() - 1], 20),
        Some('g' | 'G') => (&t[..t.len() - 1], 30),
        Some('t' | 'T') => (&t[..t.len() - 1], 40),
        _ => (t, 0),
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a size (use e.g. `4G`, `512M`)"))?;
    let bytes = v * (1u64 << shift) as f64;
    if !(bytes.is_finite() && bytes >= 0.0) || bytes > usize::MAX as f64 {
        return Err(format!("`{s}` is not a size (use e.g. `4G`, `512M`)"));
    }
    Ok(bytes as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_in_binary_units() {
        assert_eq!(parse_size("4G"), Ok(4 << 30));
        assert_eq!(parse_size("512m"), Ok(512 << 20));
        assert_eq!(parse_size("1.5GB"), Ok(3 << 29));
        assert_eq!(parse_size("1000"), Ok(1000));
        assert_eq!(parse_size("10K"), Ok(10240));
        assert!(parse_size("lots").is_err());
        assert!(parse_size("-1G").is_err());
    }

    #[test]
    fn the_default_budget_is_half_of_a_positive_limit() {
        let u = usable_memory();
        assert!(u > 0);
        assert_eq!(default_max_memory(), u / 2);
    }
}
