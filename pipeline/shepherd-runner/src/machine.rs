//! The machine a report is generated on, as the report states it: CPU model (from
//! `/proc/cpuinfo`), logical CPUs, and total memory (from `/proc/meminfo`). Parts that
//! cannot be read are left out.

/// E.g. `Intel(R) Xeon(R) Processor, 2 logical CPUs, 23.5 GiB RAM (linux x86_64)`.
pub fn describe() -> String {
    let mut parts = Vec::new();
    if let Some(model) = proc_field("/proc/cpuinfo", "model name") {
        parts.push(model);
    }
    if let Ok(n) = std::thread::available_parallelism() {
        parts.push(format!("{n} logical CPUs"));
    }
    if let Some(kib) = proc_field("/proc/meminfo", "MemTotal")
        .and_then(|v| v.split_whitespace().next()?.parse::<f64>().ok())
    {
        parts.push(format!("{:.1} GiB RAM", kib / (1024.0 * 1024.0)));
    }
    format!(
        "{} ({} {})",
        parts.join(", "),
        std::env::consts::OS,
        std::env::consts::ARCH
    )
}

/// The value of the first `key : value` line of a `/proc` file.
fn proc_field(path: &str, key: &str) -> Option<String> {
    let text = std::fs::read_to_string(path).ok()?;
    text.lines().find_map(|line| {
        let (k, v) = line.split_once(':')?;
        (k.trim() == key).then(|| v.trim().to_string())
    })
}
