//! What the benches share: the peak resident set of the process running them.

/// The peak resident set of this process, in bytes (VmHWM of `/proc/self/status`; NaN where
/// there is none).
pub fn peak_bytes() -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|k| k.parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb * 1024.0)
}
