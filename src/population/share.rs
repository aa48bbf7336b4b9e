//! One population across many processes: task `task` of `tasks` runs the founders k with k mod
//! tasks = task, into its own complete run directory `task-<I>-of-<N>` under the run's directory;
//! [`crate::study::merge`] joins them. Every cell's id and random stream derive from the run seed
//! and its lineage alone, so the split does not change any cell.

use serde::{Deserialize, Serialize};

use crate::error::Error;

/// This process's share of the founders.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Share {
    pub task: usize,
    pub tasks: usize,
}

impl Share {
    /// The share asked for: `--task` and `--tasks` when given, or else the Slurm array's task index
    /// (counted from `SLURM_ARRAY_TASK_MIN`) and `SLURM_ARRAY_TASK_COUNT`, read through `env`; none
    /// when neither is set. A missing task is 0 and a missing count 1; a task not below the count
    /// is refused, naming `--task`.
    pub fn requested(
        task: Option<usize>,
        tasks: Option<usize>,
        env: impl Fn(&str) -> Option<String>,
    ) -> Result<Option<Share>, Error> {
        let number = |k: &str| env(k).and_then(|v| v.parse::<usize>().ok());
        let slurm_task = || {
            Some(
                number("SLURM_ARRAY_TASK_ID")?
                    .wrapping_sub(number("SLURM_ARRAY_TASK_MIN").unwrap_or(0)),
            )
        };
        let (task, tasks) =
            (task.or_else(slurm_task), tasks.or_else(|| number("SLURM_ARRAY_TASK_COUNT")));
        if task.is_none() && tasks.is_none() {
            return Ok(None);
        }
        let share = Share { task: task.unwrap_or(0), tasks: tasks.unwrap_or(1) };
        if share.task >= share.tasks {
            let reason =
                format!("--task {} must be below --tasks {}", share.task as isize, share.tasks);
            return Err(Error::Usage { flag: "--task".into(), reason });
        }
        Ok(Some(share))
    }

    /// Whether founder number `k` (0-based) is this share's.
    pub fn takes(&self, k: u32) -> bool {
        self.takes_index(k as usize)
    }

    /// Whether the task with index `k` (0-based) of a list divided among the shares is this one's.
    pub fn takes_index(&self, k: usize) -> bool {
        k % self.tasks == self.task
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_win_over_the_slurm_array_which_counts_from_its_minimum() {
        let slurm = |k: &str| match k {
            "SLURM_ARRAY_TASK_ID" => Some("7".to_owned()),
            "SLURM_ARRAY_TASK_MIN" => Some("4".to_owned()),
            "SLURM_ARRAY_TASK_COUNT" => Some("4".to_owned()),
            _ => None,
        };
        let share = |task, tasks| Some(Share { task, tasks });
        assert_eq!(Share::requested(None, None, slurm).unwrap(), share(3, 4));
        assert_eq!(Share::requested(Some(0), Some(2), slurm).unwrap(), share(0, 2));
        assert_eq!(Share::requested(None, None, |_| None).unwrap(), None);
        assert!(Share::requested(Some(1), None, |_| None)
            .unwrap_err()
            .to_string()
            .contains("--task"));
        let below_min = |k: &str| match k {
            "SLURM_ARRAY_TASK_ID" => Some("3".to_owned()),
            "SLURM_ARRAY_TASK_MIN" => Some("4".to_owned()),
            _ => None,
        };
        assert!(
            Share::requested(None, Some(3), below_min).is_err(),
            "an id below the minimum is refused"
        );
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
