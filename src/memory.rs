//! What this process may allocate, and a guard that refuses a request before allocating
//! (issue 12; docs/limits.md).
//!
//! # Formula
//! The memory a process may use is the least of, when each is readable (Linux):
//! - `MemAvailable` of `/proc/meminfo` (what the system can give without swapping);
//! - the address-space limit `RLIMIT_AS` ("Max address space" of `/proc/self/limits`,
//!   the soft limit), less the address space already mapped (`VmSize` of
//!   `/proc/self/status`): an allocation beyond it fails and aborts a Rust program;
//! - the cgroup v2 limit `memory.max` less `memory.current`, or the cgroup v1
//!   `memory.limit_in_bytes` less `memory.usage_in_bytes`, of the process's own cgroup
//!   (`/proc/self/cgroup`), where the kernel's OOM killer ends the process.
//!
//! Where nothing is readable (another OS), [`available_bytes`] is `None` and the guard
//! lets the request through (the allocation may then fail as usual).

use crate::error::Error;

/// A limit read from `/proc` and friends, and where it came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Limit {
    /// Bytes the process may still allocate under this limit.
    pub bytes: u64,
    /// Where the figure comes from (`"MemAvailable"`, `"RLIMIT_AS"`, `"cgroup memory.max"`).
    pub source: &'static str,
}

/// The file system as the limits see it: a path's text, or `None` when unreadable.
type Reader<'a> = &'a dyn Fn(&str) -> Option<String>;

fn read_file(path: &str) -> Option<String> {
    std::fs::read_to_string(path).ok()
}

/// `"Name:   1234 kB"` lines of `/proc/meminfo` and `/proc/self/status`, in bytes.
fn kb_field(text: &str, name: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(name))?;
    let kb: u64 = line[name.len()..]
        .trim_start_matches(':')
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    kb.checked_mul(1024)
}

/// The soft `RLIMIT_AS` of a `/proc/self/limits` text: `None` for `unlimited` or an
/// unreadable line.
pub fn parse_rlimit_as(limits: &str) -> Option<u64> {
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    let soft = line["Max address space".len()..]
        .split_whitespace()
        .next()?;
    soft.parse().ok()
}

/// A cgroup limit file's value: `None` for `max` (v2) or a value so large it means no
/// limit (v1 writes `PAGE_COUNTER_MAX` pages, about 2^63).
pub fn parse_cgroup_limit(text: &str) -> Option<u64> {
    let v: u64 = text.trim().parse().ok()?;
    (v < 1 << 62).then_some(v)
}

/// The cgroup paths of this process: the v2 path (`0::/path`) and the v1 memory
/// controller's path (`N:memory:/path`), from a `/proc/self/cgroup` text.
fn cgroup_paths(text: &str) -> (Option<String>, Option<String>) {
    let mut v2 = None;
    let mut v1 = None;
    for line in text.lines() {
        let mut parts = line.splitn(3, ':');
        let (_, controllers, path) = match (parts.next(), parts.next(), parts.next()) {
            (Some(a), Some(b), Some(c)) => (a, b, c),
            _ => continue,
        };
        if controllers.is_empty() {
            v2 = Some(path.to_string());
        } else if controllers.split(',').any(|c| c == "memory") {
            v1 = Some(path.to_string());
        }
    }
    (v2, v1)
}

fn cgroup_limit(read: Reader) -> Option<Limit> {
    let (v2, v1) = cgroup_paths(&read("/proc/self/cgroup")?);
    if let Some(path) = v2 {
        // The limit of the process's own cgroup and of each ancestor up to the root.
        const ROOT: &str = "/sys/fs/cgroup";
        let mut dir = format!("{ROOT}{}", path.trim_end_matches('/'));
        let mut best: Option<u64> = None;
        loop {
            if let Some(max) = read(&format!("{dir}/memory.max"))
                .as_deref()
                .and_then(parse_cgroup_limit)
            {
                let used = read(&format!("{dir}/memory.current"))
                    .and_then(|t| t.trim().parse::<u64>().ok())
                    .unwrap_or(0);
                let free = max.saturating_sub(used);
                best = Some(best.map_or(free, |b| b.min(free)));
            }
            if dir.len() <= ROOT.len() {
                break;
            }
            match dir.rfind('/') {
                Some(i) if i >= ROOT.len() => dir.truncate(i),
                _ => break,
            }
        }
        if let Some(bytes) = best {
            return Some(Limit {
                bytes,
                source: "cgroup memory.max",
            });
        }
    }
    let base = match v1 {
        Some(p) => format!("/sys/fs/cgroup/memory{}", p.trim_end_matches('/')),
        None => "/sys/fs/cgroup/memory".to_string(),
    };
    let max = read(&format!("{base}/memory.limit_in_bytes"))
        .as_deref()
        .and_then(parse_cgroup_limit)?;
    let used = read(&format!("{base}/memory.usage_in_bytes"))
        .and_then(|t| t.trim().parse::<u64>().ok())
        .unwrap_or(0);
    Some(Limit {
        bytes: max.saturating_sub(used),
        source: "cgroup memory.limit_in_bytes",
    })
}

/// Every limit this process is under that can be read (see the module docs).
pub fn limits() -> Vec<Limit> {
    limits_in(&read_file)
}

/// [`limits`] as read through `read`.
fn limits_in(read: Reader) -> Vec<Limit> {
    let mut out = Vec::new();
    if let Some(bytes) = read("/proc/meminfo").and_then(|t| kb_field(&t, "MemAvailable")) {
        out.push(Limit {
            bytes,
            source: "MemAvailable",
        });
    }
    if let Some(cap) = read("/proc/self/limits").and_then(|t| parse_rlimit_as(&t)) {
        let mapped = read("/proc/self/status")
            .and_then(|t| kb_field(&t, "VmSize"))
            .unwrap_or(0);
        out.push(Limit {
            bytes: cap.saturating_sub(mapped),
            source: "RLIMIT_AS",
        });
    }
    if let Some(l) = cgroup_limit(read) {
        out.push(l);
    }
    out
}

/// The least of [`limits`], or `None` when none is readable.
pub fn available_bytes() -> Option<Limit> {
    limits().into_iter().min_by_key(|l| l.bytes)
}

/// Refuses, before anything is allocated, a request `what` estimated at `bytes` bytes
/// when it exceeds what the process may use ([`available_bytes`]).
///
/// # Errors
/// [`Error::Unsupported`] giving the estimate, the limit and where the limit comes from.
pub fn check_fits(what: &str, bytes: u64) -> Result<(), Error> {
    check_fits_within(what, bytes, available_bytes())
}

/// [`check_fits`] against a given limit (`None`: no limit known).
///
/// # Errors
/// As [`check_fits`].
pub fn check_fits_within(what: &str, bytes: u64, limit: Option<Limit>) -> Result<(), Error> {
    match limit {
        Some(l) if bytes > l.bytes => Err(Error::Unsupported {
            reason: format!(
                "{what} needs about {} of memory, more than the {} this process may use ({})",
                human_bytes(bytes),
                human_bytes(l.bytes),
                l.source
            ),
        }),
        _ => Ok(()),
    }
}

/// `1234567` -> `"1.2 MB (1234567 bytes)"`.
pub fn human_bytes(b: u64) -> String {
    const UNITS: [&str; 5] = ["kB", "MB", "GB", "TB", "PB"];
    if b < 1000 {
        return format!("{b} bytes");
    }
    let mut v = b as f64;
    let mut unit = "bytes";
    for u in UNITS {
        // Below 999.95 the figure prints as at most 999.9 (one decimal).
        if v < 999.95 {
            break;
        }
        v /= 1000.0;
        unit = u;
    }
    format!("{v:.1} {unit} ({b} bytes)")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rlimit_lines_are_read() {
        // The format of /proc/self/limits (proc(5)).
        let text = "Limit                     Soft Limit           Hard Limit           Units     \n\
                    Max stack size            8388608              unlimited            bytes     \n\
                    Max address space         4294967296           unlimited            bytes     \n";
        assert_eq!(parse_rlimit_as(text), Some(4_294_967_296));
        let free = text.replace("4294967296", "unlimited");
        assert_eq!(parse_rlimit_as(&free), None);
    }

    #[test]
    fn cgroup_values_are_read() {
        assert_eq!(parse_cgroup_limit("max\n"), None);
        assert_eq!(parse_cgroup_limit("536870912\n"), Some(536_870_912));
        // cgroup v1 "no limit": PAGE_COUNTER_MAX * 4096
        assert_eq!(parse_cgroup_limit("9223372036854771712\n"), None);
        let (v2, v1) = cgroup_paths("12:memory:/user/a\n0::/user.slice/x.scope\n");
        assert_eq!(v2.as_deref(), Some("/user.slice/x.scope"));
        assert_eq!(v1.as_deref(), Some("/user/a"));
    }

    /// A made-up file system: the given paths and their texts, nothing else readable.
    fn files<'a>(tree: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |path| {
            tree.iter()
                .find(|(p, _)| *p == path)
                .map(|(_, t)| t.to_string())
        }
    }

    #[test]
    fn the_cgroup_v2_limit_is_the_least_free_of_the_cgroup_and_its_ancestors() {
        // /a/b has no limit, /a has 10^6 with 4 10^5 used, the root 5 10^5 with none used
        // (cgroup-v2.rst: a limit applies to the whole subtree).
        let tree = [
            ("/proc/self/cgroup", "0::/a/b\n"),
            ("/sys/fs/cgroup/a/b/memory.max", "max\n"),
            ("/sys/fs/cgroup/a/b/memory.current", "1000\n"),
            ("/sys/fs/cgroup/a/memory.max", "1000000\n"),
            ("/sys/fs/cgroup/a/memory.current", "400000\n"),
            ("/sys/fs/cgroup/memory.max", "500000\n"),
        ];
        let want = |bytes| Limit {
            bytes,
            source: "cgroup memory.max",
        };
        assert_eq!(cgroup_limit(&files(&tree)), Some(want(500_000)));
        // Without the root's limit, the ancestor's free 6 10^5; with a trailing slash too.
        assert_eq!(cgroup_limit(&files(&tree[..5])), Some(want(600_000)));
        let mut slash = tree;
        slash[0].1 = "0::/a/b/\n";
        assert_eq!(cgroup_limit(&files(&slash)), Some(want(500_000)));
        // A process in the root cgroup reads the root only.
        let root = [
            ("/proc/self/cgroup", "0::/\n"),
            ("/sys/fs/cgroup/memory.max", "700000\n"),
            ("/sys/fs/cgroup/a/memory.max", "1\n"),
        ];
        assert_eq!(cgroup_limit(&files(&root)), Some(want(700_000)));
        // No limit anywhere on the v2 path, no v1 files: none.
        assert_eq!(cgroup_limit(&files(&tree[..3])), None);
        // A malformed path (no leading slash) is never followed out of /sys/fs/cgroup.
        let outside = [
            ("/proc/self/cgroup", "0::x/y\n"),
            ("/sys/fs/memory.max", "1\n"),
        ];
        assert_eq!(cgroup_limit(&files(&outside)), None);
        assert_eq!(cgroup_limit(&files(&[])), None);
    }

    #[test]
    fn the_cgroup_v1_limit_is_read_under_the_memory_controller() {
        let tree = [
            ("/proc/self/cgroup", "4:cpu,memory:/job\n"),
            (
                "/sys/fs/cgroup/memory/job/memory.limit_in_bytes",
                "2000000\n",
            ),
            (
                "/sys/fs/cgroup/memory/job/memory.usage_in_bytes",
                "500000\n",
            ),
        ];
        let l = cgroup_limit(&files(&tree));
        assert_eq!(
            l,
            Some(Limit {
                bytes: 1_500_000,
                source: "cgroup memory.limit_in_bytes",
            })
        );
        // v1's "no limit" (PAGE_COUNTER_MAX pages) is none.
        let mut free = tree;
        free[1].1 = "9223372036854771712\n";
        assert_eq!(cgroup_limit(&files(&free)), None);
    }

    #[test]
    fn every_readable_limit_is_listed_and_the_guard_takes_the_least() {
        // MemAvailable 2 GB (2000000 kB: /proc/meminfo is in kB of 1024 bytes), an
        // address-space limit 4 GiB with 1 GiB mapped, and a cgroup with 1.5 10^9 free.
        let tree = [
            (
                "/proc/meminfo",
                "MemTotal: 9000000 kB\nMemAvailable:    2000000 kB\n",
            ),
            (
                "/proc/self/limits",
                "Max address space         4294967296           unlimited            bytes\n",
            ),
            ("/proc/self/status", "VmPeak: 1 kB\nVmSize:  1048576 kB\n"),
            ("/proc/self/cgroup", "0::/\n"),
            ("/sys/fs/cgroup/memory.max", "2000000000\n"),
            ("/sys/fs/cgroup/memory.current", "500000000\n"),
        ];
        let got = limits_in(&files(&tree));
        let sources: Vec<(&str, u64)> = got.iter().map(|l| (l.source, l.bytes)).collect();
        assert_eq!(
            sources,
            [
                ("MemAvailable", 2_048_000_000),
                ("RLIMIT_AS", 3 << 30),
                ("cgroup memory.max", 1_500_000_000),
            ]
        );
        assert!(limits_in(&files(&[])).is_empty());
        // A request of exactly the limit fits; one byte more does not.
        let limit = got.into_iter().min_by_key(|l| l.bytes);
        assert!(check_fits_within("exactly", 1_500_000_000, limit.clone()).is_ok());
        assert!(check_fits_within("one more", 1_500_000_001, limit).is_err());
        // The largest cgroup value that is a limit, and the first that means none.
        assert_eq!(
            parse_cgroup_limit(&((1u64 << 62) - 1).to_string()),
            Some((1 << 62) - 1)
        );
        assert_eq!(parse_cgroup_limit(&(1u64 << 62).to_string()), None);
    }

    #[test]
    fn sizes_are_printed_in_the_largest_unit_that_shows_less_than_a_thousand() {
        assert_eq!(human_bytes(999), "999 bytes");
        assert_eq!(human_bytes(1000), "1.0 kB (1000 bytes)");
        // 999.949 kB prints as 999.9 kB; from 999.95 on it would print as 1000.0.
        assert_eq!(human_bytes(999_949), "999.9 kB (999949 bytes)");
        assert_eq!(human_bytes(999_950), "1.0 MB (999950 bytes)");
        assert_eq!(human_bytes(999_999), "1.0 MB (999999 bytes)");
        assert_eq!(human_bytes(1_000_000), "1.0 MB (1000000 bytes)");
        assert_eq!(human_bytes(1_234_567), "1.2 MB (1234567 bytes)");
        // Beyond the last unit the figure grows past a thousand.
        assert_eq!(
            human_bytes(u64::MAX),
            "18446.7 PB (18446744073709551615 bytes)"
        );
    }

    #[test]
    fn the_guard_refuses_with_the_estimate() {
        let limit = Some(Limit {
            bytes: 1000,
            source: "RLIMIT_AS",
        });
        let err = check_fits_within("L = 5000", 5000, limit.clone()).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("5.0 kB (5000 bytes)") && msg.contains("RLIMIT_AS"),
            "{msg}"
        );
        assert!(check_fits_within("L = 10", 10, limit).is_ok());
        assert!(check_fits_within("anything", u64::MAX, None).is_ok());
        // On this Linux test machine at least MemAvailable is readable.
        if std::path::Path::new("/proc/meminfo").exists() {
            assert!(available_bytes().is_some());
            assert!(check_fits("an exabyte", u64::MAX).is_err());
        }
    }
}
