//! The bytes a helper is sent and answers: a request (the current parameters and one shard's
//! samples, formulas in LTL2Action's prefix form) and a shard's gradient (per parameter its
//! values or none, then the five loss terms), in [`Writer`]'s little-endian layout. Reading
//! either checks every count against the policy and the bounds before it allocates.

use siams_spec::SPEC_DIM;

use super::{ShardGradient, ShardSamples};
use crate::TrainError;
use crate::bytes::{Reader, Writer};

impl ShardGradient {
    /// The answer's bytes.
    pub(super) fn encode(&self) -> Vec<u8> {
        let mut w = Writer::default();
        w.count(self.grads.len());
        for g in &self.grads {
            match g {
                None => w.u64(u64::MAX),
                Some(values) => {
                    w.count(values.len());
                    w.floats(values);
                }
            }
        }
        w.floats(&self.terms);
        w.0
    }

    /// Reads [`ShardGradient::encode`]'s bytes for a policy of `params` parameters.
    pub fn decode(bytes: &[u8], params: usize) -> Result<ShardGradient, TrainError> {
        let mut r = Reader::new(bytes, "a shard's gradient");
        let count = r.count(params)?;
        let mut grads = Vec::with_capacity(count);
        for _ in 0..count {
            let n = r.u64()?;
            grads.push(if n == u64::MAX {
                None
            } else {
                let n = usize::try_from(n).unwrap_or(usize::MAX);
                Some(r.floats(n)?)
            });
        }
        let t = r.floats(5)?;
        r.finish()?;
        Ok(ShardGradient {
            grads,
            terms: [t[0], t[1], t[2], t[3], t[4]],
        })
    }
}

/// A request's bytes: the parameters (from [`parameters`]) and the shard's samples.
pub(crate) fn encode_request(params: &[Vec<f32>], s: &ShardSamples) -> Vec<u8> {
    let mut w = Writer::default();
    w.count(params.len());
    for p in params {
        w.count(p.len());
        w.floats(p);
    }
    let n = s.len();
    w.count(n);
    w.count(s.minibatch);
    w.count(s.obs_len);
    w.u64(u64::from(!s.pixels.is_empty()));
    if s.pixels.is_empty() {
        w.floats(&s.states);
    } else {
        w.0.extend_from_slice(&s.pixels);
    }
    w.floats(s.specs.as_flattened());
    for next in &s.next {
        w.u64(next.map_or(u64::MAX, |i| i as u64));
    }
    w.count(s.formulas.len());
    for text in &s.formulas {
        w.count(text.len());
        w.0.extend_from_slice(text.as_bytes());
    }
    for &f in &s.formula_of {
        w.count(f);
    }
    let r = &s.rows;
    w.count(r.action_dim);
    if r.action_dim == 0 {
        for &a in &r.actions {
            w.u64(u64::from(a));
        }
    } else {
        w.floats(&r.continuous);
    }
    for rows in [&r.old_log_prob, &r.old_value, &r.advantages, &r.returns] {
        w.floats(rows);
    }
    w.0
}

/// Reads `encode_request`'s bytes (`params` parameters expected, each at most its size in
/// `sizes`).
pub(super) fn decode_request(
    bytes: &[u8],
    sizes: &[usize],
) -> Result<(Vec<Vec<f32>>, ShardSamples), TrainError> {
    let mut r = Reader::new(bytes, "a shard's request");
    let count = r.count(sizes.len())?;
    if count != sizes.len() {
        return Err(TrainError::Mismatch(format!(
            "a shard's request has {count} parameters, the policy {}",
            sizes.len()
        )));
    }
    let mut params = Vec::with_capacity(count);
    for &size in sizes {
        let n = r.count(size)?;
        if n != size {
            return Err(TrainError::Mismatch(format!(
                "a shard's request gives a parameter {n} values where the policy has {size}"
            )));
        }
        params.push(r.floats(n)?);
    }
    let n = r.count(crate::MAX_BATCH)?;
    let minibatch = r.count(crate::MAX_BATCH)?;
    let obs_len = r.count(1 << 24)?;
    let pixels = r.u64()? != 0;
    let values = n
        .checked_mul(obs_len)
        .ok_or_else(|| TrainError::Corrupted("a shard's request is too large".to_owned()))?;
    let mut s = ShardSamples {
        obs_len,
        minibatch,
        ..ShardSamples::default()
    };
    if pixels {
        s.pixels = r.take(values)?.to_vec();
    } else {
        s.states = r.floats(values)?;
    }
    s.specs = r
        .floats(n * SPEC_DIM)?
        .chunks_exact(SPEC_DIM)
        .map(|c| std::array::from_fn(|i| c[i]))
        .collect();
    for _ in 0..n {
        let v = r.u64()?;
        s.next
            .push((v != u64::MAX).then(|| usize::try_from(v).unwrap_or(usize::MAX)));
    }
    let distinct = r.count(n)?;
    for _ in 0..distinct {
        let len = r.count(1 << 20)?;
        let text = std::str::from_utf8(r.take(len)?)
            .map_err(|_| TrainError::Corrupted("a shard's formula is not UTF-8".to_owned()))?;
        s.formulas.push(text.to_owned());
    }
    for _ in 0..n {
        let f = r.count(distinct.saturating_sub(1))?;
        s.formula_of.push(f);
    }
    let rows = &mut s.rows;
    rows.action_dim = r.count(1 << 16)?;
    if rows.action_dim == 0 {
        for _ in 0..n {
            rows.actions
                .push(u32::try_from(r.u64()?).unwrap_or(u32::MAX));
        }
    } else {
        rows.continuous = r.floats(n * rows.action_dim)?;
    }
    rows.old_log_prob = r.floats(n)?;
    rows.old_value = r.floats(n)?;
    rows.advantages = r.floats(n)?;
    rows.returns = r.floats(n)?;
    r.finish()?;
    Ok((params, s))
}
