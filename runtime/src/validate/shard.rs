//! `--shard K/N`: a stable part of a batch, so that a large batch spreads
//! over many machines and the parts merge into the whole.
//!
//! A run belongs to a shard by a hash of its program's and cell's names
//! (as given on the command line) and its seed, not by its place in the
//! batch: adding a program does not move the other runs between shards.

use crate::hash::fnv1a_64;

/// The K-th (1-based) of N parts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

/// Why `K/N` is not a shard.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShardError {
    #[error("`{text}` is not K/N (two whole numbers, e.g. 2/3)")]
    Form { text: String },
    #[error("shard {index}/{count}: K must be between 1 and N")]
    Range { index: u32, count: u32 },
}

impl Shard {
    pub fn parse(text: &str) -> Result<Shard, ShardError> {
        let form = || ShardError::Form {
            text: text.to_string(),
        };
        let (k, n) = text.split_once('/').ok_or_else(form)?;
        let index: u32 = k.trim().parse().map_err(|_| form())?;
        let count: u32 = n.trim().parse().map_err(|_| form())?;
        if index == 0 || count == 0 || index > count {
            return Err(ShardError::Range { index, count });
        }
        Ok(Shard { index, count })
    }

    /// Whether the run (program, cell, seed) is this shard's.
    pub fn takes(&self, program: &str, cell: &str, seed: u64) -> bool {
        shard_of(program, cell, seed, self.count) == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The shard (1..=count) of a run.
pub fn shard_of(program: &str, cell: &str, seed: u64, count: u32) -> u32 {
    let mut key = Vec::with_capacity(program.len() + cell.len() + 10);
    key.extend_from_slice(program.as_bytes());
    key.push(0);
    key.extend_from_slice(cell.as_bytes());
    key.push(0);
    key.extend_from_slice(&seed.to_le_bytes());
    (fnv1a_64(&key) % u64::from(count.max(1))) as u32 + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_refuses() {
        assert_eq!(Shard::parse("2/3"), Ok(Shard { index: 2, count: 3 }));
        assert!(matches!(Shard::parse("0/3"), Err(ShardError::Range { .. })));
        assert!(matches!(Shard::parse("4/3"), Err(ShardError::Range { .. })));
        assert!(matches!(Shard::parse("a/3"), Err(ShardError::Form { .. })));
        assert!(matches!(Shard::parse("3"), Err(ShardError::Form { .. })));
    }

    #[test]
    fn every_run_is_in_exactly_one_shard_and_they_share_the_load() {
        let mut counts = [0u32; 3];
        for seed in 1..=300 {
            let owners: Vec<u32> = (1..=3)
                .filter(|&k| Shard { index: k, count: 3 }.takes("a.lm", "cell.toml", seed))
                .collect();
            assert_eq!(owners.len(), 1);
            counts[owners[0] as usize - 1] += 1;
        }
        assert!(counts.iter().all(|&c| c > 70), "{counts:?}");
    }
}
