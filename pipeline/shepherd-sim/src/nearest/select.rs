//! The `n` smallest of a few dozen candidate keys, guided by a guess of where the n-th
//! lies.
//!
//! An agent's neighbours change little from one step to the next, so the key just above
//! its n-th neighbour last step nearly splits this step's candidates at n. One pass puts
//! the candidates below the guess in front; when that leaves n, the set is found, and when
//! it leaves a few too many or too few, as many passes for the largest (or smallest) fix
//! it. Only a guess far off falls back to `select_nth_unstable`. The set is the n smallest
//! whatever the guess, so the guess changes speed, never a result. At N = 150, n = 29 the
//! general selection was a quarter of a step (docs/performance.md).

use super::Key;

/// Off by more than this many, the guessed split falls back to `select_nth_unstable`.
const FIX_UP_PASSES: usize = 3;

/// Rearranges `keys` so that its first `n` (`1 ≤ n ≤ keys.len()`) are its `n` smallest,
/// in no particular order, using `scratch` for the candidates at or above `guess`.
/// Returns a key just above the n-th smallest: below it are exactly the `n` chosen, so it
/// is the guess that would split these same keys at once.
pub(super) fn smallest(keys: &mut [Key], n: usize, guess: Key, scratch: &mut Vec<Key>) -> Key {
    debug_assert!(n >= 1 && n <= keys.len(), "n = {n} of {}", keys.len());
    let m = keys.len();
    if scratch.len() < m {
        scratch.resize(m, 0);
    }
    // Without a branch on the comparison: each key is written to both sides and kept on
    // one. Writing keys[below] never overtakes the key being read (below ≤ k).
    let (mut below, mut above) = (0, 0);
    for k in 0..m {
        let key = keys[k];
        let lower = key < guess;
        keys[below] = key;
        scratch[above] = key;
        below += usize::from(lower);
        above += usize::from(!lower);
    }
    keys[below..].copy_from_slice(&scratch[..above]);
    if below > n {
        // Drop the largest of the front until n are left.
        let front = &mut keys[..below];
        if below - n <= FIX_UP_PASSES {
            let mut len = below;
            let mut dropped = guess;
            while len > n {
                let at = position_of_max(&front[..len]);
                dropped = front[at];
                front.swap(at, len - 1);
                len -= 1;
            }
            // Every chosen key is below the last one dropped, the (n + 1)-th.
            dropped
        } else {
            front.select_nth_unstable(n - 1);
            front[n - 1] + 1
        }
    } else if below < n {
        // Take the smallest of the rest until there are n.
        let rest = &mut keys[below..];
        let wanted = n - below;
        if wanted <= FIX_UP_PASSES {
            for k in 0..wanted {
                let at = k + position_of_min(&rest[k..]);
                rest.swap(k, at);
            }
        } else {
            rest.select_nth_unstable(wanted - 1);
        }
        rest[wanted - 1] + 1
    } else {
        guess
    }
}

fn position_of_max(keys: &[Key]) -> usize {
    let mut at = 0;
    for (k, &key) in keys.iter().enumerate().skip(1) {
        if key > keys[at] {
            at = k;
        }
    }
    at
}

fn position_of_min(keys: &[Key]) -> usize {
    let mut at = 0;
    for (k, &key) in keys.iter().enumerate().skip(1) {
        if key < keys[at] {
            at = k;
        }
    }
    at
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::strategy::Strategy;

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(500))]
        /// Whatever the guess, the first n are the n smallest, and the returned key splits
        /// the same keys at n.
        #[test]
        fn the_first_n_are_the_n_smallest_for_any_guess(
            mut keys in proptest::collection::btree_set(0u128..10_000, 1..200)
                .prop_map(|s| s.into_iter().collect::<Vec<_>>()),
            order in proptest::collection::vec(0usize..1000, 200),
            share in 0.0f64..1.0,
            guess in 0u128..10_001,
        ) {
            let m = keys.len();
            for (k, &o) in order.iter().take(m).enumerate() {
                keys.swap(k, o % m);
            }
            let n = 1 + ((m - 1) as f64 * share) as usize;
            let mut sorted = keys.clone();
            sorted.sort_unstable();
            let mut scratch = Vec::new();
            let split = smallest(&mut keys, n, guess, &mut scratch);
            let mut chosen = keys[..n].to_vec();
            chosen.sort_unstable();
            proptest::prop_assert_eq!(&chosen, &sorted[..n]);
            proptest::prop_assert_eq!(sorted.iter().filter(|&&k| k < split).count(), n);
            let mut again = sorted.clone();
            again.reverse();
            smallest(&mut again, n, split, &mut scratch);
            let mut chosen_again = again[..n].to_vec();
            chosen_again.sort_unstable();
            proptest::prop_assert_eq!(&chosen_again, &sorted[..n]);
        }
    }
}
