//! Timing, statistics and reporting.
//!
//! Every case is a pair of batch closures over identical inputs. Each batch
//! is run once untimed (page faults, caches, branch predictors), then `runs`
//! times timed as a whole with [`Instant`]; ours and the peer's alternate,
//! and which goes first alternates from run to run, so slow drift of the
//! machine hits both alike. The figure reported is the median over the runs
//! of nanoseconds per evaluation.

use serde::Serialize;
use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A closure that evaluates one whole batch (all parameters of a case) and
/// keeps its results observable (writes them out and passes them through
/// [`std::hint::black_box`]).
pub type Batch = Box<dyn FnMut()>;

/// The peer side of a [`Case`].
pub struct Peer {
    /// Crate and version, e.g. `curvo 0.3.3`.
    pub name: &'static str,
    /// The peer's batch on the same inputs as ours.
    pub batch: Batch,
}

impl std::fmt::Debug for Peer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Peer").field("name", &self.name).finish_non_exhaustive()
    }
}

/// One timed comparison.
pub struct Case {
    /// Stable identifier, `area/what inputs`, e.g. `curve/point random-u`.
    pub name: String,
    /// Which functions each side calls (printed under the table, not in the JSON).
    pub note: String,
    /// Evaluations per batch: the divisor for nanoseconds per evaluation.
    pub evals: usize,
    /// Our batch.
    pub ours: Batch,
    /// The peer's batch on the same inputs, if a peer has the operation.
    pub peer: Option<Peer>,
    /// Floating-point operations per evaluation in our algorithm, counted by
    /// hand (see the area's docs), for the compute bound the table prints
    /// beside the measurement; `None` where nobody counted.
    pub flops: Option<f64>,
    /// What the case measured besides time, for the JSON record's note (a
    /// simulation's peak stretch at the settings timed, for example);
    /// `None` for pure evaluation cases.
    pub measured: Option<String>,
}

impl std::fmt::Debug for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Case").field("name", &self.name).finish_non_exhaustive()
    }
}

/// The clock of the reference machine (Ice Lake Xeon, 2.6 GHz) that the
/// compute bounds assume.
pub const REF_GHZ: f64 = 2.6;

/// `f64` lanes of the widest vectors this build may use, and whether it may
/// fuse multiply and add: on x86-64 SSE2 (2 lanes, no FMA) unless the build
/// enables AVX (4), AVX-512 (8) or FMA (`-C target-cpu=...`); aarch64 has
/// 2-lane NEON with FMA.
#[must_use]
pub const fn build_simd() -> (f64, bool) {
    let lanes = if cfg!(target_feature = "avx512f") {
        8.0
    } else if cfg!(target_feature = "avx") {
        4.0
    } else {
        2.0
    };
    (lanes, cfg!(target_feature = "fma") || cfg!(target_arch = "aarch64"))
}

/// A core's peak arithmetic throughput in flop per ns for vectors of
/// `lanes` `f64` and with or without FMA: two vector pipes (ports 0 and 1
/// of the reference core) at [`REF_GHZ`], an FMA counting two flops.
#[must_use]
pub const fn peak_flop_per_ns(lanes: f64, fma: bool) -> f64 {
    2.0 * lanes * if fma { 2.0 } else { 1.0 } * REF_GHZ
}

/// The peak this build can reach ([`build_simd`]): 10.4 flop/ns for the
/// default x86-64 target (SSE2). A bound, not a forecast: a division or a
/// square root issues at a quarter of that rate at best, and code that is
/// not fully vectorised reaches a fraction of it.
pub const PEAK_FLOP_PER_NS: f64 = {
    let (lanes, fma) = build_simd();
    peak_flop_per_ns(lanes, fma)
};

/// The core's peak with AVX2 and FMA (41.6 flop/ns at [`REF_GHZ`]), which
/// the reference machine has but the default x86-64 build does not use: the
/// "few ns per point" of a hand-vectorised bound.
pub const AVX2_FMA_FLOP_PER_NS: f64 = peak_flop_per_ns(4.0, true);

/// `f64` lanes and FMA of the evaluators in this run: the build's
/// ([`build_simd`]), or AVX2 + FMA where `armature::simd` dispatches to it
/// (detected at run time; `ARMATURE_SIMD=scalar` turns it off).
#[must_use]
pub fn run_simd() -> (f64, bool) {
    match armature::simd::level() {
        armature::simd::SimdLevel::Avx2Fma => {
            let (lanes, _) = build_simd();
            (lanes.max(4.0), true)
        }
        _ => build_simd(),
    }
}

/// The peak of this run's evaluators ([`run_simd`]), flop per ns.
#[must_use]
pub fn run_peak_flop_per_ns() -> f64 {
    let (lanes, fma) = run_simd();
    peak_flop_per_ns(lanes, fma)
}

/// The compute bound of `flops` operations at [`run_peak_flop_per_ns`], in ns.
#[must_use]
pub fn bound_ns(flops: f64) -> f64 {
    flops / run_peak_flop_per_ns()
}

/// Run-wide settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Small sizes and fewer runs, for CI (seconds, not minutes).
    pub quick: bool,
    /// Timed repetitions of every batch (the median is reported).
    pub runs: usize,
    /// Where the JSON goes.
    pub out: PathBuf,
    /// Only cases whose name contains this.
    pub filter: Option<String>,
    /// List the cases instead of running them.
    pub list: bool,
}

/// Full-run batch size of the evaluation cases.
pub const FULL_N: usize = 1_000_000;
/// Quick-run batch size.
pub const QUICK_N: usize = 10_000;

impl Config {
    /// Evaluations per batch for this run.
    #[must_use]
    pub fn n(&self) -> usize {
        if self.quick {
            QUICK_N
        } else {
            FULL_N
        }
    }

    /// A quick configuration (used by the tests).
    #[must_use]
    pub fn quick() -> Self {
        Self { quick: true, runs: 1, out: default_out(true), filter: None, list: false }
    }

    /// Parse command-line arguments (without the program name) and the
    /// environment value of `ARMATURE_BENCH_QUICK`.
    ///
    /// # Errors
    /// A usage message for unknown flags or bad values; `Ok(None)` for `--help`.
    pub fn parse(
        args: impl IntoIterator<Item = String>,
        quick_env: Option<&str>,
    ) -> Result<Option<Self>, String> {
        let mut quick = quick_env.is_some_and(|v| !v.is_empty() && v != "0" && v != "false");
        let mut runs = None;
        let mut out = None;
        let mut filter = None;
        let mut list = false;
        let mut args = args.into_iter();
        while let Some(a) = args.next() {
            let mut value =
                |flag: &str| args.next().ok_or(format!("{flag} needs a value\n{USAGE}"));
            match a.as_str() {
                "--quick" => quick = true,
                "--runs" => {
                    let v = value("--runs")?;
                    let n: usize =
                        v.parse().map_err(|_| format!("--runs: not a count: {v:?}\n{USAGE}"))?;
                    if n == 0 {
                        return Err(format!("--runs must be at least 1\n{USAGE}"));
                    }
                    runs = Some(n);
                }
                "--out" => out = Some(PathBuf::from(value("--out")?)),
                "--filter" => filter = Some(value("--filter")?),
                "--list" => list = true,
                "-h" | "--help" => return Ok(None),
                // `cargo bench` style harness flags are not ours; refuse loudly.
                other => return Err(format!("unknown argument {other:?}\n{USAGE}")),
            }
        }
        let runs = runs.unwrap_or(if quick { 3 } else { 7 });
        let out = out.unwrap_or_else(|| default_out(quick));
        Ok(Some(Self { quick, runs, out, filter, list }))
    }
}

/// The usage text.
pub const USAGE: &str = "\
usage: cargo run --release -p armature-bench -- [--quick] [--runs N] [--out PATH] [--filter TEXT] [--list]
  --quick        small sizes (also ARMATURE_BENCH_QUICK=1); default runs 3
  --runs N       timed repetitions per batch, median reported (default 7)
  --out PATH     JSON output (default: <workspace>/bench-results.json,
                 quick runs: <workspace>/target/bench-results-quick.json)
  --filter TEXT  only cases whose name contains TEXT
  --list         list case names and exit";

/// The workspace root, two levels above this crate's manifest.
#[must_use]
pub fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest.ancestors().nth(2).unwrap_or(manifest).to_path_buf()
}

/// Default JSON path: the workspace root for full runs; `target/` for quick
/// runs, so that a CI smoke run never overwrites real figures.
#[must_use]
pub fn default_out(quick: bool) -> PathBuf {
    let root = workspace_root();
    if quick {
        root.join("target").join("bench-results-quick.json")
    } else {
        root.join("bench-results.json")
    }
}

/// Why a run failed.
#[derive(Debug)]
pub enum BenchError {
    /// The two libraries gave different answers on the same inputs: the
    /// comparison would be meaningless.
    Disagree {
        /// The case.
        case: String,
        /// What was compared (`points`, `derivatives`, ...).
        what: &'static str,
        /// Largest absolute difference over all parameters.
        max_abs: f64,
        /// The magnitude it is relative to.
        scale: f64,
        /// The parameter where it occurred.
        at: f64,
        /// The allowed relative difference.
        tol: f64,
    },
    /// Building the inputs failed.
    Setup(String),
    /// Writing the results failed.
    Io(PathBuf, std::io::Error),
}

impl fmt::Display for BenchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Disagree { case, what, max_abs, scale, at, tol } => write!(
                f,
                "{case}: ours and the peer disagree on {what}: max |difference| {max_abs:e} \
                 at u = {at} is {:e} of the scale {scale:e} (allowed {tol:e})",
                max_abs / scale
            ),
            Self::Setup(m) => write!(f, "setup failed: {m}"),
            Self::Io(p, e) => write!(f, "cannot write {}: {e}", p.display()),
        }
    }
}

impl std::error::Error for BenchError {}

/// Relative agreement required between ours and a peer.
pub const AGREEMENT_TOL: f64 = 1e-9;

/// Check that two sequences of 3-vectors agree to [`AGREEMENT_TOL`] relative to
/// `max(1, largest coordinate magnitude of ours)`.
///
/// # Errors
/// [`BenchError::Disagree`] with the worst difference.
pub fn check_agree(
    case: &str,
    what: &'static str,
    params: &[f64],
    ours: &[[f64; 3]],
    peer: &[[f64; 3]],
) -> Result<(), BenchError> {
    assert_eq!(ours.len(), peer.len());
    let mut scale: f64 = 1.0;
    let (mut max_abs, mut at) = (0.0f64, f64::NAN);
    for ((a, b), &u) in ours.iter().zip(peer).zip(params) {
        for c in 0..3 {
            scale = scale.max(a[c].abs());
            let d = (a[c] - b[c]).abs();
            // A NaN on either side counts as an infinite difference.
            let d = if d.is_nan() { f64::INFINITY } else { d };
            if d > max_abs || at.is_nan() {
                max_abs = max_abs.max(d);
                at = u;
            }
        }
    }
    if max_abs > AGREEMENT_TOL * scale {
        return Err(BenchError::Disagree {
            case: case.to_owned(),
            what,
            max_abs,
            scale,
            at,
            tol: AGREEMENT_TOL,
        });
    }
    Ok(())
}

/// One line of `bench-results.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Record {
    /// The case name.
    pub case: String,
    /// Our median nanoseconds per evaluation.
    pub ours_ns: f64,
    /// The peer (`crate version`), or `null`.
    pub peer: Option<String>,
    /// The peer's median nanoseconds per evaluation, or `null`.
    pub peer_ns: Option<f64>,
    /// `peer_ns / ours_ns`, or `null`.
    pub speedup: Option<f64>,
    /// Free text, e.g. the compute bound; the field is left out when `None`,
    /// so records without one have exactly the five fields above.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// Median and spread of one side's runs, in ns per evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// The median.
    pub median: f64,
    /// The fastest run.
    pub min: f64,
    /// The slowest run.
    pub max: f64,
}

impl Stats {
    /// Statistics of a non-empty sample.
    ///
    /// # Panics
    /// If `v` is empty.
    #[must_use]
    pub fn of(v: &[f64]) -> Self {
        assert!(!v.is_empty());
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        let m = s.len();
        let median = if m % 2 == 1 { s[m / 2] } else { 0.5 * (s[m / 2 - 1] + s[m / 2]) };
        Self { median, min: s[0], max: s[m - 1] }
    }

    /// `(max - min) / median`: how noisy the runs were.
    #[must_use]
    pub fn spread(&self) -> f64 {
        (self.max - self.min) / self.median
    }
}

/// The outcome of one case: the JSON record plus the spreads for the table.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// What goes to the JSON.
    pub record: Record,
    /// Our runs.
    pub ours: Stats,
    /// The peer's runs.
    pub peer: Option<Stats>,
    /// The case note.
    pub note: String,
    /// The case's flop count per evaluation, if counted.
    pub flops: Option<f64>,
}

fn time_ns_per_eval(batch: &mut Batch, evals: usize) -> f64 {
    let t = Instant::now();
    batch();
    t.elapsed().as_nanos() as f64 / evals as f64
}

/// Warm up, then time both sides `runs` times, alternating.
pub fn run_case(mut case: Case, runs: usize) -> Outcome {
    (case.ours)();
    if let Some(p) = case.peer.as_mut() {
        (p.batch)();
    }
    let mut ours = Vec::with_capacity(runs);
    let mut peer = Vec::with_capacity(runs);
    for r in 0..runs {
        let ours_first = r % 2 == 0;
        if ours_first {
            ours.push(time_ns_per_eval(&mut case.ours, case.evals));
        }
        if let Some(p) = case.peer.as_mut() {
            peer.push(time_ns_per_eval(&mut p.batch, case.evals));
        }
        if !ours_first {
            ours.push(time_ns_per_eval(&mut case.ours, case.evals));
        }
    }
    let ours = Stats::of(&ours);
    let peer_stats = case.peer.as_ref().map(|_| Stats::of(&peer));
    let record = Record {
        case: case.name,
        ours_ns: ours.median,
        peer: case.peer.as_ref().map(|p| p.name.to_owned()),
        peer_ns: peer_stats.map(|s| s.median),
        speedup: peer_stats.map(|s| s.median / ours.median),
        note: {
            let bound = case.flops.map(|f| {
                format!(
                    "{f:.0} flop per evaluation; compute bound {:.2} ns at this run's \
                     {:.1} flop/ns ({}), {:.2} ns at the build's {PEAK_FLOP_PER_NS:.1} flop/ns, \
                     {:.2} ns at {AVX2_FMA_FLOP_PER_NS:.1} flop/ns (AVX2+FMA); ours {:.1}x the bound",
                    bound_ns(f),
                    run_peak_flop_per_ns(),
                    armature::simd::level(),
                    f / PEAK_FLOP_PER_NS,
                    f / AVX2_FMA_FLOP_PER_NS,
                    ours.median / bound_ns(f),
                )
            });
            match (bound, case.measured.take()) {
                (Some(b), Some(m)) => Some(format!("{b}; {m}")),
                (b, m) => b.or(m),
            }
        },
    };
    Outcome { record, ours, peer: peer_stats, note: case.note, flops: case.flops }
}

/// The results as a text table, with run spreads and the notes underneath.
#[must_use]
pub fn table(outcomes: &[Outcome], runs: usize) -> String {
    let w = outcomes.iter().map(|o| o.record.case.len()).max().unwrap_or(4).max(4);
    let pw = outcomes
        .iter()
        .filter_map(|o| o.record.peer.as_ref().map(String::len))
        .max()
        .unwrap_or(4)
        .max(4);
    let mut s = format!(
        "{:<w$}  {:>9}  {:<pw$}  {:>9}  {:>8}  {:>13}  {:>8}  {:>7}\n",
        "case", "ours ns", "peer", "peer ns", "speedup", "spread o/p", "bound ns", "x bound"
    );
    s.push_str(&format!("{}\n", "-".repeat(w + pw + 74)));
    let dash = "-".to_owned();
    for o in outcomes {
        let r = &o.record;
        s.push_str(&format!(
            "{:<w$}  {:>9.2}  {:<pw$}  {:>9}  {:>8}  {:>5.0}%/{:>5}  {:>8}  {:>7}\n",
            r.case,
            r.ours_ns,
            r.peer.as_ref().unwrap_or(&dash),
            r.peer_ns.map_or(dash.clone(), |v| format!("{v:.2}")),
            r.speedup.map_or(dash.clone(), |v| format!("{v:.2}x")),
            100.0 * o.ours.spread(),
            o.peer.map_or(dash.clone(), |p| format!("{:.0}%", 100.0 * p.spread())),
            o.flops.map_or(dash.clone(), |f| format!("{:.2}", bound_ns(f))),
            o.flops.map_or(dash.clone(), |f| format!("{:.1}x", r.ours_ns / bound_ns(f))),
        ));
    }
    s.push_str(&format!(
        "\nns = median nanoseconds per evaluation over {runs} runs; \
         spread = (slowest - fastest) / median, ours/peer;\n\
         bound = our hand-counted flops per evaluation [in brackets below] at this run's \
         peak, {:.1} flop/ns\n(the evaluators' SIMD level: {level}, detected at run time; \
         two pipes of {lanes} f64 lanes{fma} at {REF_GHZ} GHz; the build alone: \
         {PEAK_FLOP_PER_NS:.1} flop/ns); x bound = ours / bound.\n",
        run_peak_flop_per_ns(),
        level = armature::simd::level(),
        lanes = run_simd().0,
        fma = if run_simd().1 { ", FMA" } else { ", no FMA" },
    ));
    for o in outcomes {
        s.push_str(&format!("  {}: {}", o.record.case, o.note));
        if let Some(f) = o.flops {
            s.push_str(&format!(" [{f:.0} flop]"));
        }
        s.push('\n');
    }
    s
}

/// Write the records as a pretty-printed JSON list.
///
/// # Errors
/// [`BenchError::Io`] when the file cannot be written.
pub fn write_json(path: &Path, records: &[Record]) -> Result<(), BenchError> {
    let json = serde_json::to_string_pretty(records).expect("records serialise");
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| BenchError::Io(path.to_owned(), e))?;
    }
    std::fs::write(path, json + "\n").map_err(|e| BenchError::Io(path.to_owned(), e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| (*s).to_owned()).collect()
    }

    #[test]
    fn parses_flags_and_env() {
        let c = Config::parse(args(&[]), None).unwrap().unwrap();
        assert!(!c.quick);
        assert_eq!(c.runs, 7);
        assert!(c.out.ends_with("bench-results.json"));
        let c =
            Config::parse(args(&["--runs", "5", "--out", "x.json"]), Some("1")).unwrap().unwrap();
        assert!(c.quick);
        assert_eq!((c.runs, c.out.as_path()), (5, Path::new("x.json")));
        let c = Config::parse(args(&["--quick"]), Some("0")).unwrap().unwrap();
        assert_eq!((c.quick, c.runs), (true, 3));
        assert!(!Config::parse(args(&[]), Some("0")).unwrap().unwrap().quick);
        assert!(Config::parse(args(&["--runs", "0"]), None).is_err());
        assert!(Config::parse(args(&["--runs"]), None).is_err());
        assert!(Config::parse(args(&["--bogus"]), None).is_err());
        assert!(Config::parse(args(&["--help"]), None).unwrap().is_none());
    }

    #[test]
    fn median_and_spread() {
        let s = Stats::of(&[3.0, 1.0, 2.0]);
        assert_eq!((s.median, s.min, s.max), (2.0, 1.0, 3.0));
        assert_eq!(Stats::of(&[1.0, 4.0]).median, 2.5);
        assert_eq!(s.spread(), 1.0);
    }

    #[test]
    fn agreement_check_fails_loudly() {
        let u = [0.5, 0.6];
        let a = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        let mut b = a;
        assert!(check_agree("c", "points", &u, &a, &b).is_ok());
        b[1][2] += 1e-6;
        let e = check_agree("c", "points", &u, &a, &b).unwrap_err();
        assert!(matches!(e, BenchError::Disagree { at, .. } if at == 0.6), "{e}");
        b[1][2] = f64::NAN;
        assert!(check_agree("c", "points", &u, &a, &b).is_err());
    }

    #[test]
    fn json_has_exactly_the_five_fields_with_nulls_and_an_optional_note() {
        let r = vec![
            Record {
                case: "a".into(),
                ours_ns: 1.0,
                peer: Some("p 1".into()),
                peer_ns: Some(3.0),
                speedup: Some(3.0),
                note: None,
            },
            Record {
                case: "b".into(),
                ours_ns: 2.0,
                peer: None,
                peer_ns: None,
                speedup: None,
                note: None,
            },
            Record {
                case: "c".into(),
                ours_ns: 2.0,
                peer: None,
                peer_ns: None,
                speedup: None,
                note: Some("bound".into()),
            },
        ];
        let v: serde_json::Value = serde_json::to_value(&r).unwrap();
        let expect = serde_json::json!([
            {"case": "a", "ours_ns": 1.0, "peer": "p 1", "peer_ns": 3.0, "speedup": 3.0},
            {"case": "b", "ours_ns": 2.0, "peer": null, "peer_ns": null, "speedup": null},
            {"case": "c", "ours_ns": 2.0, "peer": null, "peer_ns": null, "speedup": null,
             "note": "bound"}
        ]);
        assert_eq!(v, expect);
    }
}
