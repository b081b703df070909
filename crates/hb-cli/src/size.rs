//! Sizes in bytes as people write and read them: [`parse_size`] for `HB_MEMORY_LIMIT` and
//! [`format_bytes`] for messages.

/// One kibibyte.
pub const KIB: u64 = 1 << 10;
/// One mebibyte.
pub const MIB: u64 = 1 << 20;
/// One gibibyte.
pub const GIB: u64 = 1 << 30;
/// One tebibyte.
pub const TIB: u64 = 1 << 40;

/// A byte count with a binary unit: `512 B`, `3.0 KiB`, `37.2 GiB`.
pub fn format_bytes(bytes: u64) -> String {
    let units = [("TiB", TIB), ("GiB", GIB), ("MiB", MIB), ("KiB", KIB)];
    for (name, size) in units {
        if bytes >= size {
            return format!("{:.1} {name}", bytes as f64 / size as f64);
        }
    }
    format!("{bytes} B")
}

/// Parses a size: a number of bytes (`1000000`, `1e9`) or a number with a unit, `K`/`KiB`,
/// `M`/`MiB`, `G`/`GiB`, `T`/`TiB` (binary) or `KB`, `MB`, `GB`, `TB` (decimal), case
/// ignored, spaces allowed (`4 GiB`, `512m`). `None` when it is not such a size or not
/// positive; a fraction of a byte is rounded up, a size beyond `u64` saturates.
pub fn parse_size(text: &str) -> Option<u64> {
    let t = text.trim();
    let split = t
        .find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let value: f64 = number.trim().parse().ok()?;
    let scale = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "k" | "kib" => KIB as f64,
        "m" | "mib" => MIB as f64,
        "g" | "gib" => GIB as f64,
        "t" | "tib" => TIB as f64,
        "kb" => 1e3,
        "mb" => 1e6,
        "gb" => 1e9,
        "tb" => 1e12,
        _ => return None,
    };
    let bytes = value * scale;
    // `as` saturates at u64::MAX.
    (bytes.is_finite() && bytes >= 1.0).then(|| bytes.ceil() as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_print() {
        assert_eq!(parse_size("1000"), Some(1000));
        assert_eq!(parse_size("1e9"), Some(1_000_000_000));
        assert_eq!(parse_size("4GiB"), Some(4 * GIB));
        assert_eq!(parse_size(" 512 m "), Some(512 * MIB));
        assert_eq!(parse_size("2.5 GB"), Some(2_500_000_000));
        assert_eq!(parse_size("1.5KiB"), Some(1536));
        assert_eq!(parse_size("lots"), None);
        assert_eq!(parse_size("-3G"), None);
        assert_eq!(parse_size("0"), None);
        assert_eq!(parse_size("3 parsecs"), None);
        assert_eq!(format_bytes(512), "512 B");
        assert_eq!(format_bytes(3 * KIB), "3.0 KiB");
        assert_eq!(format_bytes(37 * GIB + GIB / 5), "37.2 GiB");
    }
}
