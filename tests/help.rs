//! The defaults `--help` states are the ones the requests apply: the flags
//! are optional and the application layer's constructors fill them in, so
//! the help text is checked against those constants here.

use clap::CommandFactory;
use sailstab_app::axis::AxisRequest;
use sailstab_app::check::CheckRequest;
use sailstab_app::ensemble::EnsembleRequest;
use sailstab_app::simulate::SimulateRequest;
use sailstab_app::trace::TraceRequest;
use sailstab_cli::args::Cli;
use sailstab_sim::dop853::Dop853Params;

/// The help of flag `--long` of the subcommand at `path`.
fn help(path: &[&str], long: &str) -> String {
    let mut cmd = Cli::command();
    for p in path {
        cmd = cmd
            .find_subcommand(p)
            .unwrap_or_else(|| panic!("no subcommand {p}"))
            .clone();
    }
    let arg = cmd
        .get_arguments()
        .find(|a| a.get_long() == Some(long))
        .unwrap_or_else(|| panic!("{path:?}: no --{long}"));
    let text = arg
        .get_long_help()
        .or(arg.get_help())
        .map(|h| h.to_string())
        .unwrap_or_default();
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn states(path: &[&str], long: &str, default: impl std::fmt::Display) {
    let h = help(path, long);
    let want = format!("[default: {default}");
    assert!(h.contains(&want), "{path:?} --{long}: '{h}' lacks '{want}'");
}

#[test]
fn help_states_the_requests_defaults() {
    let d = Dop853Params::default();
    for cmd in [&["simulate"][..], &["ensemble"], &["plot", "time"]] {
        states(cmd, "rtol", format_args!("{:e}", d.rtol));
        states(cmd, "atol", format_args!("{:e}", d.atol));
        states(cmd, "max-steps", d.max_steps);
        states(cmd, "t-end", SimulateRequest::T_END);
    }
    states(&["simulate"], "samples", SimulateRequest::SAMPLES);
    states(&["ensemble"], "values", EnsembleRequest::VALUES);
    states(&["ensemble"], "ic-points", EnsembleRequest::IC_POINTS);
    states(&["ensemble"], "ic-max", EnsembleRequest::IC_MAX);
    states(&["ensemble"], "t-end", EnsembleRequest::T_END);
    states(
        &["ensemble"],
        "vary",
        EnsembleRequest::default_vary().join(","),
    );
    states(&["ensemble"], "ic", EnsembleRequest::default_ic().join(","));
    states(&["table"], "x-points", AxisRequest::POINTS);
    let points = help(&["locate", "ep-curve"], "x-points");
    let ep = format!(
        "locate ep-curve {}",
        sailstab_app::ep::EpCurveRequest::POINTS
    );
    assert!(points.contains(&ep), "{points}");
    let map = format!("[default: {}", sailstab_app::map::MapRequest::POINTS);
    assert!(help(&["map"], "y-points").contains(&map));
    states(
        &["trace"],
        "coalescence-distance",
        TraceRequest::COALESCENCE_DISTANCE,
    );
    let c = CheckRequest::default();
    states(&["check"], "samples", c.samples);
    states(&["check"], "seed", c.seed);
    use sailstab_app::optimize::OptimizeRequest;
    states(
        &["optimize"],
        "starts",
        format_args!(
            "{} per varied parameter",
            OptimizeRequest::STARTS_PER_PARAMETER
        ),
    );
    states(&["optimize"], "seed", OptimizeRequest::SEED);
    states(
        &["optimize"],
        "tol",
        format_args!("{:e}", OptimizeRequest::TOL),
    );
}
