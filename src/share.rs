//! One population across many processes: task `task` of `tasks` runs the founders k with
//! k mod tasks = task, into its own complete run directory `task-<I>-of-<N>` under the run's
//! directory; [`crate::merge`] joins them. Every cell's id and random stream derive from the run seed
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

#[cfg(test)]
mod tests {
    use super::*;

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
