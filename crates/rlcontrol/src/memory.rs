//! Sizes checked before they are used: every count that comes from a user or a file (states,
//! actions, successors, trials, runs, samples, expansions, array shapes) is turned into the
//! bytes it would take with checked arithmetic ([`Size`]) and compared with the memory the
//! machine can give ([`available`]) before anything is allocated, so that a count too large
//! is an error naming it ([`ensure`]), never a wrapped multiplication, a panic or an abort.
//!
//! ```
//! use rlcontrol::memory::{Size, ensure};
//! // A table of 10⁶ × 4 values of 8 bytes fits.
//! assert!(ensure("states", 1_000_000, Size::of(1_000_000, 4).times(8)).is_ok());
//! // 10¹⁸ × 10¹⁸ values do not, and the product does not wrap.
//! let message = ensure("states", 1e18, Size::of(1 << 60, 1 << 60)).unwrap_err().to_string();
//! assert!(message.starts_with("states = 1000000000000000000 is too large"), "{message}");
//! ```
//!
//! The memory available is the least of what `/proc/meminfo` calls available, what the
//! control group still allows and what the address-space limit (`ulimit -v`) leaves, where
//! each can be read; where none can, [`FALLBACK_BYTES`]. The environment variable
//! `RLCONTROL_MEMORY_LIMIT` (bytes, or with a suffix `K`, `M`, `G`, `T` of powers of 1024)
//! lowers it further, for a machine shared with others.

use std::fmt;
use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// The memory assumed available where the operating system does not say (8 GiB).
pub const FALLBACK_BYTES: u64 = 8 << 30;

/// The environment variable that caps the memory the library plans with.
pub const LIMIT_VARIABLE: &str = "RLCONTROL_MEMORY_LIMIT";

/// A number of bytes computed with checked arithmetic: `None` once a product or sum has
/// overflowed (which is larger than any memory).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Size(Option<u128>);

impl Size {
    /// Zero bytes.
    pub const ZERO: Size = Size(Some(0));

    /// `count` items of `bytes_each` bytes.
    pub fn of(count: usize, bytes_each: usize) -> Size {
        Size((count as u128).checked_mul(bytes_each as u128))
    }

    /// `bytes` bytes.
    pub fn bytes(bytes: usize) -> Size {
        Size(Some(bytes as u128))
    }

    /// This size `factor` times.
    #[must_use]
    pub fn times(self, factor: usize) -> Size {
        Size(self.0.and_then(|b| b.checked_mul(factor as u128)))
    }

    /// This size and `other` together.
    #[must_use]
    pub fn plus(self, other: Size) -> Size {
        Size(self.0.zip(other.0).and_then(|(a, b)| a.checked_add(b)))
    }

    /// The number of bytes, `None` if it overflowed.
    pub fn get(self) -> Option<u128> {
        self.0
    }

    /// Whether the size is at most `bytes`.
    pub fn fits(self, bytes: u64) -> bool {
        self.0.is_some_and(|b| b <= u128::from(bytes))
    }
}

impl fmt::Display for Size {
    /// `1.5 GB`, `640 kB`, `12 bytes` (powers of 1000), or `more than 10³⁸ bytes` after an
    /// overflow.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            None => f.write_str("more than 10^38 bytes"),
            Some(bytes) => f.write_str(&human_bytes(bytes)),
        }
    }
}

/// `bytes` in the largest unit of powers of 1000 that keeps at least one digit before the
/// point, with three significant digits: `24 TB`, `1.5 GB`, `999 bytes`.
pub fn human_bytes(bytes: u128) -> String {
    const UNITS: [&str; 7] = ["kB", "MB", "GB", "TB", "PB", "EB", "ZB"];
    if bytes < 1000 {
        return if bytes == 1 {
            "1 byte".into()
        } else {
            format!("{bytes} bytes")
        };
    }
    let mut value = bytes as f64;
    let mut unit = "YB";
    for u in UNITS {
        value /= 1000.0;
        if value < 999.5 {
            unit = u;
            break;
        }
    }
    if unit == "YB" {
        value /= 1000.0;
    }
    let text = if value >= 99.95 {
        format!("{value:.0}")
    } else if value >= 9.995 {
        format!("{value:.1}")
    } else {
        format!("{value:.2}")
    };
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    format!("{text} {unit}")
}

/// The bytes of memory the library may plan with now (see the [module](self) documentation).
pub fn available() -> u64 {
    let mut limit: Option<u64> = None;
    let mut lower = |value: Option<u64>| {
        if let Some(v) = value {
            limit = Some(limit.map_or(v, |l| l.min(v)));
        }
    };
    lower(meminfo_available());
    lower(cgroup_headroom());
    lower(address_space_headroom());
    let limit = limit.unwrap_or(FALLBACK_BYTES);
    match std::env::var(LIMIT_VARIABLE)
        .ok()
        .and_then(|v| parse_bytes(&v))
    {
        Some(cap) => limit.min(cap),
        None => limit,
    }
}

/// Checks that `need` bytes fit in the [`available`] memory; otherwise an [`Error::TooLarge`]
/// naming `name = value` and both sizes:
/// `states = 999999999999 is too large: it would need 24 TB of memory, 21.5 GB are available`.
pub fn ensure(name: &str, value: impl fmt::Display, need: Size) -> Result<()> {
    let available = available();
    if need.fits(available) {
        Ok(())
    } else {
        Err(too_large(name, value, need, available))
    }
}

/// The [`Error::TooLarge`] of [`ensure`], for a caller that compared `need` itself.
pub fn too_large(name: &str, value: impl fmt::Display, need: Size, available: u64) -> Error {
    Error::TooLarge {
        what: format!("{name} = {value}"),
        detail: format!(
            "it would need {need} of memory, {} {} available",
            human_bytes(u128::from(available)),
            if available == 1 { "is" } else { "are" }
        ),
    }
}

/// `1024`, `64K`, `1.5G`, `2T` (powers of 1024) as bytes; `None` if it is not such a number.
pub fn parse_bytes(text: &str) -> Option<u64> {
    let text = text.trim();
    let (number, factor) = match text.char_indices().last()? {
        (i, 'k' | 'K') => (&text[..i], 1u64 << 10),
        (i, 'm' | 'M') => (&text[..i], 1 << 20),
        (i, 'g' | 'G') => (&text[..i], 1 << 30),
        (i, 't' | 'T') => (&text[..i], 1 << 40),
        _ => (text, 1),
    };
    let value: f64 = number.trim().parse().ok()?;
    let bytes = value * factor as f64;
    (value.is_finite() && value >= 0.0 && bytes < u64::MAX as f64).then_some(bytes as u64)
}

/// Reads the file at `path` whole, refusing one of more than `limit` bytes before reading
/// past the limit (`what` says what the limit is, for the error: `the largest model that fits
/// in memory`), so that a device or a runaway file is never read until memory runs out. With
/// `text`, a NUL byte (which no text format of the library holds) ends the reading with an
/// error at once: `/dev/zero` is refused after its first block.
pub fn read_bounded(path: &Path, limit: u64, what: &str, text: bool) -> Result<Vec<u8>> {
    let file = std::fs::File::open(path).map_err(|e| Error::io("read", path, e))?;
    let hint = file.metadata().map_or(0, |m| m.len()).min(limit);
    let mut bytes = Vec::with_capacity(usize::try_from(hint).unwrap_or(0));
    let mut reader = file.take(limit.saturating_add(1));
    let mut block = vec![0u8; 1 << 16];
    loop {
        let read = match reader.read(&mut block) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(Error::io("read", path, e)),
        };
        let nul = if text {
            block[..read].iter().position(|&b| b == 0)
        } else {
            None
        };
        if let Some(at) = nul {
            return Err(Error::Format(format!(
                "not a text file: it holds a NUL byte at offset {}",
                bytes.len() + at
            ))
            .in_file(path));
        }
        bytes.extend_from_slice(&block[..read]);
        if bytes.len() as u64 > limit {
            return Err(Error::TooLarge {
                what: path.display().to_string(),
                detail: format!(
                    "the file holds more than {}, {what}",
                    human_bytes(u128::from(limit))
                ),
            });
        }
    }
    Ok(bytes)
}

/// Reads the text file at `path` with [`read_bounded`]: UTF-8 (a leading byte-order mark is
/// dropped), no NUL bytes, at most `limit` bytes.
pub fn read_bounded_text(path: &Path, limit: u64, what: &str) -> Result<String> {
    let mut bytes = read_bounded(path, limit, what, true)?;
    if bytes.starts_with(b"\xEF\xBB\xBF") {
        bytes.drain(..3);
    }
    String::from_utf8(bytes).map_err(|e| {
        Error::Format(format!(
            "not valid UTF-8 (at byte {})",
            e.utf8_error().valid_up_to()
        ))
        .in_file(path)
    })
}

/// A reader of text that ends with an error at the first NUL byte or after `limit` bytes, for
/// the readers that stream a file (CSV): a device such as `/dev/zero`, or a file far larger
/// than anything it could describe, is never read until memory runs out.
pub struct TextReader<R> {
    inner: R,
    read: u64,
    limit: u64,
}

impl<R: Read> TextReader<R> {
    /// `inner`, read to at most `limit` bytes.
    pub fn new(inner: R, limit: u64) -> Self {
        TextReader {
            inner,
            read: 0,
            limit,
        }
    }
}

impl<R: Read> Read for TextReader<R> {
    fn read(&mut self, buffer: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buffer)?;
        if let Some(at) = buffer[..n].iter().position(|&b| b == 0) {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "not a text file: it holds a NUL byte at offset {}",
                    self.read + at as u64
                ),
            ));
        }
        self.read += n as u64;
        if self.read > self.limit {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "the file holds more than {}, more than memory can hold",
                    human_bytes(u128::from(self.limit))
                ),
            ));
        }
        Ok(n)
    }
}

/// `MemAvailable` of `/proc/meminfo`.
fn meminfo_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    kilobytes(line)
}

/// The number of kB on a `/proc` line such as `MemAvailable:   23283904 kB`, in bytes.
fn kilobytes(line: &str) -> Option<u64> {
    let mut words = line.split_whitespace().skip(1);
    let value: u64 = words.next()?.parse().ok()?;
    match words.next() {
        Some("kB") => value.checked_mul(1024),
        None => Some(value),
        Some(_) => None,
    }
}

/// What the control group (v2) of this process still allows: `memory.max − memory.current`.
fn cgroup_headroom() -> Option<u64> {
    let membership = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let path = membership.lines().find_map(|l| l.strip_prefix("0::"))?;
    let dir = std::path::Path::new("/sys/fs/cgroup").join(path.trim_start_matches('/'));
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).ok();
    let max: u64 = read("memory.max")?.trim().parse().ok()?; // "max" means no limit
    let current: u64 = read("memory.current")?.trim().parse().ok()?;
    Some(max.saturating_sub(current))
}

/// What the address-space limit (`ulimit -v`) leaves beyond the address space in use.
fn address_space_headroom() -> Option<u64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    let soft: u64 = line
        .trim_start_matches("Max address space")
        .split_whitespace()
        .next()?
        .parse()
        .ok()?; // "unlimited" is no limit
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let used = status
        .lines()
        .find(|l| l.starts_with("VmSize:"))
        .and_then(kilobytes)
        .unwrap_or(0);
    Some(soft.saturating_sub(used))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_checked_products_and_sums() {
        assert_eq!(Size::of(3, 8).plus(Size::bytes(1)).get(), Some(25));
        assert_eq!(
            Size::of(usize::MAX, usize::MAX).times(usize::MAX).get(),
            None
        );
        assert_eq!(
            Size::of(usize::MAX, 2).get(),
            Some(2 * u128::from(u64::MAX))
        );
        assert!(!Size(None).fits(u64::MAX));
        assert!(Size::of(1 << 20, 8).fits(8 << 20));
        assert!(!Size::of(1 << 20, 8).fits((8 << 20) - 1));
    }

    #[test]
    fn bytes_are_printed_for_people() {
        assert_eq!(human_bytes(0), "0 bytes");
        assert_eq!(human_bytes(1), "1 byte");
        assert_eq!(human_bytes(999), "999 bytes");
        assert_eq!(human_bytes(1000), "1 kB");
        assert_eq!(human_bytes(1_500_000_000), "1.5 GB");
        assert_eq!(human_bytes(15_999_999_999_992), "16 TB");
        assert_eq!(human_bytes(23_842_000_000), "23.8 GB");
        assert_eq!(human_bytes(999_600), "1 MB");
        assert_eq!(Size(None).to_string(), "more than 10^38 bytes");
        assert!(human_bytes(u128::MAX).ends_with(" YB"));
    }

    #[test]
    fn limits_are_read_as_people_write_them() {
        assert_eq!(parse_bytes("4096"), Some(4096));
        assert_eq!(parse_bytes("64K"), Some(64 << 10));
        assert_eq!(parse_bytes("1.5g"), Some(3 << 29));
        assert_eq!(parse_bytes(" 2T "), Some(2 << 40));
        assert_eq!(parse_bytes("-1"), None);
        assert_eq!(parse_bytes("lots"), None);
        assert_eq!(parse_bytes(""), None);
        assert_eq!(
            kilobytes("MemAvailable:   23283904 kB"),
            Some(23283904 * 1024)
        );
    }

    #[test]
    fn the_error_names_the_setting_and_both_sizes() {
        let message = too_large(
            "forest: states",
            999_999_999_999u64,
            Size::of(999_999_999_999, 24),
            21_500_000_000,
        )
        .to_string();
        assert_eq!(
            message,
            "forest: states = 999999999999 is too large: it would need 24 TB of memory, 21.5 GB are available"
        );
        assert!(available() > 0);
    }
}
