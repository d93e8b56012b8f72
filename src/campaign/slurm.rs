//! Campaigns on a Slurm cluster: a resona command split into `N` shards, run as job arrays.
//!
//! A campaign lives in a directory (on a file system shared by the login and compute nodes):
//!
//! | path | what |
//! |---|---|
//! | `campaign.json` | the command, shard count, binary, working directory, sbatch options and every submission (job id, script, shards) |
//! | `jobs/array-K.sbatch` | the K-th array script submitted (1-based) |
//! | `shards/shard-I.csv` | shard I's result, written atomically by `resona SUB --shard I/N -o … ARGS…` |
//! | `status/shard-I.exit` | shard I's exit code, written (atomically) when its command ends |
//! | `logs/shard-I.log` | shard I's standard output and error; `logs/slurm-J_T.out` Slurm's own |
//!
//! One array task runs one shard. An array's task ids are `0..len` and the script maps them to
//! shard numbers, so arrays never exceed `MaxArraySize` (task ids must stay below it) and a resume
//! can resubmit any set of shards. A shard is *done* when its result file is complete (it parses,
//! every row is whole, the last line is terminated) and its recorded exit code, if any, is 0.

use crate::campaign::merge;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The file recording a campaign, inside its directory.
pub const CAMPAIGN_FILE: &str = "campaign.json";

/// The version of [`CAMPAIGN_FILE`]'s format.
pub const FORMAT: u32 = 1;

/// `MaxArraySize` when the cluster does not say (Slurm's default).
pub const DEFAULT_MAX_ARRAY_SIZE: usize = 1001;

/// Options passed to `sbatch` for every array task.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct SbatchOptions {
    /// `--job-name`.
    pub job_name: String,
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` (Slurm's formats: `MM`, `HH:MM:SS`, `D-HH`…), per task.
    pub time: Option<String>,
    /// `--mem` (per node, e.g. `2G`), per task.
    pub mem: Option<String>,
    /// `--cpus-per-task`; the task's thread pool uses this many threads.
    pub cpus_per_task: Option<u32>,
    /// Most tasks of one array running at once (`--array=…%M`).
    pub max_running: Option<usize>,
    /// Further `#SBATCH` options, each one option (e.g. `--account=proj`).
    pub extra: Vec<String>,
    /// Shell lines run before the command in each task (e.g. `module load gcc`).
    pub prelude: Vec<String>,
}

/// One `sbatch` of an array script.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Submission {
    /// The array job id `sbatch --parsable` printed.
    pub job_id: String,
    /// The script submitted.
    pub script: PathBuf,
    /// Shard numbers (1-based) of array tasks `0..shards.len()`, in task order.
    pub shards: Vec<usize>,
    /// Seconds since the Unix epoch.
    pub submitted_unix: u64,
}

/// A campaign as recorded in [`CAMPAIGN_FILE`].
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Campaign {
    /// [`FORMAT`].
    pub format: u32,
    /// The resona subcommand and its arguments, without `--shard` and `-o`.
    pub command: Vec<String>,
    /// Number of shards `N`.
    pub shards: usize,
    /// Absolute path of the resona binary the tasks run.
    pub binary: PathBuf,
    /// The directory the tasks run in (where relative paths of the command resolve).
    pub workdir: PathBuf,
    /// The campaign directory (absolute).
    pub dir: PathBuf,
    /// `sbatch` options.
    pub sbatch: SbatchOptions,
    /// The largest array submitted at once.
    pub max_array_size: usize,
    /// Every submission, oldest first.
    pub submissions: Vec<Submission>,
}

impl Campaign {
    /// Shard `i`'s result file.
    pub fn result_path(&self, i: usize) -> PathBuf {
        self.dir.join("shards").join(format!("shard-{i}.csv"))
    }

    /// Shard `i`'s exit-code file.
    pub fn exit_path(&self, i: usize) -> PathBuf {
        self.dir.join("status").join(format!("shard-{i}.exit"))
    }

    /// Shard `i`'s log.
    pub fn log_path(&self, i: usize) -> PathBuf {
        self.dir.join("logs").join(format!("shard-{i}.log"))
    }

    /// Reads `DIR/campaign.json`.
    pub fn load(dir: &Path) -> Result<Campaign, String> {
        let path = dir.join(CAMPAIGN_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            format!(
                "{}: {e} (is {} a campaign directory made by `resona slurm submit`?)",
                path.display(),
                dir.display()
            )
        })?;
        let c: Campaign =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        if c.format != FORMAT {
            return Err(format!(
                "{}: format {} (this resona reads format {FORMAT})",
                path.display(),
                c.format
            ));
        }
        if c.shards == 0 {
            return Err(format!("{}: zero shards", path.display()));
        }
        Ok(c)
    }

    /// Writes `DIR/campaign.json` atomically.
    pub fn save(&self) -> Result<(), String> {
        let path = self.dir.join(CAMPAIGN_FILE);
        let mut text = serde_json::to_string_pretty(self).map_err(|e| e.to_string())?;
        text.push('\n');
        merge::write_atomic(&path, text.as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))
    }

    /// The array script running `shards` (1-based numbers) as tasks `0..shards.len()`.
    pub fn script(&self, shards: &[usize]) -> String {
        render_script(self, shards)
    }
}

/// What a command's arguments tell about the campaign's size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CampaignSize {
    /// Work units the shards divide (`--shard I/N` owns units `u % N == I - 1`).
    pub units: usize,
    /// Points computed in all (frequency points × sweeps, or samples).
    pub points: usize,
    /// Data rows of the merged file, when known.
    pub rows: Option<usize>,
}

/// The value of option `name` (`--name V` or `--name=V`) in `args`, the last one if repeated.
fn option_value<'a>(args: &'a [String], name: &str) -> Option<&'a str> {
    let mut v = None;
    let mut it = args.iter();
    let eq = format!("{name}=");
    while let Some(a) = it.next() {
        if a == name {
            v = it.next().map(String::as_str);
        } else if let Some(rest) = a.strip_prefix(&eq) {
            v = Some(rest);
        }
    }
    v
}

/// The campaign size of a resona command, for the commands whose units are known:
/// `fresp` (units = sweeps × `--segments`, points = `--omega` N × sweeps) and `mc` (units =
/// points = `--runs`; a worst-case run's corner count is not known from its arguments).
/// `Ok(None)` for other commands; an error when the arguments cannot be read.
pub fn campaign_size(command: &[String]) -> Result<Option<CampaignSize>, String> {
    let Some(sub) = command.first() else {
        return Ok(None);
    };
    let args = &command[1..];
    match sub.as_str() {
        "fresp" => {
            let omega = option_value(args, "--omega").ok_or("fresp: no --omega LO:HI:N")?;
            let n = crate::campaign::fresp::parse_range(omega)?.len();
            let sweeps = match option_value(args, "--direction") {
                None | Some("both") => 2,
                Some("up") | Some("down") => 1,
                Some(d) => return Err(format!("fresp: unknown --direction '{d}'")),
            };
            let segments: usize = match option_value(args, "--segments") {
                None => 1,
                Some(k) => k
                    .parse()
                    .ok()
                    .filter(|&k| k > 0)
                    .ok_or_else(|| format!("fresp: bad --segments '{k}'"))?,
            };
            Ok(Some(CampaignSize {
                units: sweeps * segments,
                points: n * sweeps,
                rows: Some(n * sweeps),
            }))
        }
        "mc" => {
            if args.iter().any(|a| a == "--worst-case") {
                return Ok(None);
            }
            let Some(runs) = option_value(args, "--runs") else {
                return Ok(None);
            };
            let runs: usize = runs
                .parse()
                .map_err(|_| format!("mc: bad --runs '{runs}'"))?;
            Ok(Some(CampaignSize {
                units: runs,
                points: runs,
                rows: Some(runs),
            }))
        }
        _ => Ok(None),
    }
}

/// Quotes `s` for a POSIX shell (single quotes; `'` as `'\''`).
pub fn shell_quote(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
    {
        return s.to_string();
    }
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// Splits shard numbers into arrays of at most `max_array_size` tasks.
pub fn split_arrays(shards: &[usize], max_array_size: usize) -> Vec<Vec<usize>> {
    shards
        .chunks(max_array_size.max(1))
        .map(<[usize]>::to_vec)
        .collect()
}

fn render_script(c: &Campaign, shards: &[usize]) -> String {
    let q = |p: &Path| shell_quote(&p.to_string_lossy());
    let dir = &c.dir;
    let mut s = String::from("#!/bin/bash\n");
    let o = &c.sbatch;
    let mut array = format!("0-{}", shards.len().saturating_sub(1));
    if let Some(m) = o.max_running {
        array.push_str(&format!("%{m}"));
    }
    let mut opts = vec![
        format!("--job-name={}", o.job_name),
        format!("--array={array}"),
        format!(
            "--output={}",
            dir.join("logs").join("slurm-%A_%a.out").display()
        ),
    ];
    if let Some(p) = &o.partition {
        opts.push(format!("--partition={p}"));
    }
    if let Some(t) = &o.time {
        opts.push(format!("--time={t}"));
    }
    if let Some(m) = &o.mem {
        opts.push(format!("--mem={m}"));
    }
    if let Some(n) = o.cpus_per_task {
        opts.push(format!("--cpus-per-task={n}"));
    }
    opts.extend(o.extra.iter().cloned());
    for x in &opts {
        s.push_str(&format!("#SBATCH {x}\n"));
    }
    let contiguous = shards.windows(2).all(|w| w[1] == w[0] + 1);
    s.push_str(&format!(
        "# resona campaign {}: {} of its {} shards, one per array task\n",
        dir.display(),
        shards.len(),
        c.shards
    ));
    s.push_str("set -u\n");
    if contiguous {
        s.push_str(&format!(
            "SHARD=$(( {} + SLURM_ARRAY_TASK_ID ))\n",
            shards.first().copied().unwrap_or(1)
        ));
    } else {
        let list: Vec<String> = shards.iter().map(|i| i.to_string()).collect();
        s.push_str(&format!("SHARDS=({})\n", list.join(" ")));
        s.push_str("SHARD=${SHARDS[$SLURM_ARRAY_TASK_ID]}\n");
    }
    s.push_str(&format!("N={}\nDIR={}\n", c.shards, q(dir)));
    for line in &o.prelude {
        s.push_str(line);
        s.push('\n');
    }
    s.push_str(&format!("cd {} || exit 1\n", q(&c.workdir)));
    s.push_str("export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}\n");
    s.push_str("rm -f \"$DIR/status/shard-$SHARD.exit\"\n");
    // --shard and -o go right after the subcommand's name, before its arguments: a command with
    // a nested subcommand of its own (`mc … fresp …`) reads them as its own options there.
    let cmd: Vec<String> = c.command.iter().map(|a| shell_quote(a)).collect();
    let (sub, rest) = cmd
        .split_first()
        .map_or(("", &[][..]), |(s, r)| (s.as_str(), r));
    let mut line = format!(
        "{} {sub} --shard \"$SHARD/$N\" -o \"$DIR/shards/shard-$SHARD.csv\"",
        q(&c.binary)
    );
    for a in rest {
        line.push(' ');
        line.push_str(a);
    }
    s.push_str(&line);
    s.push_str(" >\"$DIR/logs/shard-$SHARD.log\" 2>&1\n");
    s.push_str("rc=$?\n");
    s.push_str(
        "echo \"$rc\" >\"$DIR/status/shard-$SHARD.exit.tmp\" && mv -f \"$DIR/status/shard-$SHARD.exit.tmp\" \"$DIR/status/shard-$SHARD.exit\"\n",
    );
    s.push_str("exit \"$rc\"\n");
    s
}

/// `MaxArraySize` from the output of `scontrol show config`.
pub fn parse_max_array_size(scontrol_config: &str) -> Option<usize> {
    scontrol_config.lines().find_map(|l| {
        let (k, v) = l.split_once('=')?;
        (k.trim() == "MaxArraySize")
            .then(|| v.trim().parse().ok())
            .flatten()
    })
}

/// The job id in `sbatch --parsable` output (`ID` or `ID;CLUSTER`).
pub fn parse_sbatch_id(out: &str) -> Option<String> {
    let id = out.trim().split(';').next()?.trim();
    (!id.is_empty() && id.chars().all(|c| c.is_ascii_digit())).then(|| id.to_string())
}

/// A task's state in the queue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QueueState {
    /// Waiting to start (PENDING and the held/requeued states).
    Pending,
    /// Started and not yet gone from the queue (RUNNING, COMPLETING, SUSPENDED…).
    Running,
}

/// The queue as `squeue -h -r -o '%F|%K|%T'` prints it: (array job id, task id) → state.
/// Lines for jobs that are not array tasks are ignored.
pub fn parse_squeue(out: &str) -> HashMap<(String, usize), QueueState> {
    let mut q = HashMap::new();
    for l in out.lines() {
        let mut f = l.trim().split('|');
        let (Some(job), Some(task), Some(state)) = (f.next(), f.next(), f.next()) else {
            continue;
        };
        let Ok(task) = task.trim().parse::<usize>() else {
            continue;
        };
        let st = match state.trim() {
            "PENDING" | "REQUEUED" | "REQUEUE_HOLD" | "REQUEUE_FED" | "RESV_DEL_HOLD"
            | "SPECIAL_EXIT" => QueueState::Pending,
            _ => QueueState::Running,
        };
        q.insert((job.trim().to_string(), task), st);
    }
    q
}

/// Where one shard stands.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ShardState {
    /// Its result file is complete.
    Done,
    /// Queued, not started.
    Pending,
    /// Running.
    Running,
    /// Not queued and not done; the reason says what is wrong.
    Failed(String),
}

/// Whether shard `i`'s result is complete: `Err` says why not.
pub fn result_complete(c: &Campaign, i: usize) -> Result<(), String> {
    if let Ok(code) = std::fs::read_to_string(c.exit_path(i)) {
        let code = code.trim();
        if code != "0" {
            return Err(format!(
                "exit code {code} (see {})",
                c.log_path(i).display()
            ));
        }
    }
    let path = c.result_path(i);
    if !path.exists() {
        return Err(format!("no result file (see {})", c.log_path(i).display()));
    }
    merge::read_table(&path)
        .map(|_| ())
        .map_err(|e| format!("incomplete result: {e}"))
}

/// The latest submission running each shard: shard → (job id, task id).
fn latest_tasks(c: &Campaign) -> HashMap<usize, (String, usize)> {
    let mut m = HashMap::new();
    for s in &c.submissions {
        for (t, &i) in s.shards.iter().enumerate() {
            m.insert(i, (s.job_id.clone(), t));
        }
    }
    m
}

/// Every shard's state (index 0 is shard 1), from the queue (`None`: unknown, files only) and
/// the result files. A shard whose latest task is queued is pending or running whatever its
/// files say; otherwise it is done or failed by its files.
pub fn shard_states(
    c: &Campaign,
    queue: Option<&HashMap<(String, usize), QueueState>>,
) -> Vec<ShardState> {
    let tasks = latest_tasks(c);
    (1..=c.shards)
        .map(|i| {
            if let (Some(q), Some(t)) = (queue, tasks.get(&i))
                && let Some(st) = q.get(t)
            {
                return match st {
                    QueueState::Pending => ShardState::Pending,
                    QueueState::Running => ShardState::Running,
                };
            }
            match result_complete(c, i) {
                Ok(()) => ShardState::Done,
                Err(e) if !tasks.contains_key(&i) => {
                    ShardState::Failed(format!("never submitted; {e}"))
                }
                Err(e) => ShardState::Failed(e),
            }
        })
        .collect()
}

/// Counts of shard states.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// Complete results.
    pub done: usize,
    /// Running tasks.
    pub running: usize,
    /// Queued tasks.
    pub pending: usize,
    /// Neither queued nor complete.
    pub failed: usize,
}

impl Counts {
    /// Counts `states`.
    pub fn of(states: &[ShardState]) -> Counts {
        let mut n = Counts::default();
        for s in states {
            match s {
                ShardState::Done => n.done += 1,
                ShardState::Running => n.running += 1,
                ShardState::Pending => n.pending += 1,
                ShardState::Failed(_) => n.failed += 1,
            }
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    fn campaign(dir: &Path) -> Campaign {
        Campaign {
            format: FORMAT,
            command: s(&["fresp", "a b.cir", "--omega", "1:2:5"]),
            shards: 7,
            binary: PathBuf::from("/opt/resona/bin/resona"),
            workdir: PathBuf::from("/home/u/runs"),
            dir: dir.to_path_buf(),
            sbatch: SbatchOptions {
                job_name: "resona-fresp".into(),
                partition: Some("short".into()),
                time: Some("00:10:00".into()),
                max_running: Some(4),
                prelude: vec!["module load gcc".into()],
                ..Default::default()
            },
            max_array_size: 3,
            submissions: vec![],
        }
    }

    #[test]
    fn size_of_fresp_and_mc_commands() {
        let f = campaign_size(&s(&["fresp", "x.cir", "--omega=1:2:9", "--segments", "4"]))
            .unwrap()
            .unwrap();
        assert_eq!(
            f,
            CampaignSize {
                units: 8,
                points: 18,
                rows: Some(18)
            }
        );
        let up = campaign_size(&s(&["fresp", "--omega", "1:2:9", "--direction", "up"]))
            .unwrap()
            .unwrap();
        assert_eq!((up.units, up.points), (1, 9));
        let mc = campaign_size(&s(&[
            "mc", "x.cir", "--runs", "100", "fresp", "--omega", "1:2:9",
        ]))
        .unwrap()
        .unwrap();
        assert_eq!((mc.units, mc.rows), (100, Some(100)));
        assert_eq!(
            campaign_size(&s(&["mc", "--runs", "9", "--worst-case"])).unwrap(),
            None
        );
        assert!(campaign_size(&s(&["fresp", "x.cir"])).is_err());
        assert_eq!(campaign_size(&s(&["duffing"])).unwrap(), None);
    }

    #[test]
    fn script_maps_tasks_to_shards() {
        let c = campaign(Path::new("/scratch/c 1"));
        let a = c.script(&[4, 5, 6]);
        assert!(a.contains("#SBATCH --array=0-2%4\n"), "{a}");
        assert!(a.contains("#SBATCH --partition=short\n#SBATCH --time=00:10:00\n"));
        assert!(a.contains("SHARD=$(( 4 + SLURM_ARRAY_TASK_ID ))\nN=7\nDIR='/scratch/c 1'\n"));
        assert!(a.contains("module load gcc\ncd /home/u/runs || exit 1\n"));
        assert!(a.contains(
            "/opt/resona/bin/resona fresp --shard \"$SHARD/$N\" -o \"$DIR/shards/shard-$SHARD.csv\" 'a b.cir' --omega 1:2:5 >"
        ));
        let b = c.script(&[2, 7]);
        assert!(
            b.contains("SHARDS=(2 7)\nSHARD=${SHARDS[$SLURM_ARRAY_TASK_ID]}\n"),
            "{b}"
        );
        assert_eq!(
            split_arrays(&[1, 2, 3, 4, 5, 6, 7], 3),
            vec![vec![1, 2, 3], vec![4, 5, 6], vec![7]]
        );
    }

    #[test]
    fn scheduler_output() {
        assert_eq!(
            parse_max_array_size("MaxJobCount = 10000\nMaxArraySize            = 1001\n"),
            Some(1001)
        );
        assert_eq!(parse_max_array_size("x = 1\n"), None);
        assert_eq!(parse_sbatch_id("1234\n").as_deref(), Some("1234"));
        assert_eq!(parse_sbatch_id("1234;big\n").as_deref(), Some("1234"));
        assert_eq!(parse_sbatch_id("sbatch: error"), None);
        let q = parse_squeue("12|0|RUNNING\n12|1|PENDING\n13|N/A|RUNNING\n");
        assert_eq!(q.len(), 2);
        assert_eq!(q[&("12".to_string(), 1)], QueueState::Pending);
        assert_eq!(q[&("12".to_string(), 0)], QueueState::Running);
        assert_eq!(shell_quote("it's"), "'it'\\''s'");
        assert_eq!(shell_quote(""), "''");
    }

    #[test]
    fn states_from_queue_and_files() {
        let dir = std::env::temp_dir().join(format!("resona-slurm-unit-{}", std::process::id()));
        for d in ["shards", "status", "logs"] {
            std::fs::create_dir_all(dir.join(d)).unwrap();
        }
        let mut c = campaign(&dir);
        c.shards = 5;
        c.submissions.push(Submission {
            job_id: "40".into(),
            script: dir.join("jobs/array-1.sbatch"),
            shards: vec![1, 2, 3, 4],
            submitted_unix: 0,
        });
        let good = "sample,x\n0,1\n";
        std::fs::write(c.result_path(1), good).unwrap();
        std::fs::write(c.result_path(2), "sample,x\n0,1").unwrap(); // torn
        std::fs::write(c.result_path(3), good).unwrap();
        std::fs::write(c.exit_path(3), "1\n").unwrap();
        std::fs::write(c.result_path(4), good).unwrap();
        let q = parse_squeue("40|3|PENDING\n");
        let st = shard_states(&c, Some(&q));
        assert_eq!(st[0], ShardState::Done);
        assert!(matches!(&st[1], ShardState::Failed(e) if e.contains("incomplete")));
        assert!(matches!(&st[2], ShardState::Failed(e) if e.starts_with("exit code 1")));
        assert_eq!(st[3], ShardState::Pending);
        assert!(matches!(&st[4], ShardState::Failed(e) if e.starts_with("never submitted")));
        assert_eq!(
            Counts::of(&st),
            Counts {
                done: 1,
                running: 0,
                pending: 1,
                failed: 3
            }
        );
        c.save().unwrap();
        assert_eq!(Campaign::load(&dir).unwrap(), c);
        std::fs::remove_dir_all(&dir).ok();
    }
}
