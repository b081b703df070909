//! The command line (clap derive): subcommands and flags of docs/cli.md.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use hb_cli::assignment::{parse_assignment, Assignment};
use hb_cli::harmonic_count::HarmonicCount;

/// `hb`: periodic steady states of nonlinear ODEs by harmonic balance.
#[derive(Debug, Parser)]
#[command(
    name = "hb",
    version,
    about = "Periodic steady states of nonlinear ODEs by harmonic balance",
    long_about = "Periodic steady states of nonlinear ODEs by harmonic balance.\n\n\
        A TOML spec names a system (a builtin, see `hb systems`, or states with equations), its \
        parameters, the harmonics kept and what to compute.",
    after_help = "Examples:\n  hb systems\n  hb solve examples/sleigh.toml --harmonics 2\n  \
        hb solve examples/duffing.toml --set F=1.2 --json\n  \
        hb solve examples/duffing-user.toml          (a user-defined system: states + equations)\n  \
        hb solve examples/van-der-pol-user.toml      (a user-defined autonomous system)\n  \
        hb continue examples/duffing-frc.toml\n  \
        hb solve --help                              (each command's help has examples)\n\n\
        A minimal user-defined spec:\n  \
        [system]\n  states = [\"x\", \"v\"]\n  \
        equations = { x = \"v\", v = \"-2*zeta*v - x - gamma*x^3 + F*cos(Omega*t)\" }\n  \
        [parameters]\n  zeta = 0.05\n  gamma = 0.1\n  F = 0.5\n  Omega = 1.0\n  \
        [frequency]\n  parameter = \"Omega\"\n  [harmonics]\n  max = 7\n\n\
        Every key of a spec: docs/spec.md. Sessions of every command: docs/cli.md.\n\n\
        Exit codes: 0 success, 1 numerical failure (what was computed is still printed), \
        2 bad input (spec or flags: the message names the file, line and column)."
)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Flags every spec command takes (`hb systems` takes only `--json` and `--out`, see
/// [`SystemsArgs`], so that its help lists no flag it would refuse).
#[derive(Clone, Debug, Args)]
pub struct GlobalArgs {
    /// Override a parameter (repeatable), e.g. `--set A=2.5`.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_assignment)]
    pub set: Vec<Assignment>,
    /// Override `[harmonics] max`: the highest harmonic index kept, or `auto` (raised until
    /// the orbit is resolved to `[harmonics] tolerance`).
    #[arg(long, value_name = "H")]
    pub harmonics: Option<HarmonicCount>,
    /// Print the result as one JSON object on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write the result to FILE (`.json`, or `.csv`: see the command's help).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Plot the result to FILE (`.svg` or `.png`).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Run even when the estimated memory of the problem exceeds the limit (the estimate and
    /// the limit are in the refusal's message).
    #[arg(long)]
    pub force: bool,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// One periodic solution of the spec's system.
    #[command(after_help = "Examples:\n  hb solve examples/sleigh.toml\n  \
        hb solve examples/sleigh.toml --harmonics 2 --json\n  \
        hb solve examples/duffing.toml --set F=1.0 --out duffing.csv\n  \
        hb solve examples/van-der-pol.toml --set mu=10 --harmonics 151\n  \
        hb solve examples/duffing-user.toml --set gamma=0.3 --json\n\n\
        The result includes the stability of the solution by Hill's method: stable or not, \
        and the Floquet multipliers with their moduli (JSON `stability`: `stable`, \
        `floquet_multipliers` as [re, im] pairs, `unstable_count` and, for an autonomous \
        system, `trivial_index`, the multiplier 1 of the phase shift; `null` when it cannot \
        be computed). An autonomous system (e.g. van_der_pol) solves for its frequency too, \
        from `[frequency] guess` with `[solve] guess` when both are given, otherwise from a \
        short time integration.\n\n\
        --out FILE.json writes the JSON object of --json. --out FILE.csv writes a tidy table \
        with the header `name,k,kind,value`: per state one row `kind = mean` (k = 0), rows \
        `cos`, `sin` and `amplitude` for every kept harmonic k, and rows `min` and `max` \
        (k empty); per output one row `kind = output` (k empty) named after the output.\n\n\
        Exit codes: 0 converged, 1 Newton did not converge (the last iterate is still printed \
        and written, with \"converged\": false), 2 bad input, including equations and \
        parameters that make the right-hand side NaN or infinite at the starting orbit \
        (e.g. log of a negative parameter, a division by a zero parameter).")]
    Solve(SpecArgs),
    /// A branch in the `[continuation]` parameter, with detected bifurcations.
    #[command(after_help = "Examples:\n  hb continue examples/duffing-frc.toml\n  \
        hb continue examples/duffing-frc.toml --json --out frc.csv\n  \
        hb continue examples/van-der-pol.toml --set mu=0.5 --harmonics 31\n  \
        hb continue examples/duffing-frc.toml --out frc.csv --resume   (after Ctrl-C)\n\n\
        Pseudo-arclength continuation from `[continuation] from` to `to` (options `step`, \
        `min_step`, `max_step`, `max_points`), with the stability of every point and the \
        events located between points: fold, period_doubling, neimark_sacker, branch_point. \
        The table has one line per point (parameter, frequency, stable, the amplitude \
        |x|_k of each state's first kept harmonic k), then the events and why the branch \
        ended. On a terminal, stderr shows a progress bar (the fraction of the interval \
        covered, the time left); piped output has none.\n\n\
        --out FILE.csv writes one row per point as it is computed (header `point,parameter,\
        frequency,stable`, then per state NAME_mean, NAME_min, NAME_max, NAME_amplitude, then \
        the outputs), so an interrupted run keeps its points. --out FILE.json writes the JSON \
        object of --json (`parameter`, `points`, `events`, `end`).\n\n\
        Interrupted runs: with --out FILE, every point is also recorded in full in \
        FILE.journal, flushed as it is computed. Ctrl-C (or SIGTERM, SIGHUP) stops after the \
        current point, prints and writes the points so far (JSON `end.reason` = \
        \"interrupted\") and exits 128 + the signal; a second signal ends at once. `hb continue SPEC --out FILE --resume` (same spec, same \
        --set/--harmonics) goes on from the journal's last point and completes the branch \
        with exactly the points of an uninterrupted run; a torn last record (a run killed \
        while writing it) is dropped.\n\n\
        Exit codes: 0 the branch reached `to`, 1 it stopped early (the step fell below \
        `min_step`, the `max_points` budget ran out, a numerical failure; the points computed \
        are still printed and written) or the first point did not converge, 2 bad input, \
        128 + the signal when interrupted (130 Ctrl-C, 143 SIGTERM, 129 SIGHUP).")]
    Continue(ContinueArgs),
    /// Time integration from `[simulate]`, with the measures of the last period.
    #[command(after_help = "Examples:\n  hb simulate examples/sleigh.toml\n  \
        hb simulate examples/sleigh.toml --periods 100 --json\n  \
        hb simulate examples/sleigh.toml --until-steady 1e-12 --out samples.csv --plot sim.png\n  \
        hb simulate examples/van-der-pol.toml        (autonomous: `[simulate] span`, default 400)\n\n\
        Integrates from `[simulate] initial` (unnamed states, and the default, start at rest) \
        by an adaptive 8th-order Dormand-Prince method (DOP853, tolerances 1e-12), for `periods` \
        forcing periods (--periods N, default 400) or, for an autonomous system, the time \
        `[simulate] span`, whose last period is found from upward crossings. Reports the final \
        state, the measures of the last period of every state and auxiliary quantity (mean, \
        min, max, half peak-to-peak amplitude, Fourier coefficients k = 1..8), the system's \
        simulation outputs (the sleigh: v_net by eq. 10 and the settled heading theta_c) and \
        the period-to-period change max_i |x_i(kT) - x_i((k-1)T)| of the last period.\n\n\
        --until-steady TOL stops once that change falls below TOL (checked every 10 periods); \
        the periods are then the cap (default 20000 with this flag); \"steady\" says whether it \
        was met (exit 1 when not).\n\n\
        --out FILE.csv writes every sample: header `t`, then every state and auxiliary \
        quantity. --out FILE.json writes the JSON object of --json. --plot FILE draws every \
        state and auxiliary quantity against time; when the auxiliary quantities include x \
        and y (the sleigh) the path (x, y) replaces their time histories.")]
    Simulate(SimulateArgs),
    /// Harmonic balance against simulation: the paper's error e (eq. 14) and output errors.
    #[command(
        after_help = "Examples:\n  hb validate examples/sleigh.toml --harmonics 2\n  \
        hb validate examples/sleigh.toml --harmonics 12 --json\n  \
        hb validate examples/duffing-user.toml --harmonics 15 --plot validate.svg\n\n\
        Solves by harmonic balance as `hb solve` does and simulates as `hb simulate` does (the \
        same flags), then reports the paper's error e of eq. (14) generalised to every state, \
        e = sqrt(sum_i (mean_i - mean_i*)^2 + (A_i - A_i*)^2) with A half the peak-to-peak \
        amplitude and * the simulated last period; the error of every output the simulation \
        also measures (e_v of eq. 19 for the sleigh's v_net); and the largest pointwise \
        difference over one period between the HB orbit and the simulation (after the best \
        time shift for an autonomous system).\n\n\
        JSON: `hb` (the solve object), `simulation` (the simulate object), `error`, `states`, \
        `outputs_error`, `max_pointwise`, `shift`. --out FILE.csv writes the comparison \
        (header `name,quantity,hb,simulation,difference`). --plot FILE draws the simulated \
        transient (dashed) converging onto the HB orbit (solid) in the plane of the first two \
        states, as the paper's Fig. 3.\n\n\
        Exit codes: 0 done, 1 Newton did not converge or the simulation failed (what was \
        computed is printed), 2 bad input."
    )]
    Validate(SimulateArgs),
    /// The inverse problem of `[target]`: free parameters, demand output values.
    #[command(after_help = "Examples:\n  \
        hb target examples/sleigh.toml --harmonics 2 --free A --output v_net --value 0.2\n  \
        hb target examples/sleigh-target.toml --json\n  \
        hb target examples/sleigh.toml --harmonics 6 --free A --free Omega \\\n      \
        --output v_net --output \"amplitude(w)\" --value 0.33 --value 0.6\n\n\
        `free`, `output` and `value` come from `[target]` or the flags (a flag wins; repeat \
        them for several goals: the i-th --free, --output and --value go together). \
        `[target] guess` is the starting value of the free parameter(s); without it the \
        spec's value is the start. Outputs: the system's own (see `hb systems`) and mean(x), \
        amplitude(x), harmonic(x, k), rms(x), max(x), min(x) of any state x.\n\n\
        Newton runs on the HB equations with the goals appended (the bordered Jacobian). \
        The result is the solve table (or JSON object) plus the target: JSON `target` = \
        { free, value, output, goal, reached } (arrays for several goals).\n\n\
        When one goal cannot be reached, the free parameter is followed by continuation \
        across `[target] range = [a, b]` (default: guess +- 10 (1 + |guess|)) and the \
        closest reachable value is reported (JSON `closest`).\n\n\
        Exit codes: 0 the goals are met, 1 Newton did not converge (the closest reachable \
        value is reported), 2 bad input.")]
    Target(TargetArgs),
    /// A control map: outputs over a grid of one or two parameters (`[sweep]`).
    #[command(
        after_help = "Examples:\n  hb sweep examples/sleigh-map.toml --out map.csv --plot map.png\n  \
        hb sweep examples/sleigh-map.toml --shard 0/2 --out part0.csv\n  \
        hb sweep examples/sleigh-map.toml --out map.csv --resume       (after Ctrl-C)\n\n\
        `[sweep] rows = { parameter, from, to, count }`, optional `columns = { ... }`, \
        `outputs = [...]`. Rows run in parallel; along a row each point starts from its \
        converged neighbour.\n\n\
        CSV (stdout, or --out FILE.csv, written row by row as rows finish): header \
        `row,col,<row parameter>,<column parameter>,converged,<outputs...>`, one line per \
        point, sorted on stdout; a point that did not converge has empty outputs. \
        The CSV starts with the map's line `# hb map fingerprint=... rows=... columns=...` (the \
        fingerprint of the spec text and --set/--harmonics; --resume and `hb merge` check it). \
        --shard i/n computes only the rows r with r % n == i (the first line adds \
        `shard=i/n`): `hb merge` makes the whole map of the shards' files. --json prints { rows, columns, \
        outputs, shard, points }. --plot FILE.svg|.png draws the first output as a heat map \
        (a line for a one-parameter sweep).\n\n\
        Interrupted runs: Ctrl-C (or SIGTERM, SIGHUP) stops starting points; the rows \
        finished are written in grid order and the run exits 128 + the signal. `hb sweep SPEC --out FILE.csv --resume` keeps the \
        complete rows of FILE.csv (a torn last line, and a row cut short by it, are computed \
        again) and computes the rest: the same file as an uninterrupted run.\n\n\
        Exit codes: 0 the map was computed (points that did not converge are left empty and \
        counted in a warning), 1 no point converged, 2 bad input, 128 + the signal when \
        interrupted (130 Ctrl-C, 143 SIGTERM, 129 SIGHUP)."
    )]
    Sweep(SweepArgs),
    /// Nonlinear modes of a structure: backbone, frequency and damping against amplitude.
    #[command(after_help = "Examples:\n  hb modes examples/two-dof-cubic.toml\n  \
        hb modes examples/two-dof-cubic.toml --json --out backbone.csv\n  \
        hb modes examples/two-dof-cubic.toml --plot backbone.png   (over the [continuation] FRC)\n\n\
        Follows the nonlinear mode of `[modes]` (a structure: `[system] dofs` with `[matrices]`) \
        from the linear mode `mode` (1 = lowest frequency) at amplitude `from` of dof `dof` \
        up to `to`, by pseudo-arclength continuation (options `step`, `min_step`, `max_step`, \
        `max_points` as in `[continuation]`). The excitation `[forcing]` is ignored. A \
        conservative structure gives its backbone (frequency against amplitude) with the \
        stability of each orbit; a damped one the extended periodic motion concept's frequency \
        and modal damping ratio D = xi / (2 omega) against amplitude (stability null). The \
        table has one line per point: amplitude, frequency, damping, energy, stable, and the \
        maximum of each dof.\n\n\
        --out FILE.json writes the JSON object of --json (`mode`, `dof`, `points` with \
        `amplitude`, `frequency`, `damping`, `energy`, `stable`, `states`, and `end`); --out \
        FILE.csv one row per point (header `point,amplitude,frequency,damping,energy,stable`, \
        then per dof NAME_mean, NAME_min, NAME_max, NAME_amplitude). --plot FILE draws the \
        backbone (frequency against the dof's maximum); when the spec has a `[continuation]` \
        in the frequency parameter, over the frequency response of the same structure.\n\n\
        Exit codes: 0 the mode reached `to`, 1 it stopped early (the points computed are still \
        printed and written) or its first point did not converge, 2 bad input (no [modes], a \
        spec that is not a structure, an unknown dof, a mode beyond the dofs, from >= to), \
        130 Ctrl-C.")]
    Modes(SpecArgs),
    /// The shards of one `hb sweep --shard i/n` map into the whole map's file.
    #[command(after_help = "Examples:\n  \
        hb sweep examples/sleigh-map.toml --shard 0/2 --out part0.csv\n  \
        hb sweep examples/sleigh-map.toml --shard 1/2 --out part1.csv\n  \
        hb merge part0.csv part1.csv --out map.csv\n\n\
        Writes the file the unsharded `hb sweep SPEC --out map.csv` writes, byte for byte. \
        The shards must be of one map (the same first line `# hb map fingerprint=... rows=... \
        columns=...`: the fingerprint of the spec text and the --set/--harmonics flags), every \
        shard 0..n once and complete; otherwise nothing is written and the message names the \
        file and line.\n\n\
        Exit codes: 0 merged, 2 the shards do not make one complete map (or cannot be read or \
        written).")]
    Merge(MergeArgs),
    /// The builtin systems: states, parameters with defaults, outputs, frequency.
    #[command(after_help = "Examples:\n  hb systems\n  hb systems --json\n\n\
        Any other system is written in a spec as `states` with `equations` (see `hb --help` \
        and docs/spec.md).")]
    Systems(SystemsArgs),
    /// Shell completions for hb: bash, zsh or fish (also elvish, powershell).
    #[command(
        after_help = "Examples:\n  hb completions bash > ~/.local/share/bash-completion/completions/hb\n  \
        hb completions zsh > ~/.zfunc/_hb        (with `fpath+=~/.zfunc` before compinit)\n  \
        hb completions fish > ~/.config/fish/completions/hb.fish\n\n\
        Prints the completion script on stdout: subcommands, flags and spec files."
    )]
    Completions(CompletionsArgs),
    /// A JSON Schema of the spec file, for editors that check and complete TOML.
    #[command(after_help = "Examples:\n  hb schema > hb-spec.schema.json\n\n\
        Prints on stdout the JSON Schema (draft 2020-12) of every section and key of a spec, \
        generated from the types the loader reads specs into. Editors with TOML schema support \
        (taplo, Even Better TOML) use it with a first line `#:schema ./hb-spec.schema.json` in \
        the spec, or an association in their settings; see docs/cli.md. The schema checks keys \
        and types; names, ranges and equations are checked by `hb` itself.")]
    Schema,
}

/// `hb completions SHELL`.
#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell.
    #[arg(value_name = "SHELL")]
    pub shell: clap_complete::Shell,
}

/// `hb systems` arguments.
#[derive(Debug, Args)]
pub struct SystemsArgs {
    /// Print the list as one JSON object on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write the list to FILE (`.json`).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// A spec file argument.
#[derive(Debug, Args)]
pub struct SpecArgs {
    /// The flags every spec command takes.
    #[command(flatten)]
    pub global: GlobalArgs,
    /// The TOML spec file.
    #[arg(value_name = "SPEC")]
    pub spec: PathBuf,
}

/// `hb continue SPEC [--resume]`.
#[derive(Debug, Args)]
pub struct ContinueArgs {
    /// The flags every spec command takes.
    #[command(flatten)]
    pub global: GlobalArgs,
    /// The TOML spec.
    #[arg(value_name = "SPEC")]
    pub spec: PathBuf,
    /// Continue an interrupted branch from the journal next to `--out FILE` (`FILE.journal`).
    #[arg(long)]
    pub resume: bool,
    /// Follow the branch that starts at event K (1-based, as printed) of the spec's branch:
    /// the doubled-period branch at a period_doubling (its `frequency` is half the
    /// forcing's), the other branch at a branch_point. Repeatable: `--switch 1 --switch 1`
    /// switches again at event 1 of the switched branch (a period-doubling cascade).
    #[arg(long, value_name = "K")]
    pub switch: Vec<usize>,
    /// Two-parameter continuation of event K (a fold, period_doubling or neimark_sacker) of the
    /// branch in `[continuation] second` over `second_from .. second_to`: the curve of such
    /// points, and on a fold curve its cusps, where two folds meet.
    #[arg(long, value_name = "K", conflicts_with = "resume")]
    pub track: Option<usize>,
}

/// `hb simulate` arguments.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The flags every spec command takes.
    #[command(flatten)]
    pub global: GlobalArgs,
    /// The TOML spec file.
    #[arg(value_name = "SPEC")]
    pub spec: PathBuf,
    /// Override `[simulate] periods`: the number of forcing periods integrated (the cap with
    /// --until-steady).
    #[arg(long, value_name = "N")]
    pub periods: Option<usize>,
    /// Stop once the period-to-period change of the state falls below TOL.
    #[arg(long, value_name = "TOL")]
    pub until_steady: Option<f64>,
}

/// `hb target` arguments.
#[derive(Debug, Args)]
pub struct TargetArgs {
    /// The flags every spec command takes.
    #[command(flatten)]
    pub global: GlobalArgs,
    /// The TOML spec file.
    #[arg(value_name = "SPEC")]
    pub spec: PathBuf,
    /// Override `[target] free`: the parameter set free (repeatable).
    #[arg(long, value_name = "P")]
    pub free: Vec<String>,
    /// Override `[target] output`: the output to match (repeatable).
    #[arg(long, value_name = "NAME")]
    pub output: Vec<String>,
    /// Override `[target] value`: the demanded output value (repeatable).
    #[arg(long, value_name = "V", allow_negative_numbers = true)]
    pub value: Vec<f64>,
}

impl Command {
    /// The flags of a command that takes them (every command but `systems`, `completions`
    /// and `schema`).
    pub fn global(&self) -> Option<&GlobalArgs> {
        match self {
            Command::Solve(a) => Some(&a.global),
            Command::Continue(a) => Some(&a.global),
            Command::Validate(a) | Command::Simulate(a) => Some(&a.global),
            Command::Target(a) => Some(&a.global),
            Command::Sweep(a) => Some(&a.global),
            Command::Modes(a) => Some(&a.global),
            Command::Merge(a) => Some(&a.global),
            Command::Systems(_) | Command::Completions(_) | Command::Schema => None,
        }
    }

    /// The files the command reads: an output must not be one of them.
    pub fn inputs(&self) -> Vec<&std::path::Path> {
        match self {
            Command::Solve(a) => vec![a.spec.as_path()],
            Command::Continue(a) => vec![a.spec.as_path()],
            Command::Validate(a) | Command::Simulate(a) => vec![a.spec.as_path()],
            Command::Target(a) => vec![a.spec.as_path()],
            Command::Sweep(a) => vec![a.spec.as_path()],
            Command::Modes(a) => vec![a.spec.as_path()],
            Command::Merge(a) => a.parts.iter().map(PathBuf::as_path).collect(),
            Command::Systems(a) => a.out.iter().map(PathBuf::as_path).take(0).collect(),
            Command::Completions(_) | Command::Schema => Vec::new(),
        }
    }
}

/// `hb merge` arguments.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The flags every spec command takes (`hb merge` reads `--out` and `--json`).
    #[command(flatten)]
    pub global: GlobalArgs,
    /// The shards' CSV files (`hb sweep --shard i/n --out PART.csv`), in any order.
    #[arg(value_name = "PART.csv", required = true)]
    pub parts: Vec<PathBuf>,
}

/// `hb sweep` arguments.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The flags every spec command takes.
    #[command(flatten)]
    pub global: GlobalArgs,
    /// The TOML spec file.
    #[arg(value_name = "SPEC")]
    pub spec: PathBuf,
    /// Compute only the rows r with r % n == i (`i/n`, 0 <= i < n).
    #[arg(long, value_name = "i/n", value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Compute only the rows missing from `--out FILE.csv` (an interrupted sweep) and complete it.
    #[arg(long)]
    pub resume: bool,
}

/// Parses `i/n` with `0 <= i < n`.
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("expected i/n (e.g. 0/2), got `{s}`"))?;
    let parse = |v: &str| v.trim().parse::<usize>();
    match (parse(i), parse(n)) {
        (Ok(i), Ok(n)) if i < n => Ok((i, n)),
        (Ok(i), Ok(n)) => Err(format!("shard {i}/{n}: expected i/n with 0 <= i < n")),
        _ => Err(format!(
            "expected i/n with whole numbers 0 <= i < n, got `{s}`"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_command_line_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn shards_parse() {
        assert_eq!(parse_shard("0/2"), Ok((0, 2)));
        assert_eq!(parse_shard("1/2"), Ok((1, 2)));
        assert!(parse_shard("2/2").is_err());
        assert!(parse_shard("0/0").is_err());
        assert!(parse_shard("-1/2").is_err());
        assert!(parse_shard("1").is_err());
    }
}
