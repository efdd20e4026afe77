//! Which implementation of the simulator's vector kernels runs (the Eq. 2 pair sweep first
//! among them): portable Rust, SSE2, AVX or AVX-512F. Every path gives the same bits (the
//! sweeps share one summation order, tested in `sheep::sweeps`; each kernel tests its
//! paths against its portable code), so the choice changes speed, never a result.
//! [`SupportedSimd`] is what a kernel takes: a path this CPU is known to run.
//!
//! The default is the fastest path this CPU runs. The environment variable
//! [`SIMD_ENV`] (`SHEPHERD_SIMD=portable|sse2|avx|avx512`) forces one; it is read once per
//! process. [`selected`] reports the path, or why the variable cannot be honoured (an
//! unknown value, or a path this CPU lacks). Programs call it at start to refuse a bad value
//! and to record the path; a sheep kernel built while the value is bad panics with the same
//! message rather than run a path nobody asked for.

use std::fmt;
use std::sync::OnceLock;

/// The environment variable that forces a path.
pub const SIMD_ENV: &str = "SHEPHERD_SIMD";

/// An implementation of the pair sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SimdPath {
    /// Plain Rust, the reference the others follow operation by operation.
    Portable,
    /// SSE2, part of the x86_64 baseline: four registers of two lanes.
    Sse2,
    /// AVX: two registers of four lanes.
    Avx,
    /// AVX-512F: one register of eight lanes, the row's tail in masked lanes.
    Avx512,
}

impl SimdPath {
    /// Every path, slowest first.
    pub const ALL: [SimdPath; 4] = [
        SimdPath::Portable,
        SimdPath::Sse2,
        SimdPath::Avx,
        SimdPath::Avx512,
    ];

    /// The path's name, as [`SIMD_ENV`] takes it and manifests record it.
    pub fn name(self) -> &'static str {
        match self {
            SimdPath::Portable => "portable",
            SimdPath::Sse2 => "sse2",
            SimdPath::Avx => "avx",
            SimdPath::Avx512 => "avx512",
        }
    }

    /// The path called `name`.
    pub fn from_name(name: &str) -> Option<SimdPath> {
        SimdPath::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Whether this CPU runs the path (detected at run time).
    pub fn is_supported(self) -> bool {
        match self {
            SimdPath::Portable => true,
            #[cfg(target_arch = "x86_64")]
            SimdPath::Sse2 => true,
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx => std::arch::is_x86_feature_detected!("avx"),
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// Every path this CPU runs, slowest first.
    pub fn available() -> Vec<SimdPath> {
        SimdPath::ALL
            .into_iter()
            .filter(|p| p.is_supported())
            .collect()
    }

    /// The fastest path this CPU runs: AVX-512F, else AVX, else SSE2 on x86_64; portable
    /// elsewhere.
    pub fn fastest() -> SimdPath {
        *SimdPath::available()
            .last()
            .expect("the portable path is always available")
    }
}

impl fmt::Display for SimdPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A SIMD path this CPU supports: the only way to hand a kernel a path, which is what
/// makes running the SIMD ones sound. Every kernel with intrinsics (the sheep sweeps and
/// motion, the close test, the gathered test, the cluster rows) takes one, and a kernel
/// only matches on [`SupportedSimd::path`] to pick its `x86` child module's code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SupportedSimd(SimdPath);

impl SupportedSimd {
    /// `path`, if this CPU runs it.
    pub fn new(path: SimdPath) -> Option<SupportedSimd> {
        path.is_supported().then_some(SupportedSimd(path))
    }

    /// The portable path, supported everywhere.
    pub fn portable() -> SupportedSimd {
        SupportedSimd(SimdPath::Portable)
    }

    /// The path [`selected`] names. A value of [`SIMD_ENV`] that cannot be honoured panics
    /// here with its message: a kernel never runs a path nobody chose.
    pub fn selected() -> SupportedSimd {
        match selected() {
            Ok(path) => SupportedSimd::new(path).expect("selected paths are supported"),
            Err(e) => panic!("{e}"),
        }
    }

    /// Every path this CPU runs, portable first.
    pub fn available() -> Vec<SupportedSimd> {
        SimdPath::available()
            .into_iter()
            .map(SupportedSimd)
            .collect()
    }

    /// The instruction set the path names.
    pub fn path(self) -> SimdPath {
        self.0
    }
}

impl fmt::Display for SupportedSimd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

/// Why [`SIMD_ENV`] cannot be honoured.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SimdError {
    /// The variable names no path.
    Unknown { value: String },
    /// The variable names a path this CPU does not run.
    Unsupported { path: SimdPath },
}

impl fmt::Display for SimdError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let known: Vec<&str> = SimdPath::ALL.iter().map(|p| p.name()).collect();
        match self {
            SimdError::Unknown { value } => write!(
                f,
                "{SIMD_ENV}={value:?} names no SIMD path; expected one of: {}",
                known.join(", ")
            ),
            SimdError::Unsupported { path } => {
                let available: Vec<&str> = SimdPath::available().iter().map(|p| p.name()).collect();
                write!(
                    f,
                    "{SIMD_ENV}={path} forces a SIMD path this CPU does not support; it runs: {}",
                    available.join(", ")
                )
            }
        }
    }
}

impl std::error::Error for SimdError {}

/// The path the sheep kernel runs: [`SIMD_ENV`] when set (and not empty), else the fastest.
/// Read once per process; every call returns the same answer.
pub fn selected() -> Result<SimdPath, SimdError> {
    static SELECTED: OnceLock<Result<SimdPath, SimdError>> = OnceLock::new();
    SELECTED
        .get_or_init(|| parse(std::env::var_os(SIMD_ENV).as_deref()))
        .clone()
}

/// The path a value of [`SIMD_ENV`] selects (`None`: unset).
fn parse(value: Option<&std::ffi::OsStr>) -> Result<SimdPath, SimdError> {
    let Some(value) = value.filter(|v| !v.is_empty()) else {
        return Ok(SimdPath::fastest());
    };
    let text = value.to_string_lossy();
    let path = SimdPath::from_name(&text).ok_or_else(|| SimdError::Unknown {
        value: text.into_owned(),
    })?;
    if path.is_supported() {
        Ok(path)
    } else {
        Err(SimdError::Unsupported { path })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::OsStr;

    #[test]
    fn the_variable_selects_a_path_or_says_why_not() {
        assert_eq!(parse(None), Ok(SimdPath::fastest()));
        assert_eq!(parse(Some(OsStr::new(""))), Ok(SimdPath::fastest()));
        assert_eq!(parse(Some(OsStr::new("portable"))), Ok(SimdPath::Portable));
        let bad = parse(Some(OsStr::new("avx2"))).unwrap_err();
        assert_eq!(
            bad,
            SimdError::Unknown {
                value: "avx2".into()
            }
        );
        assert!(bad.to_string().contains("portable, sse2, avx, avx512"));
        for path in SimdPath::ALL {
            let parsed = parse(Some(OsStr::new(path.name())));
            if path.is_supported() {
                assert_eq!(parsed, Ok(path));
            } else {
                assert_eq!(parsed, Err(SimdError::Unsupported { path }));
            }
        }
    }

    #[test]
    fn the_fastest_path_is_supported_and_names_round_trip() {
        assert!(SimdPath::fastest().is_supported());
        assert_eq!(SimdPath::available()[0], SimdPath::Portable);
        for path in SimdPath::ALL {
            assert_eq!(SimdPath::from_name(path.name()), Some(path));
        }
    }
}
