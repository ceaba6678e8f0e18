//! `siams`: the native command-line front end.
//!
//! ```text
//! siams ltl parse FORMULA                      describe a formula (JSON)
//! siams ltl progress FORMULA --trace TRACE     progress it along a finite trace (JSON)
//! siams ltl dfa FORMULA [--dot]                its progression automaton (JSON or Graphviz)
//! siams ltl sample --sampler NAME [--props …]  draw tasks from an LTL2Action sampler
//! siams env render --scenario S --out F.png    draw an environment (agent camera or top view)
//! siams env obs --scenario S [--spec P=…]      an observation and the next symbol's spec
//! siams train --scenario S --out runs/NAME …   PPO with the curriculum, into a run folder
//! siams eval --checkpoint FILE                 success per task of a checkpoint
//! siams sweep GRID.toml --out DIR [--jobs N]  train and evaluate a grid of runs
//! siams table --runs DIR                       the paper's Tables 1–2 over run folders
//! siams plot --runs DIR --out DIR              learning curves and Fig. 5 heatmaps
//! siams embed --checkpoint FILE --out DIR      Fig. 6: PCA of the policy's embeddings
//! siams bench ltl [--json] [--seconds S]       how fast the LTL engine samples and progresses
//! siams bench env [--json] [--seconds S]       environment steps per second
//! ```
//!
//! Results go to stdout; errors go to stderr as `error: …`. The exit status is 0 on success,
//! 2 for input that cannot be used (a formula that does not parse, a malformed trace, an
//! automaton over its limits, bad command-line arguments), 75 for a `train` or `sweep` that
//! stopped on SIGTERM or Ctrl-C where it resumes from, and 1 for any other failure.

mod bench;
mod device;
mod embed;
mod env;
mod export;
mod files;
mod ltl;
mod output;
mod plot;
mod signals;
mod specs;
mod sweep;
mod table;
mod trace;
mod train;
mod value_map;

use std::io::{self, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::builder::TypedValueParser as _;
use clap::{Args, Parser, Subcommand};
use siams_env::Scenario;
use siams_env::view::View;
use siams_ltl::automaton::AutomatonLimits;
use siams_ltl::sample::Sampler;

use crate::device::DeviceArg;
use crate::output::{BadInput, EXIT_BAD_INPUT, EXIT_FAILURE, EXIT_INTERRUPTED, Interrupted};

/// mimalloc reuses freed memory, so the CPU backend's large per-step tensors do not fault
/// their pages in again on every allocation (see Cargo.toml).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// siams: LTL instructions, progression and tasks for RL agents with adjustable mapping
/// specifications.
#[derive(Debug, Parser)]
#[command(name = "siams", version)]
struct Cli {
    /// What to do.
    #[command(subcommand)]
    command: Command,
}

/// The top-level subcommands.
#[derive(Debug, Subcommand)]
enum Command {
    /// Work with LTL formulas (Spot syntax, or LTL2Action's prefix form as JSON arrays).
    #[command(subcommand)]
    Ltl(LtlCommand),
    /// Look at the environments.
    #[command(subcommand)]
    Env(EnvCommand),
    /// Train a policy with PPO and the curriculum, into a run folder.
    Train(TrainArgs),
    /// Evaluate a checkpoint or policy file: success rate, mean return and length per task.
    Eval(EvalArgs),
    /// Write a checkpoint's policy alone (no optimizer state, no test history) as a policy
    /// file, with its evaluations on fresh and held-out specs: what the page ships.
    ExportPolicy(ExportPolicyArgs),
    /// The paper's Tables 1 and 2 over the run folders in a directory: mean ± std over seeds,
    /// starred against SIAMS, on training-distribution and held-out specs.
    Table(TableArgs),
    /// Train and evaluate a grid of runs (scenario × method × curriculum × … × seed).
    Sweep(SweepArgs),
    /// Draw the experiments' figures from run folders: learning curves and Fig. 5 heatmaps.
    Plot(PlotArgs),
    /// The paper's Fig. 6: a checkpoint's state and task embeddings over its rollouts, by PCA.
    Embed(EmbedArgs),
    /// What a policy makes of each place: the critic's value over the floor for a task and
    /// specs, the best of the world's headings at each cell (the page's value overlay).
    ///
    /// At each cell's centre the agent is put facing each heading (12 in the rooms, one for
    /// the arm's end effector, at its height after the reset) and the policy reads the
    /// observation it would have there. Writes the figure (.png or .svg) and, with --json, the
    /// whole map; prints one JSON line: `{"scenario", "formula", "columns", "rows", "headings",
    /// "lowest", "highest", "best", "out", "json"}`.
    ValueMap(ValueMapArgs),
    /// Measure how fast parts of siams run.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Runs `--device`'s test computation in this process (what `device` starts as a child).
    #[command(name = device::PROBE_SUBCOMMAND, hide = true)]
    ProbeDevice {
        /// The device to try.
        device: DeviceArg,
    },
}

/// The arguments of `siams train`. Each flag given overrides the --config file (or the
/// defaults); a flag not given leaves the file's value.
#[derive(Debug, Args)]
struct TrainArgs {
    /// The scenario [default: nav1].
    #[arg(long, value_parser = scenario_parser())]
    scenario: Option<Scenario>,
    /// The task-conditioning method: siams, naive, care or soft-module [default: siams].
    #[arg(long)]
    method: Option<siams_policy::Method>,
    /// The curriculum: symbol (the paper's), anti (most symbols first) or none [default:
    /// symbol].
    #[arg(long)]
    curriculum: Option<siams_train::CurriculumKind>,
    /// The observations: pixels (the 80×60 camera, the paper's) or state (the full state of
    /// the world as numbers, no spec or task) [default: pixels].
    #[arg(long)]
    obs: Option<siams_env::ObsMode>,
    /// Stop after this many environment steps [default: the scenario's budget in the paper:
    /// nav1 40 M, nav2 50 M, arm 30 M]; with --resume, the new budget of the resumed run.
    #[arg(long)]
    steps: Option<u64>,
    /// The run's seed [default: 0].
    #[arg(long)]
    seed: Option<u64>,
    /// The run folder (config.json, metrics.jsonl, checkpoint.bin).
    #[arg(long)]
    out: PathBuf,
    /// Continue the run in --out from its checkpoint (the checkpoint's config applies; --steps
    /// sets a new step budget).
    #[arg(long)]
    resume: bool,
    /// Write the checkpoint every this many updates (and at the end); a run whose config sets
    /// `fresh_episodes_every` writes it at those updates instead, where resuming is exact.
    #[arg(long, default_value_t = 10)]
    checkpoint_every: u64,
    /// Threads the run uses: the environments step on them and the CPU backend computes on
    /// them [default: 1].
    #[arg(long)]
    threads: Option<usize>,
    /// A JSON file of config fields (e.g. {"ppo": {"lr": 0.001}}); flags given win.
    #[arg(long)]
    config: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Where to train: cpu, or with the `gpu` feature wgpu, vulkan or lavapipe (a checkpoint
    /// trained on any of them resumes or acts on any other).
    #[arg(long, value_enum, default_value_t = DeviceArg::Cpu)]
    device: DeviceArg,
}

/// The arguments of `siams eval`.
#[derive(Debug, Args)]
struct EvalArgs {
    /// The checkpoint (a run folder's checkpoint.bin) or a policy file (`siams export-policy`).
    #[arg(long)]
    checkpoint: PathBuf,
    /// Tasks to evaluate, separated by `;` (default: every curriculum task of the scenario).
    #[arg(long, value_delimiter = ';', allow_hyphen_values = true)]
    tasks: Vec<String>,
    /// Episodes per task (specs drawn per episode).
    #[arg(long, default_value_t = 50)]
    episodes: usize,
    /// The seed of the episodes' starts (a stream of its own, never a training or test one).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The seed of the specs drawn for each episode (a stream of its own).
    #[arg(long, default_value_t = 1)]
    spec_seed: u64,
    /// The specs fixed by --spec and --specs.
    #[command(flatten)]
    specs: specs::SpecArgs,
    /// Draw specs only inside the run's held-out region (specs it never trained on), instead of
    /// from the training distribution.
    #[arg(long)]
    holdout: bool,
    /// Act greedily instead of sampling.
    #[arg(long)]
    greedy: bool,
    /// Also write the report to this file (`siams table` reads a run folder's eval.json).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Where the policy acts: cpu, or with the `gpu` feature wgpu, vulkan or lavapipe.
    #[arg(long, value_enum, default_value_t = DeviceArg::Cpu)]
    device: DeviceArg,
}

/// The arguments of `siams export-policy`.
#[derive(Debug, Args)]
struct ExportPolicyArgs {
    /// The checkpoint (a run folder's checkpoint.bin).
    #[arg(long)]
    checkpoint: PathBuf,
    /// The policy file to write (e.g. web/policies/nav1.bin).
    #[arg(long)]
    out: PathBuf,
    /// Episodes per task of each evaluation (fresh specs, then held-out specs).
    #[arg(long, default_value_t = 100)]
    episodes: usize,
    /// The seed of the evaluations' starts (a stream of its own, never a training or test one).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The seed of the specs drawn for each episode (a stream of its own).
    #[arg(long, default_value_t = 1)]
    spec_seed: u64,
}

/// The arguments of `siams sweep`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct SweepArgs {
    /// `siams sweep status DIR`: where each cell stands.
    #[command(subcommand)]
    action: Option<SweepAction>,
    /// The grid file (TOML: [base] config fields, [grid] field = [values], [eval] episodes,
    /// [slurm] a cluster task's resources).
    #[arg(required = true)]
    grid: Option<PathBuf>,
    /// The sweep's folder: one run folder per combination.
    #[arg(long, required = true)]
    out: Option<PathBuf>,
    /// Runs at a time (each single-threaded unless the grid's base sets `threads`).
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Print the runs and where each stands, without running anything (with --slurm: write
    /// the job script, submit nothing).
    #[arg(long)]
    dry_run: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Runs whose grid sets no fresh_episodes_every get their test period, so a run stopped
    /// and resumed is the run that never stopped (--slurm implies it).
    #[arg(long)]
    resumable: bool,
    /// Run only this cell (0-based, in the order --dry-run lists): what a Slurm array task
    /// runs.
    #[arg(long)]
    cell: Option<usize>,
    /// With --cell: refuse a grid whose text is not this one (`fnv1a64:…`, recorded at
    /// submission).
    #[arg(long, requires = "cell")]
    grid_hash: Option<String>,
    /// Submit the grid to Slurm as a job array (one task per unfinished cell) instead of
    /// running it here; resources from the grid's [slurm] table and the --slurm-* flags.
    #[arg(long, conflicts_with_all = ["cell", "jobs"])]
    slurm: bool,
    /// A Slurm task's resources (over the grid's [slurm] table).
    #[command(flatten)]
    slurm_settings: sweep::SlurmSettings,
    /// Where the runs train and are evaluated: cpu, or with the `gpu` feature wgpu, vulkan or
    /// lavapipe.
    #[arg(long, value_enum, default_value_t = DeviceArg::Cpu)]
    device: DeviceArg,
}

/// What `siams sweep` does besides running a grid.
#[derive(Debug, Subcommand)]
enum SweepAction {
    /// Where each cell of a sweep stands: done (its success), training (steps, level),
    /// waiting, failed (its log's last lines); with Slurm's view where a submission is
    /// recorded.
    Status {
        /// The sweep's folder (its --out).
        dir: PathBuf,
        /// One JSON object per cell instead of a table.
        #[arg(long)]
        json: bool,
    },
}

/// The arguments of `siams plot`.
#[derive(Debug, Args)]
struct PlotArgs {
    /// The directory holding run folders (at any depth).
    #[arg(long)]
    runs: PathBuf,
    /// Where the figures go (PNG).
    #[arg(long)]
    out: PathBuf,
    /// Also write each figure as SVG (large for nav2's heatmaps: about 3 MB each).
    #[arg(long)]
    svg: bool,
}

/// The arguments of `siams embed`.
#[derive(Debug, Args)]
struct EmbedArgs {
    /// The checkpoint (a run folder's checkpoint.bin) or a policy file.
    #[arg(long)]
    checkpoint: PathBuf,
    /// Episodes to roll out (every step with a next symbol is a point).
    #[arg(long, default_value_t = 1000)]
    episodes: usize,
    /// The seed of the rollouts' starts, specs and actions.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Where embed.csv, embed.json, fig6a and fig6b go.
    #[arg(long)]
    out: PathBuf,
}

/// The arguments of `siams value-map`.
#[derive(Debug, Args)]
struct ValueMapArgs {
    /// The checkpoint (a run folder's checkpoint.bin) or a policy file.
    #[arg(long)]
    checkpoint: PathBuf,
    /// The task formula.
    #[arg(long, allow_hyphen_values = true)]
    formula: String,
    /// The specs fixed by --spec and --specs (the others keep the world's defaults).
    #[command(flatten)]
    specs: specs::SpecArgs,
    /// The reset seed (the arm's end-effector height; the rooms have no other state).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Cells along each side of the grid (1 to 64).
    #[arg(long, default_value_t = 20)]
    cells: usize,
    /// The figure to write: a .png or .svg file.
    #[arg(long)]
    out: PathBuf,
    /// Also write the whole map (every cell's value, heading and action) as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
}

/// The arguments of `siams table`.
#[derive(Debug, Args)]
struct TableArgs {
    /// The directory holding run folders.
    #[arg(long)]
    runs: PathBuf,
    /// Print JSON (the row keys and every cell with its runs and p-value) instead of Markdown.
    #[arg(long, conflicts_with = "markdown")]
    json: bool,
    /// Print the Markdown table (the default).
    #[arg(long)]
    markdown: bool,
}

/// `siams env …`.
#[derive(Debug, Subcommand)]
enum EnvCommand {
    /// Reset an environment with a seed and draw it to a PNG file.
    ///
    /// Prints one JSON object: `{"env", "scenario", "view", "seed", "width", "height",
    /// "checksum", "out", "formula", "pose"}`; the checksum is FNV-1a 64 of the RGB bytes.
    Render(RenderArgs),
    /// Reset an environment with a seed and print its observation and the next symbol's spec.
    ///
    /// Prints one JSON object: `{"scenario", "seed", "obs", "formula", "pose", "state" (the
    /// vector, for state) or "checksum" (FNV-1a 64 of the RGB bytes, for pixels),
    /// "next_symbol", "next_spec" (what the spec encoder reads), "specs"}`. The state never
    /// changes with --spec: check it from outside.
    Obs(ObsArgs),
}

/// `--scenario`'s values: every scenario's name, from [`Scenario::ALL`] (clap lists them in
/// the help and names them when a value is not one).
fn scenario_parser() -> impl clap::builder::TypedValueParser<Value = Scenario> {
    clap::builder::PossibleValuesParser::new(Scenario::ALL.map(Scenario::name))
        .try_map(|name| name.parse::<Scenario>())
}

/// The arguments of `siams env obs`.
#[derive(Debug, Args)]
struct ObsArgs {
    /// The scenario.
    #[arg(long, default_value = "nav1", value_parser = scenario_parser())]
    scenario: Scenario,
    /// The reset seed (start pose and, without --formula, the task).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The observation: state or pixels.
    #[arg(long, default_value = "state")]
    obs: siams_env::ObsMode,
    /// A task formula (default: a level-1 curriculum task drawn by the seed).
    #[arg(long, allow_hyphen_values = true)]
    formula: Option<String>,
    /// The specs fixed by --spec and --specs.
    #[command(flatten)]
    specs: specs::SpecArgs,
}

/// The arguments of `siams env render`.
#[derive(Debug, Args)]
struct RenderArgs {
    /// The scenario: nav1 and nav2 are the navigation room, arm the inspection task.
    #[arg(long, default_value = "nav1", value_parser = scenario_parser())]
    scenario: Scenario,
    /// The reset seed (start pose).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Where to write the PNG.
    #[arg(long)]
    out: PathBuf,
    /// agent (the agent's camera) or top (the world from above, with every detectable area).
    #[arg(long, default_value = "agent")]
    view: View,
    /// The image width (default 80 for agent, 400 for top).
    #[arg(long, requires = "height")]
    width: Option<u32>,
    /// The image height (default 60 for agent, 400 for top).
    #[arg(long, requires = "width")]
    height: Option<u32>,
    /// A task formula; its next symbol decides where the arm camera looks.
    #[arg(long, allow_hyphen_values = true)]
    formula: Option<String>,
    /// The specs fixed by --spec and --specs.
    #[command(flatten)]
    specs: specs::SpecArgs,
}

/// `siams ltl …`.
#[derive(Debug, Subcommand)]
enum LtlCommand {
    /// Parse a formula and describe it as one JSON object.
    ///
    /// Prints `{"formula", "prefix", "co_safe", "co_safe_reason", "size", "depth",
    /// "propositions"}`, the report the page's analysis shows: "prefix" is the prefix form's
    /// JSON text (it parses back), "propositions" in order of first appearance. On a parse
    /// error prints `{"error": {"message", "start", "end", "start_utf16", "end_utf16",
    /// "column"}}` (byte and UTF-16 spans of FORMULA, the 1-based column), explains it on
    /// stderr and exits with status 2.
    Parse {
        /// The formula, e.g. 'F(a & F b)' or '["eventually", "a"]'.
        #[arg(allow_hyphen_values = true)]
        formula: String,
    },
    /// Progress a formula along a finite trace and print every step as JSON.
    ///
    /// Prints `{"formula", "steps": [{"step", "true", "formula", "status"}, …], "status",
    /// "stopped_at", "trace_steps", "unknown_propositions"}`. Progression stops after the step
    /// that decides the formula (status "true" or "false"): "steps" ends there and
    /// "stopped_at" is that step's number (0 when the formula is decided before any step, null
    /// when it is still pending after the whole trace).
    Progress {
        /// The formula, e.g. 'F(a & F b)' or '["eventually", "a"]'.
        #[arg(allow_hyphen_values = true)]
        formula: String,
        /// The trace: steps separated by `;`, the propositions true at a step by `,`.
        ///
        /// Whitespace around names is trimmed. "" is zero steps, ";" two empty steps,
        /// "a,b;;c" is {a,b}, {}, {c}. Or a JSON array of steps, each an array of names,
        /// recognised by a leading `[`: '[["a","b"],[],["c"]]'; "[]" is zero steps, "[[]]" one
        /// empty step. Names the formula does not mention are allowed and listed in
        /// "unknown_propositions".
        #[arg(long, allow_hyphen_values = true)]
        trace: String,
    },
    /// Build a formula's progression automaton: every formula progression reaches from it.
    ///
    /// Prints JSON `{"initial", "propositions", "states": [{"id", "formula", "status"}],
    /// "edges": [{"from", "to", "guard", "assignments"}]}`, or Graphviz dot with --dot.
    Dfa {
        /// The formula, e.g. 'F(a & F b)' or '["eventually", "a"]'.
        #[arg(allow_hyphen_values = true)]
        formula: String,
        /// Print Graphviz dot instead of JSON.
        #[arg(long)]
        dot: bool,
        /// Give up (exit status 2) when the automaton has more states than this.
        #[arg(long, default_value_t = AutomatonLimits::default().max_states)]
        max_states: usize,
        /// Give up (exit status 2) when the formula has more propositions than this (each state
        /// tries all 2^n assignments).
        #[arg(long, default_value_t = AutomatonLimits::default().max_props)]
        max_props: usize,
        /// Give up (exit status 2) when building the automaton would try more (state,
        /// assignment) pairs than this: the work, and the size of what is printed.
        #[arg(long, default_value_t = AutomatonLimits::default().max_transitions)]
        max_transitions: usize,
    },
    /// Draw formulas from one of LTL2Action's samplers, one per line.
    Sample(SampleArgs),
}

/// The arguments of `siams ltl sample`.
#[derive(Debug, Args)]
struct SampleArgs {
    /// The sampler: Eventually_a_b_c_d, Until_a_b_c_d or Sequence_a_b; LTL2Action's defaults
    /// are Eventually_1_5_1_4, Until_1_3_1_2 and Sequence_2_4.
    #[arg(long)]
    sampler: Sampler,
    /// The propositions to draw from, separated by `,`.
    #[arg(long, value_delimiter = ',', default_value = "a,b,c,d,e,f,g,h,i,j,k,l")]
    props: Vec<String>,
    /// How many formulas to draw.
    #[arg(long = "n", short = 'n', default_value_t = 10)]
    n: usize,
    /// The seed of the random number generator (ChaCha8): the same seed gives the same
    /// formulas.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Print LTL2Action's prefix form (JSON arrays) instead of Spot syntax.
    #[arg(long)]
    prefix: bool,
}

/// `siams bench …`.
#[derive(Debug, Subcommand)]
enum BenchCommand {
    /// Sampling and progression rates for LTL2Action's three default samplers.
    ///
    /// Modes: "sample" (formulas sampled per second), "single" (one progression of a freshly
    /// sampled formula), "episode" (progressions along random episodes of up to 75 steps over
    /// the letters a..l, stopping when decided), "episode_memo" (the same through the
    /// progression cache). Single-threaded and seeded.
    Ltl(BenchArgs),
    /// Policy speed: PPO updates and forward passes, on 1 and all cores.
    ///
    /// SIAMS on navigation scenario 1, pixels and state: "ppo_update" (samples per second of
    /// a full update of 2048 samples, 4 epochs, minibatch 256) and "forward" (observations per
    /// second without gradient, at batch 1, 16 and 256). Pixels run once with each
    /// convolution ("conv": "auto", siams's im2col; "burn", burn's conv2d).
    Train(TrainBenchArgs),
    /// The CNN's convolution layers one by one, siams's im2col against burn's conv2d.
    ///
    /// For each of the three layers of the 80×60 CNN at batch 256, on 1 and all cores:
    /// "forward" (conv + ReLU, no gradients), "weight_grad" (forward and backward with the
    /// weight and bias gradients, as layer 1 trains) and "all_grads" (the input's gradient
    /// too, as layers 2 and 3 train); samples per second and milliseconds per batch.
    Conv(BenchArgs),
    /// Environment steps per second under a random policy, with auto-reset.
    ///
    /// For nav and arm, pixels and state: 1 environment on 1 thread, 16 on 1 thread and 16
    /// on every core; rendering, E_c, progression and the reward are all counted.
    Env(BenchArgs),
}

/// The arguments every benchmark takes.
#[derive(Debug, Args)]
struct BenchArgs {
    /// Print one JSON object per line instead of a table.
    #[arg(long)]
    json: bool,
    /// Seconds per measurement (after a warm-up of a tenth of that).
    #[arg(long, default_value_t = bench::DEFAULT_SECONDS)]
    seconds: f64,
    /// The seed of every measurement's random number generator.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// The arguments of `siams bench train`.
#[derive(Debug, Args)]
struct TrainBenchArgs {
    #[command(flatten)]
    common: BenchArgs,
    /// Where the policy runs: cpu, or with the `gpu` feature wgpu, vulkan or lavapipe.
    #[arg(long, value_enum, default_value_t = DeviceArg::Cpu)]
    device: DeviceArg,
}

impl BenchArgs {
    fn config(&self) -> bench::BenchConfig {
        bench::BenchConfig {
            seconds: self.seconds,
            seed: self.seed,
        }
    }
}

fn run(cli: Cli, out: &mut dyn Write) -> Result<()> {
    match cli.command {
        Command::Ltl(LtlCommand::Parse { formula }) => ltl::parse(&formula, out),
        Command::Ltl(LtlCommand::Progress { formula, trace }) => {
            ltl::progress(&formula, &trace, out)
        }
        Command::Ltl(LtlCommand::Dfa {
            formula,
            dot,
            max_states,
            max_props,
            max_transitions,
        }) => {
            let limits = AutomatonLimits {
                max_states,
                max_props,
                max_transitions,
            };
            ltl::dfa(&formula, &limits, dot, out)
        }
        Command::Ltl(LtlCommand::Sample(args)) => ltl::sample(
            &args.sampler,
            &args.props,
            args.n,
            args.seed,
            args.prefix,
            out,
        ),
        Command::Bench(BenchCommand::Ltl(a)) => print_measurements(
            out,
            a.json,
            &bench::ltl::run_ltl(&a.config())?,
            bench::ltl::table,
        ),
        Command::Bench(BenchCommand::Env(a)) => print_measurements(
            out,
            a.json,
            &bench::env::run_env(&a.config())?,
            bench::env::table,
        ),
        Command::Bench(BenchCommand::Conv(a)) => print_measurements(
            out,
            a.json,
            &bench::conv::run_conv(&a.config())?,
            bench::conv::table,
        ),
        Command::Bench(BenchCommand::Train(a)) => print_measurements(
            out,
            a.common.json,
            &bench::train::run_train(&a.common.config(), a.device)?,
            bench::train::table,
        ),
        Command::Train(args) => run_train(args, out),
        Command::ProbeDevice { device } => device.probe_here(),
        Command::Plot(args) => plot::plot(&args.runs, &args.out, args.svg, out),
        Command::ValueMap(args) => value_map::value_map(
            &value_map::ValueMapRequest {
                checkpoint: &args.checkpoint,
                formula: &args.formula,
                specs: &args.specs,
                seed: args.seed,
                cells: args.cells,
                out: &args.out,
                json: args.json.as_deref(),
            },
            out,
        ),
        Command::Embed(args) => embed::embed(
            &embed::EmbedRequest {
                checkpoint: args.checkpoint,
                episodes: args.episodes,
                seed: args.seed,
                out: args.out,
            },
            out,
        ),
        Command::Sweep(args) => run_sweep(args, out),
        Command::Eval(args) => train::eval(
            &args.checkpoint,
            &train::EvalRequest {
                tasks: args.tasks,
                specs: args.specs,
                episodes: args.episodes,
                seed: args.seed,
                spec_seed: args.spec_seed,
                holdout: args.holdout,
                greedy: args.greedy,
                device: args.device,
            },
            args.out.as_deref(),
            out,
        ),
        Command::ExportPolicy(args) => export::export_policy(
            &export::ExportRequest {
                checkpoint: args.checkpoint,
                eval: train::EvalRequest {
                    episodes: args.episodes,
                    seed: args.seed,
                    spec_seed: args.spec_seed,
                    ..train::EvalRequest::default()
                },
                out: args.out,
            },
            out,
        ),
        Command::Table(args) => {
            let runs = table::read_runs(&args.runs)?;
            let table = table::tabulate(&runs)?;
            if args.json && !args.markdown {
                output::write_json_line(out, &table)
            } else {
                out.write_all(table::markdown(&table).as_bytes())?;
                Ok(())
            }
        }
        Command::Env(EnvCommand::Obs(args)) => env::observe(
            &env::ObsRequest {
                scenario: args.scenario,
                seed: args.seed,
                obs: args.obs,
                formula: args.formula.as_deref(),
                specs: &args.specs,
            },
            out,
        ),
        Command::Env(EnvCommand::Render(args)) => env::render(
            &env::RenderRequest {
                scenario: args.scenario,
                seed: args.seed,
                view: args.view,
                size: args.width.zip(args.height),
                formula: args.formula.as_deref(),
                specs: &args.specs,
                out: &args.out,
            },
            out,
        ),
    }
}

/// Prints benchmark measurements as JSON lines, or as the benchmark's table.
fn print_measurements<M: serde::Serialize>(
    out: &mut dyn Write,
    json: bool,
    measurements: &[M],
    table: fn(&[M]) -> String,
) -> Result<()> {
    if json {
        for m in measurements {
            output::write_json_line(out, m)?;
        }
    } else {
        out.write_all(table(measurements).as_bytes())?;
    }
    Ok(())
}

/// `siams train`: each flag given over the optional config file over the defaults.
fn run_train(args: TrainArgs, out: &mut dyn Write) -> Result<()> {
    if args.resume {
        // Regression: these were silently ignored by --resume.
        let ignored: Vec<&str> = [
            ("--config", args.config.is_some()),
            ("--scenario", args.scenario.is_some()),
            ("--method", args.method.is_some()),
            ("--curriculum", args.curriculum.is_some()),
            ("--obs", args.obs.is_some()),
            ("--seed", args.seed.is_some()),
            ("--threads", args.threads.is_some()),
        ]
        .into_iter()
        .filter_map(|(flag, given)| given.then_some(flag))
        .collect();
        if !ignored.is_empty() {
            return Err(output::bad_input(format!(
                "--resume continues the run as its checkpoint configured it, so {} would change \
                 nothing: drop it, or start a new run in another --out",
                ignored.join(", ")
            )));
        }
    }
    let mut config: siams_train::TrainConfig = match &args.config {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| output::bad_input(format!("--config {}: {e}", path.display())))?;
            siams_train::json::from_str(&text)
                .map_err(|e| output::bad_input(format!("--config {}: {e}", path.display())))?
        }
        None => siams_train::TrainConfig::default(),
    };
    if let Some(scenario) = args.scenario {
        config.scenario = scenario;
    }
    if let Some(method) = args.method {
        config.method = method;
    }
    if let Some(curriculum) = args.curriculum {
        config.curriculum = curriculum;
    }
    if let Some(obs) = args.obs {
        config.obs = obs;
    }
    if let Some(seed) = args.seed {
        config.seed = seed;
    }
    if let Some(threads) = args.threads {
        config.threads = threads;
    }
    if let Some(steps) = args.steps {
        config.total_steps = Some(steps);
    }
    let request = train::TrainRequest {
        config,
        out: args.out,
        resume: args.resume,
        resume_steps: args.steps,
        checkpoint_every: args.checkpoint_every,
        progress: !args.quiet,
        device: args.device,
    };
    train::train(&request, out)
}

fn run_sweep(args: SweepArgs, out: &mut dyn Write) -> Result<()> {
    if let Some(SweepAction::Status { dir, json }) = args.action {
        return sweep::sweep_status(&dir, json, out);
    }
    // clap requires both without a subcommand.
    let (Some(grid), Some(out_dir)) = (args.grid, args.out) else {
        return Err(output::bad_input("siams sweep needs a grid file and --out"));
    };
    sweep::sweep(
        &sweep::SweepRequest {
            grid,
            out: out_dir,
            jobs: args.jobs,
            progress: !args.quiet,
            dry_run: args.dry_run,
            resumable: args.resumable,
            cell: args.cell,
            grid_hash: args.grid_hash,
            device: args.device,
            slurm: args.slurm.then_some(args.slurm_settings),
        },
        out,
    )
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let stdout = io::stdout();
    let mut out = io::BufWriter::new(stdout.lock());
    let result = run(cli, &mut out).and_then(|()| Ok(out.flush()?));
    // Whatever was printed before an error (e.g. the JSON error object) goes out first.
    let _ = out.flush();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            if output::is_broken_pipe(&err) {
                // The reader went away (`siams … | head`): not an error worth a message.
                return ExitCode::SUCCESS;
            }
            // A closed stderr (`2>&1 | head`) is no reason to panic either.
            let _ = writeln!(
                io::stderr(),
                "error: {}",
                output::printable(&format!("{err:#}"))
            );
            if err.chain().any(|e| e.is::<Interrupted>()) {
                ExitCode::from(EXIT_INTERRUPTED)
            } else if err.chain().any(|e| e.is::<BadInput>()) {
                ExitCode::from(EXIT_BAD_INPUT)
            } else {
                ExitCode::from(EXIT_FAILURE)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    use super::*;

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }
}
