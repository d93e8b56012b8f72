//! `resona slurm`: run a sharded campaign as Slurm job arrays, follow it, resume it, merge it.

use resona::campaign::merge::{MergeOptions, merge_files, write_atomic};
use resona::campaign::slurm::{
    Campaign, Counts, DEFAULT_MAX_ARRAY_SIZE, FORMAT, QueueState, SbatchOptions, ShardState,
    Submission, campaign_size, parse_max_array_size, parse_sbatch_id, parse_squeue, shard_states,
    split_arrays,
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// The default campaign directory.
const DEFAULT_DIR: &str = "resona-campaign";

/// `resona slurm` subcommands.
// Parsed once per run; boxing the large variant would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(clap::Subcommand, Debug)]
pub enum SlurmWhat {
    /// Write the array script(s) of a campaign and submit them with sbatch.
    #[command(
        after_help = "Examples:\n  resona slurm submit --shards 32 --time 00:20:00 --dir fresp-run -- fresp netlists/duffing_pair.cir --source VDRV --omega 500:2800:640 --segments 32 --probe 'v(v1),v(v2)'\n  resona slurm submit --points-per-task 100 --partition short --mem 1G -- mc netlists/duffing_pair_mc.cir --runs 10000 --seed 1 fresp --source VDRV --omega 500:2800:47 --probe 'v(v1)' --measure 'f1=resonance(v(v1),1)'"
    )]
    Submit(SubmitArgs),
    /// Count done, running, pending and failed shards (squeue and the result files).
    #[command(
        after_help = "Examples:\n  resona slurm status fresp-run\n  resona slurm status fresp-run --wait --timeout 3600"
    )]
    Status(StatusArgs),
    /// Resubmit only the shards whose result files are missing or incomplete.
    #[command(after_help = "Example:\n  resona slurm resume fresp-run")]
    Resume(ResumeArgs),
    /// Merge the shard results into the file a single-machine run writes.
    #[command(after_help = "Example:\n  resona slurm merge fresp-run -o fresp.csv")]
    Merge(CampaignMergeArgs),
}

/// Options of the array tasks, shared by submit and resume.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct TaskArgs {
    /// Largest array per sbatch (task ids stay below it); default: the cluster's MaxArraySize
    /// from `scontrol show config`, else 1001.
    #[arg(long)]
    pub max_array_size: Option<usize>,
    /// Print the scripts' paths without submitting them.
    #[arg(long)]
    pub dry_run: bool,
}

/// Arguments of `resona slurm submit`.
#[derive(clap::Args, Debug)]
pub struct SubmitArgs {
    /// Number of shards (array tasks).
    #[arg(
        long,
        conflicts_with = "points_per_task",
        required_unless_present = "points_per_task"
    )]
    pub shards: Option<usize>,
    /// Points per array task: shards = ⌈points / P⌉, at most the campaign's work units (fresp:
    /// sweeps × --segments; mc: --runs).
    #[arg(long)]
    pub points_per_task: Option<usize>,
    /// Campaign directory, on a file system the compute nodes share.
    #[arg(long, default_value = DEFAULT_DIR)]
    pub dir: PathBuf,
    /// Slurm partition (sbatch --partition).
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit of each task (sbatch --time, e.g. 00:30:00).
    #[arg(long)]
    pub time: Option<String>,
    /// Memory of each task (sbatch --mem, e.g. 2G).
    #[arg(long)]
    pub mem: Option<String>,
    /// CPUs of each task (sbatch --cpus-per-task); the task uses that many threads.
    #[arg(long)]
    pub cpus_per_task: Option<u32>,
    /// At most this many tasks of an array run at once (sbatch --array=…%M).
    #[arg(long)]
    pub max_running: Option<usize>,
    /// Job name (default resona-<subcommand>).
    #[arg(long)]
    pub job_name: Option<String>,
    /// A further sbatch option for every task, e.g. --sbatch=--account=proj (repeatable).
    #[arg(long = "sbatch", allow_hyphen_values = true)]
    pub sbatch_extra: Vec<String>,
    /// A shell line run before the command in every task, e.g. 'module load gcc' (repeatable).
    #[arg(long)]
    pub prelude: Vec<String>,
    #[command(flatten)]
    pub task: TaskArgs,
    /// The resona subcommand and its arguments, after `--` (without --shard and -o).
    #[arg(last = true, required = true)]
    pub command: Vec<String>,
}

/// Arguments of `resona slurm status`.
#[derive(clap::Args, Debug)]
pub struct StatusArgs {
    /// Campaign directory.
    #[arg(default_value = DEFAULT_DIR)]
    pub dir: PathBuf,
    /// Poll until no shard is pending or running; fails if some shard failed.
    #[arg(long)]
    pub wait: bool,
    /// Give up waiting after this many seconds.
    #[arg(long, default_value_t = 86400.0, requires = "wait")]
    pub timeout: f64,
    /// Seconds between polls.
    #[arg(long, default_value_t = 5.0, requires = "wait")]
    pub poll: f64,
}

/// Arguments of `resona slurm resume`.
#[derive(clap::Args, Debug)]
pub struct ResumeArgs {
    /// Campaign directory.
    #[arg(default_value = DEFAULT_DIR)]
    pub dir: PathBuf,
    #[command(flatten)]
    pub task: TaskArgs,
}

/// Arguments of `resona slurm merge`.
#[derive(clap::Args, Debug)]
pub struct CampaignMergeArgs {
    /// Campaign directory.
    #[arg(default_value = DEFAULT_DIR)]
    pub dir: PathBuf,
    /// The merged CSV (written atomically).
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
}

pub fn run(w: &SlurmWhat) -> Result<(), Box<dyn std::error::Error>> {
    match w {
        SlurmWhat::Submit(a) => submit(a),
        SlurmWhat::Status(a) => status(a),
        SlurmWhat::Resume(a) => resume(a),
        SlurmWhat::Merge(a) => merge(a),
    }
}

/// Runs a Slurm client command, with a clear error when it is not installed.
fn slurm_cmd(program: &str, args: &[&str]) -> Result<String, String> {
    let out = Command::new(program).args(args).output().map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            format!(
                "{program} not found: resona slurm needs the Slurm client commands on PATH \
                 (run it on the cluster's login node, or load its Slurm module)"
            )
        } else {
            format!("cannot run {program}: {e}")
        }
    })?;
    if !out.status.success() {
        return Err(format!(
            "{program} {} failed ({}): {}",
            args.join(" "),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

fn max_array_size(t: &TaskArgs) -> usize {
    if let Some(m) = t.max_array_size {
        return m.max(1);
    }
    match slurm_cmd("scontrol", &["show", "config"]) {
        Ok(out) => parse_max_array_size(&out).unwrap_or(DEFAULT_MAX_ARRAY_SIZE),
        Err(_) => DEFAULT_MAX_ARRAY_SIZE,
    }
}

/// Options of the command that `resona slurm` sets itself, or that would clash between shards.
fn check_command(cmd: &[String]) -> Result<(), String> {
    let sub = cmd.first().ok_or("no resona subcommand after --")?;
    if matches!(sub.as_str(), "slurm" | "merge") || sub.starts_with('-') {
        return Err(format!(
            "'{sub}' is not a campaign subcommand: give e.g. `-- fresp NETLIST …` or `-- mc …`"
        ));
    }
    for a in cmd {
        let name = a.split('=').next().unwrap_or(a);
        match name {
            "--shard" | "-o" | "--output" => {
                return Err(format!(
                    "the command must not set {name}: each task gets --shard I/N and -o DIR/shards/shard-I.csv"
                ));
            }
            "--plot" => {
                return Err(
                    "the command must not set --plot (every shard would write it); plot the merged file with `resona plot`"
                        .into(),
                );
            }
            _ => {}
        }
    }
    Ok(())
}

fn now_unix() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// Writes one array script per chunk of `shards` and submits each (unless a dry run), saving the
/// campaign after every submission so a failure part-way leaves an accurate record.
fn submit_shards(
    c: &mut Campaign,
    shards: &[usize],
    t: &TaskArgs,
) -> Result<(), Box<dyn std::error::Error>> {
    let jobs = c.dir.join("jobs");
    for (n, chunk) in split_arrays(shards, c.max_array_size)
        .into_iter()
        .enumerate()
    {
        let k = c.submissions.len() + 1 + if t.dry_run { n } else { 0 };
        let script = jobs.join(format!("array-{k}.sbatch"));
        write_atomic(&script, c.script(&chunk).as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", script.display()))?;
        if t.dry_run {
            eprintln!(
                "slurm: {} shards in {} (not submitted)",
                chunk.len(),
                script.display()
            );
            continue;
        }
        let path = script.to_string_lossy().into_owned();
        let out = slurm_cmd("sbatch", &["--parsable", &path])?;
        let job_id = parse_sbatch_id(&out)
            .ok_or_else(|| format!("sbatch printed no job id: '{}'", out.trim()))?;
        eprintln!(
            "slurm: submitted array job {job_id}: {} shards ({})",
            chunk.len(),
            script.display()
        );
        c.submissions.push(Submission {
            job_id,
            script,
            shards: chunk,
            submitted_unix: now_unix(),
        });
        c.save()?;
    }
    Ok(())
}

fn submit(a: &SubmitArgs) -> Result<(), Box<dyn std::error::Error>> {
    check_command(&a.command)?;
    let size = campaign_size(&a.command)?;
    let shards = match (a.shards, a.points_per_task) {
        (Some(0), _) => return Err(super::usage("--shards must be at least 1")),
        (Some(n), _) => n,
        (None, Some(0)) => return Err(super::usage("--points-per-task must be at least 1")),
        (None, Some(p)) => {
            let s = size.ok_or_else(|| {
                format!(
                    "cannot tell the number of points of `{}`: give --shards N",
                    a.command.join(" ")
                )
            })?;
            s.points.div_ceil(p).clamp(1, s.units.max(1))
        }
        (None, None) => unreachable!("clap requires one of them"),
    };
    if let Some(s) = size
        && shards > s.units
    {
        eprintln!(
            "slurm: warning: {shards} shards but only {} work units; shards beyond them write empty results{}",
            s.units,
            if a.command[0] == "fresp" {
                " (fresp: raise --segments)"
            } else {
                ""
            }
        );
    }
    let dir = std::path::absolute(&a.dir)?;
    if dir.join(resona::campaign::slurm::CAMPAIGN_FILE).exists() {
        return Err(format!(
            "{} already holds a campaign: `resona slurm resume {}` continues it, or choose another --dir",
            dir.display(),
            a.dir.display()
        )
        .into());
    }
    for sub in ["jobs", "shards", "status", "logs"] {
        std::fs::create_dir_all(dir.join(sub))
            .map_err(|e| format!("cannot create {}: {e}", dir.join(sub).display()))?;
    }
    let binary = std::env::current_exe()
        .and_then(|p| p.canonicalize())
        .map_err(|e| format!("cannot find the resona binary's path: {e}"))?;
    let mut c = Campaign {
        format: FORMAT,
        command: a.command.clone(),
        shards,
        binary,
        workdir: std::env::current_dir()?,
        dir,
        sbatch: SbatchOptions {
            job_name: a
                .job_name
                .clone()
                .unwrap_or_else(|| format!("resona-{}", a.command[0])),
            partition: a.partition.clone(),
            time: a.time.clone(),
            mem: a.mem.clone(),
            cpus_per_task: a.cpus_per_task,
            max_running: a.max_running,
            extra: a.sbatch_extra.clone(),
            prelude: a.prelude.clone(),
        },
        max_array_size: max_array_size(&a.task),
        submissions: vec![],
    };
    c.save()?;
    let all: Vec<usize> = (1..=shards).collect();
    submit_shards(&mut c, &all, &a.task)?;
    eprintln!(
        "slurm: campaign of {shards} shards in {}; follow it with `resona slurm status {}`",
        c.dir.display(),
        a.dir.display()
    );
    Ok(())
}

/// The queue of this user's array tasks.
fn queue() -> Result<HashMap<(String, usize), QueueState>, String> {
    slurm_cmd("squeue", &["--me", "-h", "-r", "-o", "%F|%K|%T"]).map(|o| parse_squeue(&o))
}

fn describe(c: &Campaign, st: &[ShardState]) -> String {
    let n = Counts::of(st);
    let mut s = format!(
        "{}: {} shards: done {}, running {}, pending {}, failed {}",
        c.dir.display(),
        c.shards,
        n.done,
        n.running,
        n.pending,
        n.failed
    );
    let failed: Vec<(usize, &String)> = st
        .iter()
        .enumerate()
        .filter_map(|(k, s)| match s {
            ShardState::Failed(e) => Some((k + 1, e)),
            _ => None,
        })
        .collect();
    for (i, e) in failed.iter().take(10) {
        s.push_str(&format!("\n  shard {i}: {e}"));
    }
    if failed.len() > 10 {
        s.push_str(&format!("\n  … {} failed shards in all", failed.len()));
    }
    s
}

fn status(a: &StatusArgs) -> Result<(), Box<dyn std::error::Error>> {
    let c = Campaign::load(&a.dir)?;
    let started = Instant::now();
    let poll = Duration::from_secs_f64(a.poll.max(0.1));
    // A busy controller can fail a query now and then; waiting tolerates a few in a row.
    const QUERY_RETRIES: usize = 5;
    let mut failed_queries = 0;
    loop {
        let q = match queue() {
            Ok(q) => {
                failed_queries = 0;
                Some(q)
            }
            Err(e) if !a.wait => {
                eprintln!("slurm: warning: {e}; states from the result files only");
                None
            }
            Err(e) if failed_queries + 1 < QUERY_RETRIES => {
                failed_queries += 1;
                eprintln!("slurm: warning: {e}; retrying");
                std::thread::sleep(poll);
                continue;
            }
            Err(e) => return Err(format!("{e} ({QUERY_RETRIES} times in a row)").into()),
        };
        let st = shard_states(&c, q.as_ref());
        let n = Counts::of(&st);
        if !a.wait {
            println!("{}", describe(&c, &st));
            return Ok(());
        }
        if n.pending + n.running == 0 {
            println!("{}", describe(&c, &st));
            if n.failed > 0 {
                return Err(format!(
                    "{} shards failed; `resona slurm resume {}` resubmits them",
                    n.failed,
                    a.dir.display()
                )
                .into());
            }
            return Ok(());
        }
        if started.elapsed().as_secs_f64() > a.timeout {
            println!("{}", describe(&c, &st));
            return Err(format!(
                "gave up waiting after {} s with {} shards pending and {} running",
                a.timeout, n.pending, n.running
            )
            .into());
        }
        std::thread::sleep(poll);
    }
}

fn resume(a: &ResumeArgs) -> Result<(), Box<dyn std::error::Error>> {
    let mut c = Campaign::load(&a.dir)?;
    let q = if a.task.dry_run {
        queue().ok()
    } else {
        Some(queue().map_err(|e| format!("{e}; cannot tell which shards are still queued"))?)
    };
    let st = shard_states(&c, q.as_ref());
    let redo: Vec<usize> = st
        .iter()
        .enumerate()
        .filter_map(|(k, s)| matches!(s, ShardState::Failed(_)).then_some(k + 1))
        .collect();
    println!("{}", describe(&c, &st));
    if redo.is_empty() {
        eprintln!("slurm: nothing to resubmit");
        return Ok(());
    }
    if a.task.max_array_size.is_some() {
        c.max_array_size = max_array_size(&a.task);
    }
    submit_shards(&mut c, &redo, &a.task)?;
    let list: Vec<String> = redo.iter().map(|i| i.to_string()).collect();
    eprintln!("slurm: resubmitted shards {}", list.join(", "));
    Ok(())
}

fn merge(a: &CampaignMergeArgs) -> Result<(), Box<dyn std::error::Error>> {
    let c = Campaign::load(&a.dir)?;
    let st = shard_states(&c, queue().ok().as_ref());
    if st.iter().any(|s| !matches!(s, ShardState::Done)) {
        return Err(format!(
            "not every shard is done:\n{}\n`resona slurm resume {}` resubmits the failed ones",
            describe(&c, &st),
            a.dir.display()
        )
        .into());
    }
    let files: Vec<PathBuf> = (1..=c.shards).map(|i| c.result_path(i)).collect();
    let expect_rows = campaign_size(&c.command)
        .ok()
        .flatten()
        .and_then(|s| s.rows);
    let m = merge_files(&files, &MergeOptions { expect_rows })?;
    write_atomic(&a.output, &m.bytes)
        .map_err(|e| format!("cannot write {}: {e}", a.output.display()))?;
    eprintln!(
        "merge: {} rows from {} shards into {}",
        m.rows,
        c.shards,
        display(&a.output)
    );
    Ok(())
}

fn display(p: &Path) -> String {
    p.display().to_string()
}
