//! One population across many processes: task `task` of `tasks` runs the founders k with
//! k mod tasks = task, into its own complete run directory `task-<I>-of-<N>` under the run's
//! directory; [`crate::study::merge`] joins them. Every cell's id and random stream derive from the run seed
//! and its lineage alone, so the split does not change any cell.

use serde::{Deserialize, Serialize};

/// This process's share of the founders.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Share {
    pub task: usize,
    pub tasks: usize,
}

impl Share {
    /// Whether founder number `k` (0-based) is this share's.
    pub fn takes(&self, k: u32) -> bool {
        k as usize % self.tasks == self.task
    }

    /// The share's directory under the run's directory.
    pub fn dir_name(&self) -> String {
        format!("task-{}-of-{}", self.task, self.tasks)
    }

    /// The share a directory name `task-<I>-of-<N>` stands for.
    pub fn parse(name: &str) -> Option<Share> {
        let (task, tasks) = name.strip_prefix("task-")?.split_once("-of-")?;
        let share = Share { task: task.parse().ok()?, tasks: tasks.parse().ok()? };
        (share.task < share.tasks && share.dir_name() == name).then_some(share)
    }
}

/// The task and task count asked for: `--task` and `--tasks` when given, or else the Slurm array's
/// task index (counted from `SLURM_ARRAY_TASK_MIN`; one below it wraps to a task the caller refuses
/// as out of range) and `SLURM_ARRAY_TASK_COUNT`, read through `env`.
pub fn requested(
    task: Option<usize>,
    tasks: Option<usize>,
    env: impl Fn(&str) -> Option<String>,
) -> (Option<usize>, Option<usize>) {
    let number = |k: &str| env(k).and_then(|v| v.parse::<usize>().ok());
    let task =
        task.or_else(|| Some(number("SLURM_ARRAY_TASK_ID")?.wrapping_sub(number("SLURM_ARRAY_TASK_MIN").unwrap_or(0))));
    (task, tasks.or_else(|| number("SLURM_ARRAY_TASK_COUNT")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_win_over_the_slurm_array_which_counts_from_its_minimum() {
        let slurm = |k: &str| match k {
            "SLURM_ARRAY_TASK_ID" => Some("7".to_owned()),
            "SLURM_ARRAY_TASK_MIN" => Some("4".to_owned()),
            "SLURM_ARRAY_TASK_COUNT" => Some("3".to_owned()),
            _ => None,
        };
        assert_eq!(requested(None, None, slurm), (Some(3), Some(3)));
        assert_eq!(requested(Some(0), Some(2), slurm), (Some(0), Some(2)));
        assert_eq!(requested(None, None, |_| None), (None, None));
        assert_eq!(requested(None, None, |k| (k == "SLURM_ARRAY_TASK_ID").then(|| "2".to_owned())), (Some(2), None));
    }

    #[test]
    fn shares_partition_the_founders_and_name_their_directories() {
        let shares: Vec<Share> = (0..3).map(|task| Share { task, tasks: 3 }).collect();
        for k in 0..10 {
            assert_eq!(shares.iter().filter(|s| s.takes(k)).count(), 1, "founder {k}");
        }
        assert_eq!(Share::parse("task-2-of-3"), Some(shares[2]));
        for bad in ["task-3-of-3", "task-02-of-3", "task-1", "k3=0.3"] {
            assert_eq!(Share::parse(bad), None, "{bad}");
        }
    }
}
