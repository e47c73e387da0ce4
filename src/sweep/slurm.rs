//! Slurm job-array scripts for a sweep: `sweep.sbatch` (one array task per shard, task t running
//! shard t+1 of N), `merge.sbatch` (the merge, submitted with `--dependency=afterok` on the
//! array) and `submit.sh` (submits both). Shards whose part is already written for the same
//! spec hash are left out of the array, so after a failed task only that task runs again.

use super::runner::existing_part;
use super::types::Sweep;
use super::{Shard, SweepError};
use std::path::{Path, PathBuf};

/// What to write the scripts for.
#[derive(Debug, Clone)]
pub struct SlurmOptions {
    /// The `ricochet` binary the tasks run (absolute).
    pub binary: PathBuf,
    /// The spec file (absolute).
    pub spec: PathBuf,
    /// The output folder (absolute): scripts, `parts/`, `logs/`, `result.parquet`.
    pub out: PathBuf,
    /// Array tasks (shards).
    pub tasks: u64,
    /// `--samples` passed on to every task, when given.
    pub samples: Option<u64>,
    /// CPUs per task (the task's rayon threads).
    pub cpus_per_task: u32,
    /// Wall-time limit of a task (`--time`), when given.
    pub time: Option<String>,
    /// Partition (`--partition`), when given.
    pub partition: Option<String>,
}

/// The scripts and what they cover.
#[derive(Debug, Clone, PartialEq)]
pub struct SlurmScripts {
    /// (file name, text, executable) of every file to write into the output folder.
    pub files: Vec<(String, String, bool)>,
    /// The `--array` value (empty when every shard is already written).
    pub array: String,
    /// Shards already written for this spec (1-based), skipped.
    pub skipped: Vec<u64>,
}

/// Quotes a word for the shell.
fn sh(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// `0-2,5,7-8` from sorted task ids.
pub fn array_ranges(ids: &[u64]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < ids.len() {
        let mut j = i;
        while j + 1 < ids.len() && ids[j + 1] == ids[j] + 1 {
            j += 1;
        }
        out.push(if i == j {
            ids[i].to_string()
        } else {
            format!("{}-{}", ids[i], ids[j])
        });
        i = j + 1;
    }
    out.join(",")
}

fn text(p: &Path) -> Result<String, SweepError> {
    let s = p.to_string_lossy().into_owned();
    if s.chars()
        .any(|c| c.is_whitespace() || c == '\'' || c == '"')
    {
        return Err(SweepError::Usage(format!(
            "{s}: a path in an #SBATCH line cannot hold spaces or quotes; use another folder"
        )));
    }
    Ok(s)
}

/// Most array tasks (`--tasks`): one script line each; 2^64 - 1 never finished.
pub const MAX_TASKS: u64 = 100_000;
/// Most CPUs per task (`--cpus-per-task`).
pub const MAX_CPUS_PER_TASK: u32 = 1024;

/// Builds the scripts for `sweep` (loaded from `opt.spec` with `opt.samples`).
pub fn scripts(sweep: &Sweep, opt: &SlurmOptions) -> Result<SlurmScripts, SweepError> {
    if opt.tasks > MAX_TASKS {
        return Err(SweepError::Usage(format!(
            "--tasks {}: expected at most {MAX_TASKS}",
            opt.tasks
        )));
    }
    if opt.cpus_per_task > MAX_CPUS_PER_TASK {
        return Err(SweepError::Usage(format!(
            "--cpus-per-task {}: expected at most {MAX_CPUS_PER_TASK}",
            opt.cpus_per_task
        )));
    }
    if opt.tasks == 0 {
        return Err(SweepError::Usage(
            "--tasks 0: expected at least one task".into(),
        ));
    }
    if opt.cpus_per_task == 0 {
        return Err(SweepError::Usage(
            "--cpus-per-task 0: expected at least one".into(),
        ));
    }
    let out = text(&opt.out)?;
    let parts_dir = opt.out.join("parts");
    let mut missing = Vec::new();
    let mut skipped = Vec::new();
    for t in 0..opt.tasks {
        let shard = Shard {
            index: t + 1,
            count: opt.tasks,
        };
        match existing_part(sweep, shard, &parts_dir)? {
            Some(_) => skipped.push(t + 1),
            None => missing.push(t),
        }
    }
    let array = array_ranges(&missing);
    let hash = sweep.hash();
    let samples = opt
        .samples
        .map(|s| format!(" --samples {s}"))
        .unwrap_or_default();
    let mut head = format!(
        "#!/bin/bash\n# Written by `ricochet sweep slurm` for sweep {name}, spec hash {hash}.\n",
        name = sweep.name
    );
    if let Some(p) = &opt.partition {
        head.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    let bin = sh(&opt.binary.to_string_lossy());
    let spec = sh(&opt.spec.to_string_lossy());
    let mut run = head.clone();
    run.push_str(&format!(
        "# Task t runs shard t+1 of {n}; a shard whose part is already written for this spec is\n\
         # skipped by `sweep run` itself.\n\
         #SBATCH --job-name=ricochet-{name}\n\
         #SBATCH --array={array}\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --output={out}/logs/shard-%a.out\n",
        n = opt.tasks,
        name = sweep.name,
        cpus = opt.cpus_per_task,
    ));
    if let Some(t) = &opt.time {
        run.push_str(&format!("#SBATCH --time={t}\n"));
    }
    run.push_str(&format!(
        "set -euo pipefail\nexport RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-{cpus}}}\"\n\
         exec {bin} sweep run {spec} --shard \"$((SLURM_ARRAY_TASK_ID + 1))/{n}\" --out {parts}{samples} --quiet\n",
        cpus = opt.cpus_per_task,
        n = opt.tasks,
        parts = sh(&parts_dir.to_string_lossy()),
    ));
    let mut merge = head;
    merge.push_str(&format!(
        "# Submitted with --dependency=afterok on the array: runs once every shard has succeeded.\n\
         #SBATCH --job-name=ricochet-{name}-merge\n\
         #SBATCH --output={out}/logs/merge.out\n\
         set -euo pipefail\n\
         exec {bin} sweep merge {parts} --out {result}\n",
        name = sweep.name,
        parts = sh(&parts_dir.to_string_lossy()),
        result = sh(&opt.out.join("result.parquet").to_string_lossy()),
    ));
    let submit = if array.is_empty() {
        "#!/bin/bash\n# Every shard is written: only the merge is left.\nset -euo pipefail\n\
         cd \"$(dirname \"$0\")\"\nmerge=$(sbatch --parsable merge.sbatch)\n\
         echo \"merge job ${merge%%;*}\"\n"
            .to_string()
    } else {
        "#!/bin/bash\n# Submits the array, then the merge to run after every task succeeded.\n\
         set -euo pipefail\ncd \"$(dirname \"$0\")\"\nmkdir -p logs parts\n\
         array=$(sbatch --parsable sweep.sbatch)\narray=${array%%;*}\n\
         merge=$(sbatch --parsable --dependency=afterok:\"$array\" merge.sbatch)\n\
         echo \"array job $array, merge job ${merge%%;*} (after the array succeeds)\"\n"
            .to_string()
    };
    let mut files = vec![
        ("merge.sbatch".to_string(), merge, false),
        ("submit.sh".to_string(), submit, true),
    ];
    if !array.is_empty() {
        files.insert(0, ("sweep.sbatch".to_string(), run, false));
    }
    Ok(SlurmScripts {
        files,
        array,
        skipped,
    })
}

/// Writes the scripts into `opt.out` (each atomically) and makes `logs/` and `parts/`.
pub fn write(opt: &SlurmOptions, s: &SlurmScripts) -> Result<(), SweepError> {
    let werr = |path: &Path, source| {
        SweepError::Io(crate::io::IoError::Write {
            path: path.to_path_buf(),
            source,
        })
    };
    for sub in ["logs", "parts"] {
        let d = opt.out.join(sub);
        std::fs::create_dir_all(&d).map_err(|e| werr(&d, e))?;
    }
    for (name, body, exec) in &s.files {
        let p = opt.out.join(name);
        crate::io::write_atomic(&p, body.as_bytes())?;
        #[cfg(unix)]
        if *exec {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755))
                .map_err(|e| werr(&p, e))?;
        }
    }
    let stale = opt.out.join("sweep.sbatch");
    if s.array.is_empty() && stale.exists() {
        std::fs::remove_file(&stale).map_err(|e| werr(&stale, e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_ranges_compress_runs() {
        assert_eq!(array_ranges(&[0, 1, 2]), "0-2");
        assert_eq!(array_ranges(&[1, 3, 4, 7]), "1,3-4,7");
        assert_eq!(array_ranges(&[]), "");
    }

    #[test]
    fn words_are_quoted_for_the_shell() {
        assert_eq!(sh("a b"), "'a b'");
        assert_eq!(sh("it's"), "'it'\\''s'");
    }
}
