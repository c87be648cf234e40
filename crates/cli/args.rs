//! Command-line arguments as clap parses them (typed values only: every
//! `NAME=VALUE`, `I/N` and `FROM:TO[:log]` by its value parser), and one
//! conversion per command into the application layer's request
//! (`…Args::request`), where every default and rule lives.

use crate::output::OutputArgs;
use clap::{Args, Parser, Subcommand};
use sailstab_app::axis::{AxisRequest, Spacing};
use sailstab_app::check::CheckRequest;
use sailstab_app::coalescence::CoalescenceRequest;
use sailstab_app::design::DesignCheckRequest;
use sailstab_app::eig::EigRequest;
use sailstab_app::ensemble::{EnsembleOptions, EnsembleRequest, RangeRequest, RunOptions};
use sailstab_app::ep::{EpCurveRequest, EpRequest};
use sailstab_app::error::AppError;
use sailstab_app::map::MapRequest;
use sailstab_app::optimize::{Objective, OptimizeOptions, OptimizeRequest, Sense};
use sailstab_app::sail::{flag, SailRequest};
use sailstab_app::simulate::{IntegratorRequest, SimulateRequest};
use sailstab_app::table::TableRequest;
use sailstab_app::trace::TraceRequest;
use sailstab_sails::any::canonical_name;

/// A count of points or samples: a whole number of at least 1 (a sign or a
/// fraction is named as such).
/// A request's field as the command line spells it: its flag
/// (`ic_points` is `--ic-points`), the value after it where one is given.
pub fn cli_spelling(name: &str, value: Option<&str>) -> String {
    match value {
        Some(v) => format!("--{} {v}", flag(name)),
        None => format!("--{}", flag(name)),
    }
}

/// The error with its fields spelled as flags.
pub fn spelled(e: AppError) -> AppError {
    e.spelled(&cli_spelling)
}

/// A message of the application layer (a warning) with its fields
/// spelled as flags.
pub fn spelled_text(m: &str) -> String {
    sailstab_app::error::spell(m, &cli_spelling)
}

fn count(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(_) if s.parse::<f64>().is_ok() => {
            Err(format!("must be a positive whole number, got {s}"))
        }
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

/// A number of samples: a whole number of at least 2 (the two ends).
fn two_or_more(s: &str) -> Result<usize, String> {
    if s.trim().parse::<usize>().is_ok_and(|n| n < 2) {
        return Err("must be at least 2 (the two ends)".into());
    }
    count(s)
}

/// `NAME=VALUE` with a number for VALUE (the name in its one spelling).
fn name_value(s: &str) -> Result<(String, f64), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}': expected NAME=VALUE, e.g. gamma=0.02"))?;
    let v: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("'{s}': '{}' is not a number", value.trim()))?;
    Ok((canonical_name(name.trim()), v))
}

/// `--init NAME=VALUE`: a state component's name as written.
fn init_value(s: &str) -> Result<(String, f64), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("{s}: expected NAME=VALUE, e.g. x=0.5"))?;
    let v: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("{s}: '{value}' is not a number"))?;
    Ok((name.trim().to_string(), v))
}

/// `NAME=FROM:TO` or `NAME=FROM:TO:log`.
fn range(s: &str) -> Result<RangeRequest, String> {
    let bad = |why: &str| format!("{s}: {why}");
    let (name, rest) = s
        .split_once('=')
        .ok_or_else(|| bad("expected NAME=FROM:TO or NAME=FROM:TO:log"))?;
    let parts: Vec<&str> = rest.split(':').collect();
    let spacing = match parts.as_slice() {
        [_, _] => Spacing::Linear,
        [_, _, "log"] => Spacing::Log,
        [_, _, other] => return Err(bad(&format!("'{other}' is not 'log'"))),
        _ => return Err(bad("expected FROM:TO or FROM:TO:log")),
    };
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .map_err(|_| bad(&format!("'{t}' is not a number")))
    };
    Ok(RangeRequest {
        name: canonical_name(name.trim()),
        from: num(parts[0])?,
        to: num(parts[1])?,
        spacing,
    })
}

/// `X,Y` or `X,Y,LABEL`: two numbers and the mark's legend entry.
fn point(s: &str) -> Result<(f64, f64, Option<String>), String> {
    let mut parts = s.splitn(3, ',');
    let (Some(x), Some(y)) = (parts.next(), parts.next()) else {
        return Err(format!(
            "{s}: expected X,Y or X,Y,LABEL, e.g. 4.69,0.0125,coalescence"
        ));
    };
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{s}: '{t}' is not a finite number"))
    };
    let label = parts
        .next()
        .map(|l| l.trim().to_string())
        .filter(|l| !l.is_empty());
    Ok((num(x)?, num(y)?, label))
}

/// `I/N` (whole numbers; the request checks 1 ≤ I ≤ N).
fn shard(s: &str) -> Result<(usize, usize), String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("{s}: expected I/N, e.g. 3/8"))?;
    let num = |t: &str| {
        t.trim()
            .parse::<usize>()
            .map_err(|_| format!("{s}: '{t}' is not a whole number"))
    };
    Ok((num(i)?, num(n)?))
}

/// Linear stability analysis of laser-driven light sails with damped internal
/// degrees of freedom (Rafat et al., "Self-stabilization of light sails by
/// damped internal degrees of freedom").
///
/// Every quantity is non-dimensional, in the Appendix C scales (MM and
/// simple: mass M, length L, time t_s = √(MLc/2I₀A); MA: Appendix B's) unless
/// a command says otherwise.
///
/// Exit status: 0 success, 1 numerical failure or a failed write, 2 bad
/// input, 130 interrupted (a partly written --output file is removed).
#[derive(Debug, Parser)]
#[command(name = "sailstab", version, about, long_about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// No progress on stderr (as SAILSTAB_QUIET=1 does)
    #[arg(long, short = 'q', global = true)]
    pub quiet: bool,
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
    /// Choose parameters: the point of a box where the decay is fastest
    /// (the least spectral abscissa max Re λ), or with --maximize slowest
    /// (the worst case over a tolerance box), by a scan, a deterministic
    /// multistart and bounded Nelder–Mead searches (docs/optimize.md)
    Optimize(OptimizeArgs),
    /// Hold every printed formula and stability condition of the paper
    /// against first principles (the d'Alembert engine, AD polynomials,
    /// boundaries located numerically) at random parameter points.
    Check(CheckArgs),
    /// Locate exceptional points (real double roots of the characteristic
    /// polynomial in Γ, all at once) and coalescence points (complex double
    /// roots in the (k, Γ) plane, by Newton).
    #[command(subcommand)]
    Locate(LocateCommand),
    /// Integrate the full nonlinear equations of motion from the
    /// equilibrium plus offsets (DOP853, the paper's Sec. IV–V): peaks,
    /// damping times and the damper's heat, and the time series with
    /// --output (defaults: the paper's Fig. 4 case needs
    /// `--preset fig4 --init x=0.5 --init theta=0.35 --init vx=0.15 --init vtheta=0.15`).
    Simulate(SimulateArgs),
    /// Run the paper's Sec. VI ensemble (Figs. 6–7): one parameter varied
    /// at a time about a base point, a grid of initial offsets for each
    /// value, damping times and heat summarised as percentiles per group;
    /// parallel, resumable (--trajectories, --resume), and shardable over
    /// machines (--shard I/N, then `merge`).
    Ensemble(EnsembleArgs),
    /// Draw the paper's figures as SVG or PNG (by the --output name's
    /// extension), computed live or read from a file that `table`, `map`,
    /// `simulate` or `ensemble` wrote (--input)
    #[command(subcommand)]
    Plot(PlotCommand),
    /// Put the shard files of `ensemble --shard I/N` together into the
    /// result the unsharded run gives (refusing shards of other settings,
    /// duplicates and missing ones).
    Merge(MergeArgs),
    /// Sail design files (docs/designs.md): check one
    #[command(subcommand)]
    Design(DesignCommand),
}

#[derive(Debug, Subcommand)]
pub enum DesignCommand {
    /// Parse and validate a design file, then summarise it: coordinates,
    /// parameters, masses, the start point (mass matrix and its condition,
    /// validity), the equilibrium, the verdict, and its printed closed
    /// forms held against the first-principles route
    Check(DesignCheckArgs),
}

#[derive(Debug, Args)]
pub struct DesignCheckArgs {
    /// The design file (TOML)
    #[arg(value_name = "FILE")]
    pub file: std::path::PathBuf,
    /// Set a parameter by name, e.g. --set gamma=0.02 (repeatable)
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = name_value, allow_hyphen_values = true)]
    pub set: Vec<(String, f64)>,
    #[command(flatten)]
    pub out: OutputArgs,
}

impl DesignCheckArgs {
    pub fn request(&self) -> Result<DesignCheckRequest, AppError> {
        DesignCheckRequest::new(self.file.clone(), self.set.clone())
    }
}

/// Sail parameters, shared by every command that takes a sail. Names as in
/// the output (`--phi-ratio` is `phi_ratio`).
#[derive(Debug, Clone, Args)]
pub struct SailArgs {
    /// Sail model: mm (Moveable Mass, Sec. III), ma (Moving Arms,
    /// Appendix B) or simple (rigid, Appendix A) [default: mm, or the
    /// preset's]
    #[arg(long, value_name = "MODEL")]
    pub model: Option<String>,
    /// Load a parameter preset by name (fig3a, fig3b, fig3c, fig4,
    /// sec6-default, appc-nominal, simple-default, ma-default); flags override it
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
    /// Minimum beam intensity δ₀ ≥ 0 [default: 0; MA 0.1]
    #[arg(long, allow_hyphen_values = true)]
    pub delta0: Option<f64>,
    /// Mass ratio ε ∈ (0, 1), MM only [default: 0.1]
    #[arg(long, allow_hyphen_values = true)]
    pub epsilon: Option<f64>,
    /// Mirror angle φ in radians, (0, π/2) [default: MA 0.2]
    #[arg(long, allow_hyphen_values = true)]
    pub phi: Option<f64>,
    /// Mirror angle as φ/φ_min (MM, simple) [default: 1.05]
    #[arg(long, alias = "phi_ratio", allow_hyphen_values = true)]
    pub phi_ratio: Option<f64>,
    /// Spring constant k ≥ 0 (MM, MA) [default: MA 1]
    #[arg(long, allow_hyphen_values = true)]
    pub k: Option<f64>,
    /// Spring constant as k/k_min (MM) [default: 1.1]
    #[arg(long, alias = "k_ratio", allow_hyphen_values = true)]
    pub k_ratio: Option<f64>,
    /// Damping coefficient Γ ≥ 0 (MM, MA) [default: 0.01; MA 0.1]
    #[arg(long, allow_hyphen_values = true)]
    pub gamma: Option<f64>,
    /// Rest half-angle α₀ of the MA hinge, (0, π) without π/2 [default: 1]
    #[arg(long, allow_hyphen_values = true)]
    pub alpha0: Option<f64>,
    /// A sail design file (TOML, docs/designs.md) instead of a built-in
    /// model; its parameters are set with --set (or the flags above, where
    /// it has a parameter of that name)
    #[arg(long, value_name = "FILE")]
    pub design: Option<std::path::PathBuf>,
    /// Set a parameter by name, e.g. --set gamma=0.02 (repeatable; after
    /// the flags above)
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = name_value, allow_hyphen_values = true)]
    pub set: Vec<(String, f64)>,
    /// How a design's equations are evaluated: compiled (programs built
    /// once from the formulas, with exact symbolic derivatives) or
    /// reference (the formula interpreter through the d'Alembert engine,
    /// for cross-checks; the same equations, slower)
    #[arg(long, value_enum, default_value = "compiled", value_name = "ROUTE")]
    pub design_route: DesignRouteArg,
}

/// `--design-route`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DesignRouteArg {
    Compiled,
    Reference,
}

impl From<DesignRouteArg> for sailstab_design::compiled::Route {
    fn from(r: DesignRouteArg) -> Self {
        match r {
            DesignRouteArg::Compiled => Self::Compiled,
            DesignRouteArg::Reference => Self::Reference,
        }
    }
}

impl SailArgs {
    /// The parameters given, by name: the named flags, then every --set.
    pub fn given(&self) -> Vec<(String, f64)> {
        self.flags()
            .map(|(n, v)| (n.to_string(), v))
            .chain(self.set.iter().cloned())
            .collect()
    }

    /// The parameters given by their own flags, by name.
    fn flags(&self) -> impl Iterator<Item = (&'static str, f64)> {
        sailstab_sails::any::given_values([
            self.delta0,
            self.epsilon,
            self.phi,
            self.phi_ratio,
            self.k,
            self.k_ratio,
            self.gamma,
            self.alpha0,
        ])
    }

    /// The first sail flag given, if any (for a refusal where a file
    /// brings its own sail).
    pub fn named(&self) -> Option<String> {
        if self.model.is_some() {
            return Some("--model".into());
        }
        if self.preset.is_some() {
            return Some("--preset".into());
        }
        if self.design.is_some() {
            return Some("--design".into());
        }
        if self.design_route != DesignRouteArg::Compiled {
            return Some("--design-route".into());
        }
        // given(): the named flags first, then every --set.
        let given = self.given();
        if given.len() > self.set.len() {
            return Some(format!("--{}", flag(&given[0].0)));
        }
        self.set.first().map(|(n, v)| format!("--set {n}={v}"))
    }

    /// The sail the flags describe ([`SailRequest::new`]); a refusal of a
    /// value given by `--set` quotes it as typed (`--set muu=0.1`), not as
    /// a flag that was never given.
    pub fn request(&self) -> Result<SailRequest, AppError> {
        if let Some(e) = self.repeated() {
            return Err(e);
        }
        SailRequest::new(
            self.model.as_deref(),
            self.preset.as_deref(),
            self.design.as_deref(),
            self.given(),
        )
        .and_then(|r| r.with_design_route(self.design_route.into()))
        .map_err(|e| self.as_typed(e))
        .map(|r| {
            let typed = self
                .set
                .iter()
                .map(|(n, v)| (n.clone(), format!("--set {n}={v}")))
                .collect();
            r.typed_as(typed)
        })
    }

    /// A parameter given twice, named as the user gave it: by `--set` and
    /// by its own flag, or by two `--set`.
    fn repeated(&self) -> Option<AppError> {
        let named: Vec<(&str, f64)> = self.flags().collect();
        for (i, (n, v)) in self.set.iter().enumerate() {
            let name = canonical_name(n.trim());
            if let Some((f, w)) = named.iter().find(|(f, _)| *f == name) {
                return Some(AppError::Usage(format!(
                    "--set {n}={v} conflicts with --{} {w}: both set {name}; give one",
                    flag(f)
                )));
            }
            let before = &self.set[..i];
            if let Some((m, w)) = before
                .iter()
                .find(|(m, _)| canonical_name(m.trim()) == name)
            {
                return Some(AppError::Usage(format!(
                    "--set {n}={v} is given twice (first as --set {m}={w}): give it once"
                )));
            }
        }
        None
    }

    fn as_typed(&self, e: AppError) -> AppError {
        let e = spelled(e);
        let rewrite = |m: &str| -> Option<String> {
            self.set.iter().rev().find_map(|(n, v)| {
                let rest = m.strip_prefix(&format!("--{}", flag(n)))?;
                rest.starts_with([':', ' '])
                    .then(|| format!("--set {n}={v}{rest}"))
            })
        };
        match e {
            AppError::Usage(m) => AppError::Usage(rewrite(&m).unwrap_or(m)),
            AppError::UnknownName { name, message } => AppError::UnknownName {
                message: rewrite(&message).unwrap_or(message),
                name,
            },
            other => other,
        }
    }
}

/// Declares the flags of one swept axis once: `--P NAME`, `--P-from A`,
/// `--P-to B`, `--P-points N`, `--P-log`, each optional (a command's
/// request says which it needs and holds the defaults).
macro_rules! axis_args {
    ($(#[$doc:meta])* $name:ident, $p:literal $(, aliases: $over:literal, $from:literal, $to:literal, $points:literal, $log:literal)?) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Default, Args)]
        pub struct $name {
            /// The swept parameter, by name: those of the sail (e.g. gamma,
            /// k, k_ratio, phi, phi_ratio, delta0, epsilon, alpha0; a
            /// design's own)
            #[arg(id = concat!($p, "_name"), long = $p, value_name = "NAME" $(, visible_alias = $over)?)]
            pub name: Option<String>,
            /// First value
            #[arg(id = concat!($p, "_from"), long = concat!($p, "-from"), allow_hyphen_values = true, value_name = "A" $(, alias = $from)?)]
            pub from: Option<f64>,
            /// Last value
            #[arg(id = concat!($p, "_to"), long = concat!($p, "-to"), allow_hyphen_values = true, value_name = "B" $(, alias = $to)?)]
            pub to: Option<f64>,
            /// Number of values, ends included [default: 101; plot eig
            /// 1000, plot map 201, locate ep-curve 21]
            #[arg(id = concat!($p, "_points"), long = concat!($p, "-points"), value_name = "N", allow_hyphen_values = true, value_parser = count $(, alias = $points)?)]
            pub points: Option<usize>,
            /// Logarithmic spacing (both ends positive)
            #[arg(id = concat!($p, "_log"), long = concat!($p, "-log") $(, alias = $log)?)]
            pub log: bool,
        }

        impl $name {
            /// The axis, every flag but the number of points required.
            pub fn request(&self, default_points: usize) -> Result<AxisRequest, AppError> {
                axis(
                    $p,
                    self.name.as_deref(),
                    self.from,
                    self.to,
                    self.points,
                    self.log,
                    default_points,
                )
            }

            /// Whether any of the axis' flags but `--P-log` is given (a
            /// CSV input's spacing takes that one).
            pub fn named(&self) -> bool {
                self.name.is_some()
                    || self.from.is_some()
                    || self.to.is_some()
                    || self.points.is_some()
            }
        }
    };
}

axis_args!(
    /// The swept parameter along x. (`--over`, `--from`, `--to`,
    /// `--points` and `--log` are accepted for `--x`, `--x-from`, `--x-to`,
    /// `--x-points` and `--x-log`.)
    XAxis, "x", aliases: "over", "from", "to", "points", "log"
);
axis_args!(
    /// The second swept parameter of `map`.
    YAxis, "y"
);

/// Which axis flags an axis needs given.
fn axis(
    p: &str,
    name: Option<&str>,
    from: Option<f64>,
    to: Option<f64>,
    points: Option<usize>,
    log: bool,
    default_points: usize,
) -> Result<AxisRequest, AppError> {
    let missing: Vec<String> = [
        (name.is_none(), format!("--{p}")),
        (from.is_none(), format!("--{p}-from")),
        (to.is_none(), format!("--{p}-to")),
    ]
    .into_iter()
    .filter_map(|(m, f)| m.then_some(f))
    .collect();
    match (name, from, to) {
        (Some(name), Some(from), Some(to)) => Ok(AxisRequest {
            name: name.to_string(),
            from,
            to,
            points: points.unwrap_or(default_points),
            spacing: if log { Spacing::Log } else { Spacing::Linear },
        }),
        _ => Err(AppError::Usage(format!(
            "the following required arguments were not provided: {}",
            missing.join(", ")
        ))),
    }
}

#[derive(Debug, Args)]
pub struct EigArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    /// Also in SI units: rates in 1/s, frequencies in rad/s, k and Γ in
    /// their units, from Appendix C's nominal sail (t_s ≈ 2.92 ms for MM)
    #[arg(long)]
    pub dimensional: bool,
    #[command(flatten)]
    pub out: OutputArgs,
}

impl EigArgs {
    pub fn request(&self) -> Result<EigRequest, AppError> {
        Ok(EigRequest {
            sail: self.sail.request()?,
            dimensional: self.dimensional,
        })
    }
}

/// The integrator's settings, shared by `simulate` and `ensemble`
/// [defaults: rtol 1e-10, atol 1e-12, max-steps 1000000].
#[derive(Debug, Clone, Args)]
pub struct IntegratorArgs {
    /// Relative tolerance of DOP853's local error [default: 1e-10]
    #[arg(long, allow_hyphen_values = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance of DOP853's local error [default: 1e-12]
    #[arg(long, allow_hyphen_values = true)]
    pub atol: Option<f64>,
    /// Largest number of steps per trajectory (a run that needs more ends
    /// as max_steps_reached) [default: 1000000]
    #[arg(long, value_parser = count)]
    pub max_steps: Option<usize>,
}

impl IntegratorArgs {
    /// The first integrator flag given, if any.
    pub fn named(&self) -> Option<String> {
        [
            self.rtol.map(|_| "--rtol"),
            self.atol.map(|_| "--atol"),
            self.max_steps.map(|_| "--max-steps"),
        ]
        .into_iter()
        .flatten()
        .next()
        .map(String::from)
    }

    pub fn request(&self) -> IntegratorRequest {
        IntegratorRequest {
            rtol: self.rtol,
            atol: self.atol,
            max_steps: self.max_steps,
        }
    }
}

/// One trajectory's flags, shared by `simulate` and `plot time|heat`.
#[derive(Debug, Clone, Args)]
pub struct SimRunArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    /// Start offset from the solved equilibrium, NAME=VALUE (repeatable);
    /// names as `eig` prints them (x, y, theta, xi, vx, vy, vtheta, vxi;
    /// MA alpha, valpha); unnamed components start at the equilibrium
    #[arg(long = "init", value_name = "NAME=VALUE", allow_hyphen_values = true, value_parser = init_value)]
    pub init: Vec<(String, f64)>,
    /// The horizon: integrate over [0, T] (non-dimensional time) [default:
    /// 1000]
    #[arg(long, allow_hyphen_values = true, value_name = "T")]
    pub t_end: Option<f64>,
    #[command(flatten)]
    pub integrator: IntegratorArgs,
    /// Samples of the time series, evenly spaced over [0, T] from the
    /// dense output, ends included [default: 10001]
    #[arg(long, value_parser = two_or_more, allow_hyphen_values = true)]
    pub samples: Option<usize>,
}

impl SimRunArgs {
    /// The first flag of the run given, if any (a file brings its own run).
    pub fn named(&self) -> Option<String> {
        self.sail
            .named()
            .or_else(|| self.init.first().map(|(n, v)| format!("--init {n}={v}")))
            .or_else(|| self.t_end.map(|_| "--t-end".into()))
            .or_else(|| self.integrator.named())
            .or_else(|| self.samples.map(|_| "--samples".into()))
    }

    pub fn request(&self) -> Result<SimulateRequest, AppError> {
        SimulateRequest::new(
            self.sail.request()?,
            &self.init,
            self.t_end,
            &self.integrator.request(),
            self.samples,
        )
    }
}

#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub run: SimRunArgs,
    /// Summary format on stdout: text, json; or csv to print the time series
    /// there instead
    #[arg(long, value_enum)]
    pub format: Option<crate::output::FormatArg>,
    /// Same as --format json
    #[arg(long, conflicts_with = "format")]
    pub json: bool,
    /// Print on stderr how long the run took in the process (integration,
    /// sampling and summary; start-up and output excluded): for
    /// benchmarking, e.g. against SciPy's solve_ivp
    #[arg(long)]
    pub timing: bool,
    /// With --timing: run this many times and report the fastest
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000), requires = "timing")]
    pub timing_runs: u32,
    /// Write the time series to FILE (CSV: `t,` every state name,
    /// `W_gamma,E_L,r_H`; JSON if FILE ends in .json), completely or not at all
    #[arg(long, value_name = "FILE")]
    pub output: Option<std::path::PathBuf>,
}

/// An ensemble's plan, shared by `ensemble` and `plot ensemble`.
#[derive(Debug, Clone, Args)]
pub struct EnsemblePlanArgs {
    /// The base point (default: the paper's Sec. VI set δ₀ = 0, ε = 0.1,
    /// φ/φ_min = 1.05, k/k_min = 1.1, Γ = 0.01)
    #[command(flatten)]
    pub sail: SailArgs,
    /// The parameters varied, one at a time, comma-separated [default:
    /// delta0,epsilon,phi_ratio,k_ratio,gamma]
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    pub vary: Option<Vec<String>>,
    /// Values per varied parameter, ends of its range included [default: 7]
    #[arg(long, value_parser = count, allow_hyphen_values = true)]
    pub values: Option<usize>,
    /// The range of a varied parameter, NAME=FROM:TO or NAME=FROM:TO:log
    /// (repeatable) [default: the paper's: 0 ≤ δ₀ ≤ 0.3, 0.1 ≤ ε ≤ 0.4,
    /// 1.05 ≤ φ/φ_min ≤ 1.2, 1.1 ≤ k/k_min ≤ 5.6, 0.01 ≤ Γ ≤ 0.1 (log)]
    #[arg(
        long = "range",
        value_name = "NAME=FROM:TO[:log]",
        allow_hyphen_values = true,
        value_parser = range
    )]
    pub ranges: Vec<RangeRequest>,
    /// The state components offset from the equilibrium, comma-separated
    /// (each on a grid of --ic-points values) [default: x,theta,vx,vtheta]
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    pub ic: Option<Vec<String>>,
    /// Initial-condition values per component of --ic, from −A to A
    /// [default: 7]
    #[arg(long, value_parser = count, allow_hyphen_values = true)]
    pub ic_points: Option<usize>,
    /// The initial offsets' amplitude A [default: 0.15]
    #[arg(long, allow_hyphen_values = true, value_name = "A")]
    pub ic_max: Option<f64>,
    /// The horizon of every trajectory (non-dimensional time) [default:
    /// 1000]
    #[arg(long, allow_hyphen_values = true, value_name = "T")]
    pub t_end: Option<f64>,
    #[command(flatten)]
    pub integrator: IntegratorArgs,
}

impl EnsemblePlanArgs {
    /// The first flag of the plan given, if any (a file brings its own).
    pub fn named(&self) -> Option<String> {
        let given = |b: bool, f: &str| b.then(|| f.to_string());
        self.sail
            .named()
            .or_else(|| given(self.vary.is_some(), "--vary"))
            .or_else(|| given(self.values.is_some(), "--values"))
            .or_else(|| given(!self.ranges.is_empty(), "--range"))
            .or_else(|| given(self.ic.is_some(), "--ic"))
            .or_else(|| given(self.ic_points.is_some(), "--ic-points"))
            .or_else(|| given(self.ic_max.is_some(), "--ic-max"))
            .or_else(|| given(self.t_end.is_some(), "--t-end"))
            .or_else(|| self.integrator.named())
    }

    pub fn request(&self) -> Result<EnsembleRequest, AppError> {
        EnsembleRequest::new(
            self.sail.request()?,
            &EnsembleOptions {
                vary: self.vary.clone(),
                values: self.values,
                ranges: self.ranges.clone(),
                ic: self.ic.clone(),
                ic_points: self.ic_points,
                ic_max: self.ic_max,
                t_end: self.t_end,
                integrator: self.integrator.request(),
            },
        )
    }
}

#[derive(Debug, Args)]
pub struct EnsembleArgs {
    #[command(flatten)]
    pub plan: EnsemblePlanArgs,
    /// Append every finished trajectory to FILE as one JSON line (flushed
    /// at once), so that an interrupted run can be resumed
    #[arg(long, value_name = "FILE")]
    pub trajectories: Option<std::path::PathBuf>,
    /// Continue the run recorded in --trajectories FILE: only the missing
    /// trajectories are computed (the settings must be the same)
    #[arg(long)]
    pub resume: bool,
    /// Run only shard I of N (the trajectories j with j mod N = I − 1) and
    /// write a shard file for `sailstab merge` instead of the result
    #[arg(long, value_name = "I/N", value_parser = shard)]
    pub shard: Option<(usize, usize)>,
    #[command(flatten)]
    pub out: OutputArgs,
}

impl EnsembleArgs {
    pub fn run_options(&self) -> Result<RunOptions, AppError> {
        RunOptions::new(self.trajectories.clone(), self.resume, self.shard)
    }
}

#[derive(Debug, Subcommand)]
pub enum PlotCommand {
    /// Fig. 3: real parts (symmetric log axis) and imaginary parts of the
    /// tracked eigenvalues against a parameter, one column per k/k_min,
    /// events (EP, C: coalescence, S: stability change) marked [default:
    /// Γ from 1e-4 to 1, log, 1000 points; k/k_min = 1.1, 4.6869, 33.717]
    Eig(PlotEigArgs),
    /// A stability map: the spectral abscissa as a heat map (blue stable,
    /// red unstable) with the printed φ_min and k_min boundaries
    Map(PlotMapArgs),
    /// Fig. 4: every element of q and q̇ against t
    Time(PlotSimArgs),
    /// Fig. 5: r_H and W_Γ against t
    Heat(PlotSimArgs),
    /// Figs. 6–7: box-and-whisker panels of an ensemble, one row per
    /// quantity, one column per varied parameter
    Ensemble(PlotEnsembleArgs),
}

/// The image a plot writes.
#[derive(Debug, Clone, Args)]
pub struct FrameArgs {
    /// The image: FILE.svg or FILE.png, written completely or not at all
    #[arg(long, value_name = "FILE")]
    pub output: std::path::PathBuf,
    /// Width in pixels [default: by the figure]
    #[arg(long, value_parser = clap::value_parser!(u32).range(200..=20000))]
    pub width: Option<u32>,
    /// Height in pixels [default: by the figure]
    #[arg(long, value_parser = clap::value_parser!(u32).range(150..=20000))]
    pub height: Option<u32>,
}

#[derive(Debug, Args)]
pub struct PlotEigArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    /// The x axis (as for `table`) [default: gamma from 1e-4 to 1, log,
    /// 1000 points]
    #[command(flatten)]
    pub x: XAxis,
    /// One column per k/k_min, comma-separated [default: 1.1,4.6869,33.717,
    /// Fig. 3's, unless --k or --k-ratio is given]
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "LIST",
        allow_hyphen_values = true
    )]
    pub k_ratios: Option<Vec<f64>>,
    /// Draw these `table` outputs instead (CSV or JSON), one column each
    #[arg(long, value_name = "FILE")]
    pub input: Vec<std::path::PathBuf>,
    /// In SI units: rates in 1/s, frequencies in rad/s, a swept k or Γ in
    /// its unit, from Appendix C's nominal sail
    #[arg(long, conflicts_with = "input")]
    pub dimensional: bool,
    #[command(flatten)]
    pub frame: FrameArgs,
}

#[derive(Debug, Args)]
pub struct PlotMapArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    /// The x axis (as for `map`; 201 points by default)
    #[command(flatten)]
    pub x: XAxis,
    /// The y axis (as for `map`; 201 points by default)
    #[command(flatten)]
    pub y: YAxis,
    /// Draw this `map` output instead (CSV or JSON)
    #[arg(long, value_name = "FILE")]
    pub input: Option<std::path::PathBuf>,
    /// Mark the optimum of this `optimize --json` output (repeatable); the
    /// map's axes must be among its parameters
    #[arg(long, value_name = "FILE")]
    pub mark: Vec<std::path::PathBuf>,
    /// Mark the point X,Y in the map's axes, labelled LABEL in the legend
    /// [default: its coordinates] (repeatable)
    #[arg(long, value_name = "X,Y[,LABEL]", value_parser = point, allow_hyphen_values = true)]
    pub mark_at: Vec<(f64, f64, Option<String>)>,
    /// In SI units: the abscissa in 1/s, a k or Γ axis in its unit, from
    /// Appendix C's nominal sail
    #[arg(long, conflicts_with = "input")]
    pub dimensional: bool,
    #[command(flatten)]
    pub frame: FrameArgs,
}

#[derive(Debug, Args)]
pub struct PlotSimArgs {
    #[command(flatten)]
    pub run: SimRunArgs,
    /// Draw this `simulate --output` time series instead (CSV or JSON)
    #[arg(long, value_name = "FILE")]
    pub input: Option<std::path::PathBuf>,
    /// In SI units: t in s, velocities per s, from Appendix C's nominal
    /// sail (lengths in units of L = 1 m)
    #[arg(long, conflicts_with = "input")]
    pub dimensional: bool,
    #[command(flatten)]
    pub frame: FrameArgs,
}

#[derive(Debug, Args)]
pub struct PlotEnsembleArgs {
    #[command(flatten)]
    pub plan: EnsemblePlanArgs,
    /// The rows, comma-separated quantities of the ensemble's statistics
    /// (the paper's: r_H at the horizon, r_H_final, whose median matches
    /// Fig. 7's printed scale; r_H_max, its peak, is selectable; E8)
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "dt_x,dt_vx,dt_theta,dt_vtheta,dt_r_H,r_H_final,W_gamma",
        value_name = "LIST"
    )]
    pub rows: Vec<String>,
    /// Scale the rows as the paper does (times by the median dt_x at the
    /// base point, r_H and W_Γ by their medians there), or not
    #[arg(long, value_enum, default_value = "paper")]
    pub scale: ScaleArg,
    /// Draw this `ensemble --json` output instead
    #[arg(long, value_name = "FILE")]
    pub input: Option<std::path::PathBuf>,
    /// With --scale none: damping times in s, from Appendix C's nominal
    /// sail (MM: t_s ≈ 2.92 ms)
    #[arg(long)]
    pub dimensional: bool,
    #[command(flatten)]
    pub frame: FrameArgs,
}

/// `plot ensemble --scale`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ScaleArg {
    Paper,
    None,
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shard files of one ensemble, one per shard, in any order
    #[arg(required = true, value_name = "SHARD")]
    pub shards: Vec<std::path::PathBuf>,
    #[command(flatten)]
    pub out: OutputArgs,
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
    /// Print on stderr how long root finding took (parsing and printing
    /// excluded): for benchmarking root finding, e.g. against numpy.roots
    #[arg(long)]
    pub timing: bool,
    /// With --timing: run root finding this many times over the input and
    /// report the fastest run (the first touches cold memory)
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000), requires = "timing")]
    pub timing_runs: u32,
    /// The implementation: the fast SIMD kernels, or the plain scalar
    /// reference route (for cross-checks; the same guarantees)
    #[arg(long, value_enum, default_value = "auto")]
    pub kernel: KernelArg,
    #[command(flatten)]
    pub out: OutputArgs,
}

/// `--kernel` of `sailstab roots`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum KernelArg {
    Auto,
    Reference,
}

impl From<KernelArg> for sailstab_poly::roots::Kernel {
    fn from(k: KernelArg) -> Self {
        match k {
            KernelArg::Auto => sailstab_poly::roots::Kernel::Auto,
            KernelArg::Reference => sailstab_poly::roots::Kernel::Reference,
        }
    }
}

#[derive(Debug, Args)]
pub struct TableArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    #[command(flatten)]
    pub x: XAxis,
    /// In SI units instead: rates in 1/s, frequencies in rad/s, a swept k or Γ in
    /// its unit, from Appendix C's nominal sail (t_s ≈ 2.92 ms for MM)
    #[arg(long)]
    pub dimensional: bool,
    #[command(flatten)]
    pub out: OutputArgs,
}

impl TableArgs {
    pub fn request(&self) -> Result<TableRequest, AppError> {
        let x = self.x.request(AxisRequest::POINTS)?;
        TableRequest::new(self.sail.request()?, &x, self.dimensional)
    }
}

#[derive(Debug, Args)]
pub struct TraceArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    #[command(flatten)]
    pub x: XAxis,
    /// Report two complex pairs as coalescing where their distance, relative
    /// to their size, has a local minimum below this [default: 0.05]
    #[arg(long)]
    pub coalescence_distance: Option<f64>,
    /// In SI units instead: rates in 1/s, frequencies in rad/s, a swept k or Γ in
    /// its unit, from Appendix C's nominal sail (t_s ≈ 2.92 ms for MM)
    #[arg(long)]
    pub dimensional: bool,
    #[command(flatten)]
    pub out: OutputArgs,
}

impl TraceArgs {
    pub fn request(&self) -> Result<TraceRequest, AppError> {
        let x = self.x.request(AxisRequest::POINTS)?;
        TraceRequest::new(
            self.sail.request()?,
            &x,
            self.coalescence_distance,
            self.dimensional,
        )
    }
}

#[derive(Debug, Args)]
pub struct MapArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    #[command(flatten)]
    pub x: XAxis,
    #[command(flatten)]
    pub y: YAxis,
    /// The spectral abscissa alone: no root counts (their columns empty),
    /// which saves the coefficient bounds (about 10× on a design)
    #[arg(long)]
    pub no_counts: bool,
    #[command(flatten)]
    pub out: OutputArgs,
}

impl MapArgs {
    pub fn request(&self) -> Result<MapRequest, AppError> {
        let x = self.x.request(MapRequest::POINTS)?;
        let y = self.y.request(MapRequest::POINTS)?;
        let mut r = MapRequest::new(self.sail.request()?, &x, &y)?;
        r.counted = !self.no_counts;
        Ok(r)
    }
}

#[derive(Debug, Args)]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    /// A varied parameter and its range, e.g. --vary gamma=1e-3:1:log
    /// (repeatable; any parameter of the sail, ratios included)
    #[arg(long, value_name = "NAME=LO:HI[:log]", value_parser = range, allow_hyphen_values = true)]
    pub vary: Vec<RangeRequest>,
    /// Minimise the objective: the fastest decay [the default]
    #[arg(long, conflicts_with = "maximize")]
    pub minimize: bool,
    /// Maximise the objective: the slowest decay, the worst case over the box
    #[arg(long)]
    pub maximize: bool,
    /// What is optimised
    #[arg(long, value_enum, default_value = "spectral_abscissa")]
    pub objective: ObjectiveArg,
    /// Halton starts of the local searches, besides the scan's best point
    /// [default: 16 per varied parameter]
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = count)]
    pub starts: Option<usize>,
    /// Seed of the starts' rotation [default: 1]
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Tolerance on each varied parameter, relative [default: 1e-10]
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub tol: Option<f64>,
    #[command(flatten)]
    pub out: OutputArgs,
}

/// `--objective` of `sailstab optimize`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ObjectiveArg {
    /// max Re λ: the slowest mode's decay rate, negated
    #[value(name = "spectral_abscissa")]
    SpectralAbscissa,
}

impl OptimizeArgs {
    pub fn request(&self) -> Result<OptimizeRequest, AppError> {
        let options = OptimizeOptions {
            sense: if self.maximize {
                Sense::Maximize
            } else {
                Sense::Minimize
            },
            objective: match self.objective {
                ObjectiveArg::SpectralAbscissa => Objective::SpectralAbscissa,
            },
            starts: self.starts,
            seed: self.seed,
            tol: self.tol,
        };
        OptimizeRequest::new(self.sail.request()?, &self.vary, &options)
    }
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Random parameter points per item [default: 12]
    #[arg(long, allow_hyphen_values = true, value_parser = count)]
    pub samples: Option<usize>,
    /// Seed of the sampling [default: 20261213]
    #[arg(long)]
    pub seed: Option<u64>,
    /// Same as --format markdown: the table that docs/errata.md embeds
    #[arg(long, conflicts_with_all = ["json", "format"])]
    pub markdown: bool,
    /// Exit with status 1 if any item disagrees
    #[arg(long)]
    pub strict: bool,
    #[command(flatten)]
    pub out: OutputArgs,
}

impl CheckArgs {
    pub fn request(&self) -> Result<CheckRequest, AppError> {
        CheckRequest::new(self.samples, self.seed)
    }
}

#[derive(Debug, Subcommand)]
pub enum LocateCommand {
    /// All real double roots in Γ > 0 at the given sail parameters
    /// (--gamma is ignored: Γ is what is solved for).
    Ep(EpArgs),
    /// The curve Γ_EP(x): the exceptional points in Γ as another parameter
    /// runs from A to B (by default x = k_ratio, the paper's √(k/k_min)/40 law).
    EpCurve(EpCurveArgs),
    /// A coalescence point: a complex double root of the characteristic
    /// polynomial, by Newton on P = P′ = 0 in (k, Γ, Re λ, Im λ) with exact
    /// (AD) parameter derivatives (--k/--k-ratio and --gamma are ignored: they
    /// are solved for).
    Coalescence(CoalescenceArgs),
}

#[derive(Debug, Args)]
pub struct EpArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    #[command(flatten)]
    pub out: OutputArgs,
}

impl EpArgs {
    pub fn request(&self) -> Result<EpRequest, AppError> {
        Ok(EpRequest {
            sail: self.sail.request()?,
        })
    }
}

#[derive(Debug, Args)]
pub struct EpCurveArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    /// The axis (default: --x k_ratio, 21 points)
    #[command(flatten)]
    pub x: XAxis,
    /// Same as --x-from with --x k_ratio
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "A",
        conflicts_with = "x_from"
    )]
    pub k_ratio_from: Option<f64>,
    /// Same as --x-to with --x k_ratio
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "B",
        conflicts_with = "x_to"
    )]
    pub k_ratio_to: Option<f64>,
    #[command(flatten)]
    pub out: OutputArgs,
}

impl EpCurveArgs {
    pub fn request(&self) -> Result<EpCurveRequest, AppError> {
        let name = self.x.name.as_deref().unwrap_or(EpCurveRequest::X);
        let x = axis(
            "x",
            Some(name),
            self.x.from.or(self.k_ratio_from),
            self.x.to.or(self.k_ratio_to),
            self.x.points,
            self.x.log,
            EpCurveRequest::POINTS,
        )?;
        EpCurveRequest::new(self.sail.request()?, &x)
    }
}

#[derive(Debug, Args)]
pub struct CoalescenceArgs {
    #[command(flatten)]
    pub sail: SailArgs,
    /// Start Newton at this k/k_min (models with a k_min: MM)
    #[arg(long, allow_hyphen_values = true)]
    pub near_k_ratio: Option<f64>,
    /// Start Newton at this spring constant k (any model with k)
    #[arg(long, allow_hyphen_values = true)]
    pub near_k: Option<f64>,
    /// Start Newton at this Γ [default: where two complex roots come closest
    /// on a log grid Γ ∈ [1e-4, 10] at the starting k]
    #[arg(long, allow_hyphen_values = true)]
    pub near_gamma: Option<f64>,
    #[command(flatten)]
    pub out: OutputArgs,
}

impl CoalescenceArgs {
    pub fn request(&self) -> Result<CoalescenceRequest, AppError> {
        CoalescenceRequest::new(
            self.sail.request()?,
            self.near_k,
            self.near_k_ratio,
            self.near_gamma,
        )
    }
}
