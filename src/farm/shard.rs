//! `--shard I/N` and `--shard auto/N`: which shard this process renders, and
//! the sample range of shard I of N.

use crate::film::SAMPLE_BLOCK;

/// Where the shard index came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardSource {
    /// Given on the command line.
    Flag,
    /// `JOB_COMPLETION_INDEX` (a Kubernetes Indexed Job).
    Kubernetes,
    /// `SLURM_ARRAY_TASK_ID` (a Slurm array job), minus `SLURM_ARRAY_TASK_MIN`.
    Slurm,
}

impl ShardSource {
    pub fn describe(self) -> &'static str {
        match self {
            ShardSource::Flag => "--shard",
            ShardSource::Kubernetes => "JOB_COMPLETION_INDEX (Kubernetes Indexed Job)",
            ShardSource::Slurm => "SLURM_ARRAY_TASK_ID (Slurm array)",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
    pub source: ShardSource,
}

/// Parses `I/N` or `auto/N`; `env` reads an environment variable.
pub fn parse_shard(spec: &str, env: &dyn Fn(&str) -> Option<String>) -> Result<Shard, String> {
    let (i, n) = spec.split_once('/').ok_or_else(|| format!("--shard `{spec}`: expected I/N (e.g. 0/4) or auto/N"))?;
    let count: u32 = n.trim().parse().ok().filter(|&n| n >= 1).ok_or_else(|| format!("--shard `{spec}`: N must be a whole number ≥ 1"))?;
    let (index, source) = if i.trim() == "auto" {
        if let Some(v) = env("JOB_COMPLETION_INDEX") {
            let idx = v.trim().parse::<u32>().map_err(|_| format!("--shard auto: JOB_COMPLETION_INDEX = `{v}` is not a whole number"))?;
            (idx, ShardSource::Kubernetes)
        } else if let Some(v) = env("SLURM_ARRAY_TASK_ID") {
            let id = v.trim().parse::<u32>().map_err(|_| format!("--shard auto: SLURM_ARRAY_TASK_ID = `{v}` is not a whole number"))?;
            let min = match env("SLURM_ARRAY_TASK_MIN") {
                Some(m) => m.trim().parse::<u32>().map_err(|_| format!("--shard auto: SLURM_ARRAY_TASK_MIN = `{m}` is not a whole number"))?,
                None => 0,
            };
            let idx = id.checked_sub(min).ok_or_else(|| format!("--shard auto: SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}"))?;
            (idx, ShardSource::Slurm)
        } else {
            return Err("--shard auto: neither JOB_COMPLETION_INDEX (Kubernetes Indexed Job) nor SLURM_ARRAY_TASK_ID (Slurm array) is set; give the index: --shard I/N".into());
        }
    } else {
        let idx = i.trim().parse::<u32>().map_err(|_| format!("--shard `{spec}`: I must be a whole number or `auto`"))?;
        (idx, ShardSource::Flag)
    };
    if index >= count {
        return Err(format!("--shard: index {index} (from {}) is not below the shard count {count}; indices run 0 .. {}", source.describe(), count - 1));
    }
    Ok(Shard { index, count, source })
}

/// First sample of shard `i` of `n` for `spp` samples: the shards split the
/// blocks of [`SAMPLE_BLOCK`] samples as evenly as they can, shard `i`
/// starting at block ⌊i·blocks/N⌋. When spp is a multiple of the block this
/// is I·spp/N rounded down to a block (exactly I·spp/N whenever spp/N is a
/// multiple of the block).
fn boundary(spp: u32, i: u32, n: u32) -> u32 {
    let blocks = spp.div_ceil(SAMPLE_BLOCK) as u64;
    ((i as u64 * blocks / n as u64) * SAMPLE_BLOCK as u64).min(spp as u64) as u32
}

/// The sample range `start .. end` of shard `i` of `n`.
pub fn shard_range(spp: u32, i: u32, n: u32) -> Result<(u32, u32), String> {
    let blocks = spp.div_ceil(SAMPLE_BLOCK);
    if n > blocks {
        return Err(format!(
            "--shard {i}/{n}: {spp} spp are {blocks} block(s) of {SAMPLE_BLOCK} samples, and shards are made of whole blocks: at most {blocks} shard(s)"
        ));
    }
    let (s, e) = (boundary(spp, i, n), boundary(spp, i + 1, n));
    if s >= e {
        return Err(format!("--shard {i}/{n}: this shard would hold no samples (spp {spp}); use fewer shards"));
    }
    Ok((s, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env_of(vars: &'static [(&'static str, &'static str)]) -> impl Fn(&str) -> Option<String> {
        move |k| vars.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
    }

    #[test]
    fn ranges_tile_the_samples() {
        for &(spp, n) in &[(512u32, 4u32), (512, 3), (100, 7), (16, 1), (17, 2), (4096, 32)] {
            let mut next = 0;
            for i in 0..n {
                let (s, e) = shard_range(spp, i, n).unwrap();
                assert_eq!(s, next);
                assert!(s % SAMPLE_BLOCK == 0 && e > s);
                next = e;
            }
            assert_eq!(next, spp);
        }
        assert_eq!(shard_range(512, 1, 4).unwrap(), (128, 256));
        assert!(shard_range(16, 0, 2).is_err());
    }

    #[test]
    fn parse_from_flag_and_environment() {
        let none = env_of(&[]);
        assert_eq!(parse_shard("2/4", &none).unwrap(), Shard { index: 2, count: 4, source: ShardSource::Flag });
        assert!(parse_shard("4/4", &none).is_err());
        assert!(parse_shard("auto/4", &none).unwrap_err().contains("JOB_COMPLETION_INDEX"));
        let k8s = env_of(&[("JOB_COMPLETION_INDEX", "3")]);
        assert_eq!(parse_shard("auto/4", &k8s).unwrap().source, ShardSource::Kubernetes);
        let slurm = env_of(&[("SLURM_ARRAY_TASK_ID", "5"), ("SLURM_ARRAY_TASK_MIN", "4")]);
        assert_eq!(parse_shard("auto/4", &slurm).unwrap(), Shard { index: 1, count: 4, source: ShardSource::Slurm });
        assert!(parse_shard("x/4", &none).is_err());
        assert!(parse_shard("1/0", &none).is_err());
        assert!(parse_shard("3", &none).is_err());
    }
}
