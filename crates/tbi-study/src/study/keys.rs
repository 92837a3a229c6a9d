//! Stable job keys and seeds: a hash of a job's parameters and sample index, and the
//! roughness seed of a sample (common random numbers).

use rand::RngCore;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::{Map, Value};
use sha2::{Digest, Sha256};

/// Derived roughness seed of sample `i`: the first word of ChaCha8 stream `i` of the study seed.
pub fn sample_seed(study_seed: u64, sample: u64) -> u64 {
    let mut r = ChaCha8Rng::seed_from_u64(study_seed);
    r.set_stream(sample);
    r.next_u64()
}

/// Stable key of a job: sha256 of its canonical parameters and sample, 16 hex digits.
pub fn job_key(params: &Map<String, Value>, sample: u64) -> String {
    job_key_random(params, sample, &Map::new())
}

/// Stable key of a job with random design parameters, given what fixes their values
/// (`Study::random_identity`): without any, the same as [`job_key`]; with them, a changed
/// distribution, design or hypercube gives new jobs.
pub fn job_key_random(
    params: &Map<String, Value>,
    sample: u64,
    random: &Map<String, Value>,
) -> String {
    let canon = if random.is_empty() {
        serde_json::json!({ "params": params, "sample": sample })
    } else {
        serde_json::json!({ "params": params, "random": random, "sample": sample })
    };
    let digest = Sha256::digest(canon.to_string().as_bytes());
    digest[..8].iter().map(|b| format!("{b:02x}")).collect()
}

pub(crate) fn hash_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}
