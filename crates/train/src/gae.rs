//! Generalised advantage estimation over `(steps, envs)` buffers, CleanRL's plain reversed loop.
//!
//! Layout: sample `(t, e)` is at index `t · envs + e`. `dones[t·envs + e]` says that the
//! episode of environment `e` ended *at* step `t` (terminated or truncated), so step `t + 1`
//! belongs to a new episode and nothing is bootstrapped across it:
//!
//! ```text
//! δ_t = r_t + γ · V_{t+1} · (1 − done_t) − V_t
//! A_t = δ_t + γ · λ · (1 − done_t) · A_{t+1}
//! ```
//!
//! with `V_T` the value of the observation after the last step (`last_values`).
//!
//! **Truncation is treated as termination**, as LTL2Action (torch-ac's `mask = 1 − done`) and
//! CleanRL's `ppo.py` do: at the time limit nothing is bootstrapped. The paper's episodes end
//! at the limit "with zero reward", so a truncated episode is, to the agent, an episode that
//! returned nothing more — the value of the final state is 0 by the MDP's definition.

/// Advantages and returns (`A + V`, the value targets) for `(steps, envs)` buffers.
///
/// `rewards`, `values` and `dones` hold `steps · envs` entries; `last_values` holds `envs`.
pub fn gae(
    rewards: &[f32],
    values: &[f32],
    dones: &[bool],
    last_values: &[f32],
    gamma: f32,
    lambda: f32,
) -> (Vec<f32>, Vec<f32>) {
    let envs = last_values.len();
    let n = rewards.len();
    debug_assert!(envs > 0 && n.is_multiple_of(envs));
    debug_assert_eq!(values.len(), n);
    debug_assert_eq!(dones.len(), n);
    let steps = n / envs.max(1);
    let mut advantages = vec![0.0f32; n];
    let mut last_gae = vec![0.0f32; envs];
    for t in (0..steps).rev() {
        for e in 0..envs {
            let i = t * envs + e;
            let next_value = if t + 1 == steps {
                last_values[e]
            } else {
                values[i + envs]
            };
            let mask = if dones[i] { 0.0 } else { 1.0 };
            let delta = rewards[i] + gamma * next_value * mask - values[i];
            last_gae[e] = delta + gamma * lambda * mask * last_gae[e];
            advantages[i] = last_gae[e];
        }
    }
    let returns = advantages.iter().zip(values).map(|(a, v)| a + v).collect();
    (advantages, returns)
}

/// `1 − Var(returns − values) / Var(returns)`, CleanRL's `explained_variance` (NaN when the
/// returns do not vary).
pub fn explained_variance(values: &[f32], returns: &[f32]) -> f32 {
    let var = |xs: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = xs.collect();
        let n = v.len().max(1) as f64;
        let mean = v.iter().sum::<f64>() / n;
        v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n
    };
    let var_y = var(&mut returns.iter().map(|&r| f64::from(r)));
    if var_y == 0.0 {
        return f32::NAN;
    }
    let var_diff = var(&mut returns
        .iter()
        .zip(values)
        .map(|(&r, &v)| f64::from(r) - f64::from(v)));
    (1.0 - var_diff / var_y) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[f32], b: &[f32]) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-5, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn three_steps_with_an_episode_end_in_the_middle() {
        // γ = 0.9, λ = 0.8; the episode ends at step 1, so step 2 starts a new one.
        // t=2: δ = 3 + 0.9·2.0 − 1.5 = 3.3                  A = 3.3
        // t=1: δ = 2 + 0 − 1.0 = 1.0 (done: no bootstrap)    A = 1.0
        // t=0: δ = 1 + 0.9·1.0 − 0.5 = 1.4                  A = 1.4 + 0.72·1.0 = 2.12
        let (adv, ret) = gae(
            &[1.0, 2.0, 3.0],
            &[0.5, 1.0, 1.5],
            &[false, true, false],
            &[2.0],
            0.9,
            0.8,
        );
        close(&adv, &[2.12, 1.0, 3.3]);
        close(&ret, &[2.62, 2.0, 4.8]);
    }

    #[test]
    fn environments_are_independent_columns() {
        // Two environments interleaved: each column equals its own single-env result.
        let (a, _) = gae(
            &[1.0, 2.0, 3.0],
            &[0.5, 1.0, 1.5],
            &[false, true, false],
            &[2.0],
            0.9,
            0.8,
        );
        let (b, _) = gae(
            &[0.0, -1.0, 0.5],
            &[0.1, 0.2, 0.3],
            &[true, false, false],
            &[-1.0],
            0.9,
            0.8,
        );
        let (both, _) = gae(
            &[1.0, 0.0, 2.0, -1.0, 3.0, 0.5],
            &[0.5, 0.1, 1.0, 0.2, 1.5, 0.3],
            &[false, true, true, false, false, false],
            &[2.0, -1.0],
            0.9,
            0.8,
        );
        close(&[both[0], both[2], both[4]], &a);
        close(&[both[1], both[3], both[5]], &b);
    }

    #[test]
    fn explained_variance_is_one_for_perfect_values() {
        assert!((explained_variance(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]) - 1.0).abs() < 1e-6);
        assert!(explained_variance(&[0.0; 3], &[1.0; 3]).is_nan());
        assert!(explained_variance(&[0.0; 3], &[1.0, 2.0, 3.0]).abs() < 1e-6);
    }
}
