//! The memory limit of a computation and how a refusal reads: [`memory_limit`] (from
//! [`MEMORY_LIMIT_ENV`] or the machine's memory, [`machine_memory`]) and the text of an
//! estimate's components ([`breakdown`], [`too_large`]) with units ([`crate::size`]).

use crate::error::CliError;
use crate::size::{format_bytes, parse_size, GIB};

/// The environment variable that sets the memory limit of a computation: a number of bytes
/// or a size such as `8GiB` or `512MiB` ([`parse_size`]). Without it the limit is half the
/// machine's memory (`MemTotal` of `/proc/meminfo`), or 8 GiB when that cannot be read. A
/// spec whose estimated memory exceeds it is refused (exit 2) unless `--force` is given.
pub const MEMORY_LIMIT_ENV: &str = "HB_MEMORY_LIMIT";

/// The memory limit used when the machine's memory cannot be read.
pub const FALLBACK_MEMORY_LIMIT: u64 = 8 * GIB;

/// The memory limit of a computation, with where it comes from (for messages).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MemoryLimit {
    /// The limit in bytes.
    pub bytes: u64,
    /// Where it comes from, e.g. `half this machine's memory`.
    pub origin: String,
}

/// The memory limit: [`MEMORY_LIMIT_ENV`] if set, else half of the machine's memory, else
/// [`FALLBACK_MEMORY_LIMIT`]. An unreadable value of the variable is a usage error.
pub fn memory_limit() -> Result<MemoryLimit, CliError> {
    if let Some(value) = std::env::var_os(MEMORY_LIMIT_ENV) {
        let text = value.to_string_lossy();
        return match parse_size(&text) {
            Some(bytes) => Ok(MemoryLimit {
                bytes,
                origin: format!("set by {MEMORY_LIMIT_ENV}"),
            }),
            None => Err(CliError::Usage(format!(
                "{MEMORY_LIMIT_ENV}={text}: expected a number of bytes or a size such as 8GiB \
                 or 512MiB"
            ))),
        };
    }
    Ok(match machine_memory() {
        Some(total) => MemoryLimit {
            bytes: total / 2,
            origin: "half this machine's memory".to_string(),
        },
        None => MemoryLimit {
            bytes: FALLBACK_MEMORY_LIMIT,
            origin: "the default, as this machine's memory is unknown".to_string(),
        },
    })
}

/// The machine's total memory from `/proc/meminfo` (`MemTotal`), if it can be read.
pub fn machine_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    parse_meminfo(&text)
}

/// `MemTotal` of a `/proc/meminfo` text, in bytes.
fn parse_meminfo(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let mut words = line["MemTotal:".len()..].split_whitespace();
    let value: u64 = words.next()?.parse().ok()?;
    let scale = match words.next() {
        Some("kB") | Some("KB") | Some("kb") => 1024,
        None => 1,
        Some(_) => return None,
    };
    value.checked_mul(scale)
}

/// The components of an estimate of `total` bytes (largest first, as
/// [`hb_core::HbError::TooLarge`] and [`hb_core::MemoryEstimate::check`] give them) as
/// `what size, what size, ...`, the small ones (below 1% of the total, after the third) summed
/// as `other`.
pub fn breakdown(total: u64, components: &[(String, u64)]) -> String {
    let mut parts = Vec::new();
    let mut other = 0u64;
    for (i, (what, bytes)) in components.iter().enumerate() {
        if i < 3 || bytes.saturating_mul(100) >= total {
            parts.push(format!("{what} {}", format_bytes(*bytes)));
        } else {
            other = other.saturating_add(*bytes);
        }
    }
    if other > 0 {
        parts.push(format!("other {}", format_bytes(other)));
    }
    parts.join(", ")
}

/// The text of [`hb_core::HbError::TooLarge`] with units:
/// `the computation needs about 37.2 GiB of memory (...), above the limit of 8.0 GiB`.
pub fn too_large(estimate: u64, limit: u64, components: &[(String, u64)]) -> String {
    format!(
        "the computation needs about {} of memory ({}), above the limit of {}",
        format_bytes(estimate),
        breakdown(estimate, components),
        format_bytes(limit)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meminfo_is_read() {
        assert_eq!(
            parse_meminfo("MemTotal:       16318412 kB\nMemFree: 1 kB\n"),
            Some(16318412 * 1024)
        );
        assert_eq!(parse_meminfo("nothing here"), None);
    }

    #[test]
    fn a_refusal_prints_sizes_with_units_and_sums_the_small_parts() {
        let parts = vec![
            ("dense LU of 800004 unknowns".to_string(), 40 * GIB),
            ("Hill eigenproblem of 800004 unknowns".to_string(), 20 * GIB),
            ("Jacobian of 2.4e6 non-zeros".to_string(), GIB),
            ("FFT buffers of 400005 samples".to_string(), 1024),
            ("branch of up to 5000 points".to_string(), 2048),
        ];
        let total = parts.iter().map(|p| p.1).sum();
        let msg = too_large(total, 8 * GIB, &parts);
        assert!(
            msg.contains("dense LU of 800004 unknowns 40.0 GiB"),
            "{msg}"
        );
        assert!(msg.contains("above the limit of 8.0 GiB"), "{msg}");
        assert!(
            msg.ends_with("other 3.0 KiB), above the limit of 8.0 GiB"),
            "{msg}"
        );
    }
}
