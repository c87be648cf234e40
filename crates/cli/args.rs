//! Command-line arguments: raw clap definitions, then validation into the
//! library's parameter types.

use clap::{Args, Parser, Subcommand, ValueEnum};

/// Linear stability analysis of laser-driven light sails with damped internal
/// degrees of freedom (Rafat et al., "Self-stabilization of light sails by
/// damped internal degrees of freedom").
///
/// Exit status: 0 success, 1 numerical failure, 2 bad input.
#[derive(Debug, Parser)]
#[command(name = "sailstab", version, about, long_about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Linearise a sail about its equilibrium: Jacobian, characteristic
    /// polynomial, eigenvalues with guaranteed radii and the stability
    /// verdict (defaults: the paper's Sec. VI parameter set).
    Eig(EigArgs),
    /// Roots of real polynomials with guaranteed inclusion radii, and their
    /// stability verdict with Routh–Hurwitz counts.
    Roots(RootsArgs),
    /// Eigenvalues against one swept parameter, each branch tracked
    /// continuously (the data behind the paper's Fig. 3); the values are
    /// converged approximations, without the radii that `eig` and `roots`
    /// give.
    Table(TableArgs),
    /// Sweep one parameter and report the events along it, each refined to
    /// full precision: exceptional points (with splitting exponent and
    /// Petermann factor), coalescences of complex pairs, stability changes.
    Trace(TraceArgs),
    /// Stability map over two parameters: spectral abscissa and root counts
    /// on a grid, with the printed boundaries φ_min and k_min beside them.
    Map(MapArgs),
    /// Hold every printed formula and stability condition of the paper
    /// against first principles (the d'Alembert engine, AD polynomials,
    /// boundaries located numerically) at random parameter points.
    Check(CheckArgs),
    /// Locate exceptional points (real double roots of the characteristic
    /// polynomial in Γ, all at once) and coalescence points (complex double
    /// roots in the (k, Γ) plane, by Newton).
    #[command(subcommand)]
    Locate(LocateCommand),
}

#[derive(Debug, Args)]
pub struct MapArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    /// The parameter along x
    #[arg(long, value_enum)]
    pub x: crate::sail::Over,
    /// First x value
    #[arg(long, allow_negative_numbers = true)]
    pub x_from: f64,
    /// Last x value
    #[arg(long, allow_negative_numbers = true)]
    pub x_to: f64,
    /// Number of x values, ends included
    #[arg(long, default_value_t = 101)]
    pub x_points: usize,
    /// Logarithmic spacing in x
    #[arg(long)]
    pub x_log: bool,
    /// The parameter along y
    #[arg(long, value_enum)]
    pub y: crate::sail::Over,
    /// First y value
    #[arg(long, allow_negative_numbers = true)]
    pub y_from: f64,
    /// Last y value
    #[arg(long, allow_negative_numbers = true)]
    pub y_to: f64,
    /// Number of y values, ends included
    #[arg(long, default_value_t = 101)]
    pub y_points: usize,
    /// Logarithmic spacing in y
    #[arg(long)]
    pub y_log: bool,
    #[command(flatten)]
    pub out: OutputArgs,
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Random parameter points per item
    #[arg(long, default_value_t = 12)]
    pub samples: usize,
    /// Seed of the sampling
    #[arg(long, default_value_t = 20261213)]
    pub seed: u64,
    /// Print one JSON object instead of the readable table
    #[arg(long)]
    pub json: bool,
    /// Print the markdown table that docs/errata.md embeds
    #[arg(long, conflicts_with = "json")]
    pub markdown: bool,
    /// Exit with status 1 if any item disagrees
    #[arg(long)]
    pub strict: bool,
}

#[derive(Debug, Subcommand)]
pub enum LocateCommand {
    /// All real double roots in Γ > 0 at the given sail parameters
    /// (--gamma is ignored: Γ is what is solved for).
    Ep(EpArgs),
    /// The curve Γ_EP(k): exceptional points for k/k_min from A to B (MM).
    EpCurve(EpCurveArgs),
    /// A coalescence point: a complex double root of the characteristic
    /// polynomial, by Newton on P = P′ = 0 in (k, Γ, Re λ, Im λ) with exact
    /// (AD) parameter derivatives (--k/--k-ratio and --gamma are ignored: they
    /// are solved for).
    Coalescence(CoalescenceArgs),
}

#[derive(Debug, Args)]
pub struct CoalescenceArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    /// Start Newton at this k/k_min (MM)
    #[arg(
        long,
        allow_negative_numbers = true,
        conflicts_with = "near_k",
        required_unless_present = "near_k"
    )]
    pub near_k_ratio: Option<f64>,
    /// Start Newton at this spring constant k (any model with k)
    #[arg(long, allow_negative_numbers = true)]
    pub near_k: Option<f64>,
    /// Start Newton at this Γ [default: where two complex roots come closest
    /// on a log grid Γ ∈ [1e-4, 10] at the starting k]
    #[arg(long, allow_negative_numbers = true)]
    pub near_gamma: Option<f64>,
    /// Print one JSON object instead of the readable summary
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct EpArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    /// Print one JSON object instead of the readable table
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct EpCurveArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    /// First k/k_min
    #[arg(long, allow_negative_numbers = true)]
    pub k_ratio_from: f64,
    /// Last k/k_min
    #[arg(long, allow_negative_numbers = true)]
    pub k_ratio_to: f64,
    /// Number of k values, ends included
    #[arg(long, default_value_t = 21)]
    pub points: usize,
    /// Print one JSON object instead of the readable table
    #[arg(long)]
    pub json: bool,
}

/// Output format of `sailstab table`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    Csv,
    Json,
}

/// Where and how a large result is written, shared by `table` and `map`.
#[derive(Debug, Args)]
pub struct OutputArgs {
    /// Output format
    #[arg(long, value_enum, default_value = "csv")]
    pub format: TableFormat,
    /// JSON output (same as --format json)
    #[arg(long)]
    pub json: bool,
    /// Write to FILE (completely or not at all) instead of stdout
    #[arg(long, value_name = "FILE")]
    pub output: Option<String>,
}

impl OutputArgs {
    /// The format, `--json` winning over `--format`.
    pub fn format(&self) -> TableFormat {
        if self.json {
            TableFormat::Json
        } else {
            self.format
        }
    }
}

/// The swept parameter and its values, shared by `table` and `trace`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The parameter to sweep
    #[arg(long, value_enum)]
    pub over: crate::sail::Over,
    /// First value of the sweep
    #[arg(long, allow_negative_numbers = true)]
    pub from: f64,
    /// Last value of the sweep
    #[arg(long, allow_negative_numbers = true)]
    pub to: f64,
    /// Number of values, ends included
    #[arg(long, default_value_t = 101)]
    pub points: usize,
    /// Logarithmic spacing (both ends must be positive)
    #[arg(long)]
    pub log: bool,
}

#[derive(Debug, Args)]
pub struct TableArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    #[command(flatten)]
    pub sweep: SweepArgs,
    #[command(flatten)]
    pub out: OutputArgs,
}

#[derive(Debug, Args)]
pub struct TraceArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Report two complex pairs as coalescing where their distance, relative
    /// to their size, has a local minimum below this
    #[arg(long, default_value_t = 0.05)]
    pub coalescence_distance: f64,
    /// Print one JSON object instead of the readable list
    #[arg(long)]
    pub json: bool,
}

/// Output format of `sailstab roots`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RootsFormat {
    /// Readable table
    Table,
    /// One JSON object per polynomial and line (same as --json)
    Json,
    /// One CSV row per root
    Csv,
}

#[derive(Debug, Args)]
pub struct RootsArgs {
    /// Coefficients in descending powers: `sailstab roots 1 0 -2` is λ² − 2
    #[arg(allow_negative_numbers = true, value_name = "COEFF")]
    pub coefficients: Vec<f64>,
    /// Read polynomials from FILE, one per line (whitespace or comma
    /// separated, descending powers; `#` starts a comment line; `-` is stdin)
    #[arg(long, value_name = "FILE")]
    pub file: Option<String>,
    /// Output format
    #[arg(long, value_enum, default_value = "table")]
    pub format: RootsFormat,
    /// JSON output, one object per line (same as --format json)
    #[arg(long)]
    pub json: bool,
    /// Print on stderr how long root finding took (parsing and printing
    /// excluded): for benchmarking root finding, e.g. against numpy.roots
    #[arg(long)]
    pub timing: bool,
    /// With --timing: run root finding this many times over the input and
    /// report the fastest run (the first touches cold memory)
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000), requires = "timing")]
    pub timing_runs: u32,
}

/// The sail models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Model {
    /// Moveable Mass sail (Sec. III), state (x, y, θ, ξ, ẋ, ẏ, θ̇, ξ̇).
    Mm,
    /// Moving Arms sail (Appendix B), state (x, y, θ, α, ẋ, ẏ, θ̇, α̇).
    Ma,
    /// Simple rigid sail (Appendix A), state (x, y, θ, ẋ, ẏ, θ̇).
    Simple,
}

impl Model {
    pub fn parse_name(name: &str) -> Option<Model> {
        <Model as ValueEnum>::from_str(name, true).ok()
    }
}

/// Sail parameters, shared by every command that takes a sail.
#[derive(Debug, Clone, Args)]
pub struct SailArgs {
    /// Sail model [default: mm, or the preset's]
    #[arg(long, value_enum)]
    pub model: Option<Model>,
    /// Load a parameter preset by name (fig3a, fig3b, fig3c, fig4,
    /// sec6-default, appc-nominal, simple-default, ma-default); flags override it
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
    /// Minimum beam intensity δ₀ ≥ 0 [default: 0; MA 0.1]
    #[arg(long, allow_negative_numbers = true)]
    pub delta0: Option<f64>,
    /// Mass ratio ε ∈ (0, 1), MM only [default: 0.1]
    #[arg(long, allow_negative_numbers = true)]
    pub epsilon: Option<f64>,
    /// Mirror angle φ in radians, (0, π/2)
    #[arg(long, allow_negative_numbers = true, conflicts_with = "phi_ratio")]
    pub phi: Option<f64>,
    /// Mirror angle as φ/φ_min (MM, simple) [default: 1.05]
    #[arg(long, allow_negative_numbers = true)]
    pub phi_ratio: Option<f64>,
    /// Spring constant k ≥ 0 (MM, MA) [default: MA 1]
    #[arg(long, allow_negative_numbers = true, conflicts_with = "k_ratio")]
    pub k: Option<f64>,
    /// Spring constant as k/k_min (MM) [default: 1.1]
    #[arg(long, allow_negative_numbers = true)]
    pub k_ratio: Option<f64>,
    /// Damping coefficient Γ ≥ 0 (MM, MA) [default: 0.01; MA 0.1]
    #[arg(long, allow_negative_numbers = true)]
    pub gamma: Option<f64>,
    /// Rest half-angle α₀ of the MA hinge, (0, π) without π/2 [default: 1]
    #[arg(long, allow_negative_numbers = true)]
    pub alpha0: Option<f64>,
}

#[derive(Debug, Args)]
pub struct EigArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    /// Print one JSON object instead of the readable table
    #[arg(long)]
    pub json: bool,
}
