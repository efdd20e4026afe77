//! The neighbour sums of Eq. 2 over the sorted slots: each sheep's summed cohesion offsets
//! from the SIMD sweeps (four sheep at a time where they share their rows), and the close
//! pairs `(s, t)`, `s < t`, in slot order, for the separation pass.

use super::close::{self, close_flags};
use super::sweeps::{groups, pair, GroupSweep, RowSums, Sweep, GROUP, GROUP_MASKS, LANES};
use super::ROWS;
use crate::geometry::Vec2;
use crate::simd::SupportedSimd;
use std::ops::Range;

/// The neighbour sums of Eq. 2 for one sheep over rows of sorted slots that hold every
/// sheep within reach (and the sheep itself, which adds nothing). Cohesion,
/// `unit(mean of neighbours − P_i)`, is the unit of the summed offsets `Σ (P_j − P_i)`, so
/// the mean's 1/count is never needed; each sheep sweeps its whole neighbourhood and writes
/// nothing shared, so the sweeps never wait on each other's stores. Separation sums
/// `unit(P_i − P_j)`; its square root and division are the costly part, so each close pair
/// is taken once, from its lower slot, and adds to both sheep with opposite signs.
pub(super) struct PairForces<'a> {
    /// Positions by sorted slot, padded as [`SheepKernel`]'s.
    pub(super) xs: &'a [f64],
    pub(super) ys: &'a [f64],
    pub(super) order: &'a [u32],
    /// Per sorted slot: the summed separation directions.
    pub(super) away: &'a mut [Vec2],
    /// Per chunk of [`LANES`] slots of the current row: which lanes are within R_ππ (room
    /// for [`GROUP`] sweeps of the longest row, sheep after sheep).
    pub(super) close_masks: &'a mut [u8],
    /// The close pairs `(s, t)`, `s < t` ([`sweeps::pair`]), in the order the sweeps found
    /// them: by `s`, so the pairs of one slot are consecutive. The first `pairs_found`
    /// entries; the buffer only grows, so a step neither allocates nor clears it.
    pub(super) close_pairs: &'a mut Vec<u64>,
    /// A gathered flock's words of flags ([`close_flags`]); the buffer only grows.
    pub(super) close_words: &'a mut Vec<u64>,
    pub(super) pairs_found: usize,
    pub(super) r_cohesion2: f64,
    pub(super) r_separation2: f64,
    pub(super) simd: SupportedSimd,
}

impl PairForces<'_> {
    /// The summed cohesion offsets of slot `s` over `rows`, row after row; the close pairs
    /// of `s` with higher slots go to `close_pairs`.
    #[inline]
    pub(super) fn of_slot(
        &mut self,
        s: usize,
        rows: impl IntoIterator<Item = Range<usize>>,
    ) -> Vec2 {
        let mut offsets = Vec2::ZERO;
        for row in rows {
            if row.is_empty() {
                continue;
            }
            let sums = self.cohesion_row(s, row.clone());
            offsets += Vec2::new(sums.x, sums.y);
            if sums.any_close && row.end > s + 1 {
                self.separation_row(s, row);
            }
        }
        offsets
    }

    /// [`Self::of_slot`] for each slot of a grid `cell`, whose slots share their `rows`, the
    /// sums written to `offsets`: [`GROUP`] slots at a time where every row fits a group
    /// sweep, one by one otherwise.
    pub(super) fn of_cell(
        &mut self,
        cell: Range<usize>,
        rows: &[Range<usize>; ROWS],
        offsets: &mut [Vec2],
    ) {
        let fits = rows.iter().all(|r| r.len().div_ceil(LANES) <= GROUP_MASKS);
        if !fits || cell.len() < GROUP {
            for s in cell {
                offsets[s] = self.of_slot(s, rows.iter().cloned());
            }
            return;
        }
        self.grouped(cell, |forces, first, skip| {
            forces.of_group(first, skip, rows, offsets)
        });
    }

    /// Calls `group(self, first, skip)` for groups of [`GROUP`] slots that cover `slots`
    /// (at least [`GROUP`] of them) in order, the last ending at `slots.end` and repeating
    /// the `skip` slots before it that the group before did (each sheep's sums are those of
    /// its own sweep, whatever group it is in).
    pub(super) fn grouped(
        &mut self,
        slots: Range<usize>,
        mut group: impl FnMut(&mut Self, usize, usize),
    ) {
        for (first, skip) in groups(slots) {
            group(self, first, skip);
        }
    }

    /// [`Self::of_slot`] for the [`GROUP`] slots from `first` over their shared `rows`
    /// (each of at most [`GROUP_MASKS`] chunks), the offsets of those from `first + skip`
    /// on written to `offsets` (the others were done by the group before). The sweeps only
    /// read positions, so running them first leaves the close pairs in slot order.
    fn of_group(
        &mut self,
        first: usize,
        skip: usize,
        rows: &[Range<usize>; ROWS],
        offsets: &mut [Vec2],
    ) {
        // Per row, per sheep of the group (an empty row sums to nothing and flags nothing).
        let sums: [[Vec2; GROUP]; ROWS] = std::array::from_fn(|r| {
            if rows[r].is_empty() {
                [Vec2::ZERO; GROUP]
            } else {
                self.sweep_group(first, &rows[r], r)
            }
        });
        let reach: usize = rows.iter().map(|row| row.len()).sum();
        self.reserve_pairs(GROUP * reach);
        let (masks, found_pairs) = (&self.close_masks[..], &mut self.close_pairs[..]);
        let mut found = self.pairs_found;
        for (k, s) in (first..first + GROUP).enumerate().skip(skip) {
            let mut offset = Vec2::ZERO;
            for (r, (row, row_sums)) in rows.iter().zip(&sums).enumerate() {
                if !row.is_empty() {
                    offset += row_sums[k];
                    found = row_pairs(
                        masks,
                        (r * GROUP + k) * GROUP_MASKS,
                        s,
                        row,
                        found_pairs,
                        found,
                    );
                }
            }
            offsets[s] = offset;
        }
        self.pairs_found = found;
    }

    /// [`Self::of_group`] for a small flock: the one row `0..n` of all slots. Its own
    /// function, as the general one cost a tenth of a 50-sheep step more (measured).
    pub(super) fn of_group_in_row(
        &mut self,
        first: usize,
        skip: usize,
        n: usize,
        offsets: &mut [Vec2],
    ) {
        let sums = self.sweep_group(first, &(0..n), 0);
        self.reserve_pairs(GROUP * n);
        let (masks, found_pairs) = (&self.close_masks[..], &mut self.close_pairs[..]);
        let mut found = self.pairs_found;
        for (k, s) in (first..first + GROUP).enumerate().skip(skip) {
            offsets[s] = Vec2::ZERO + sums[k];
            found = row_pairs(masks, k * GROUP_MASKS, s, &(0..n), found_pairs, found);
        }
        self.pairs_found = found;
    }

    /// The close pairs of a gathered flock of `n` slots (every pair within R_Λ, at most
    /// [`GATHERED_FLAGS`] of them), from [`close_flags`], in the order the sweeps give them.
    pub(super) fn of_gathered(&mut self, n: usize) {
        self.pairs_found = flagged_pairs(
            self.simd,
            (self.xs, self.ys),
            n,
            self.r_separation2,
            self.close_words,
            self.close_pairs,
            self.pairs_found,
        );
    }

    /// The [`GroupSweep`] of the [`GROUP`] slots from `first` over `row`, its masks in the
    /// `r`-th region of `close_masks`.
    #[inline]
    fn sweep_group(&mut self, first: usize, row: &Range<usize>, r: usize) -> [Vec2; GROUP] {
        let whole = row.start..row.start + row.len().div_ceil(LANES) * LANES;
        let group = first..first + GROUP;
        GroupSweep {
            xi: self.xs[group.clone()].try_into().expect("GROUP slots"),
            yi: self.ys[group].try_into().expect("GROUP slots"),
            xs: &self.xs[whole.clone()],
            ys: &self.ys[whole],
            len: row.len(),
            masks: &mut self.close_masks[r * GROUP * GROUP_MASKS..][..GROUP * GROUP_MASKS],
            r_coh2: self.r_cohesion2,
            r_sep2: self.r_separation2,
            // Pairs (s, t) have t > s ≥ first.
            from: first.saturating_sub(row.start),
        }
        .run(self.simd)
    }

    /// Room for `more` pairs and the two spare stores of [`push_pairs`], checked once.
    #[inline]
    fn reserve_pairs(&mut self, more: usize) {
        reserve(self.close_pairs, self.pairs_found, more);
    }

    /// Cohesion between slot `s` and every slot of `row`: the offsets summed for `s`, and
    /// whether any slot of the row is within R_ππ (which ones: `close_masks`).
    #[inline]
    fn cohesion_row(&mut self, s: usize, row: Range<usize>) -> RowSums {
        let chunks = row.len().div_ceil(LANES);
        let whole = row.start..row.start + chunks * LANES;
        let sweep = Sweep {
            xi: self.xs[s],
            yi: self.ys[s],
            xs: &self.xs[whole.clone()],
            ys: &self.ys[whole],
            len: row.len(),
            masks: &mut self.close_masks[..chunks],
            r_coh2: self.r_cohesion2,
            r_sep2: self.r_separation2,
        };
        sweep.run(self.simd)
    }

    /// Each slot t > s of `row` flagged in `close_masks` (by the sweep of `s` over `row`),
    /// in slot order, as the close pair `(s, t)`.
    fn separation_row(&mut self, s: usize, row: Range<usize>) {
        let first = (s + 1).max(row.start);
        let chunks = (first - row.start) / LANES..row.len().div_ceil(LANES);
        // At most one pair per slot of the row, and two spare stores.
        let needed = self.pairs_found + row.len() + 2;
        if self.close_pairs.len() < needed {
            self.close_pairs
                .resize(needed.max(2 * self.close_pairs.len()), 0);
        }
        let (masks, found_pairs) = (&self.close_masks[..], &mut self.close_pairs[..]);
        let mut found = self.pairs_found;
        for chunk in chunks {
            let at = row.start + chunk * LANES;
            // Lanes below `first` are s itself or pairs taken from the other side.
            let mask = masks[chunk] & (0xffu32 << first.saturating_sub(at).min(LANES)) as u8;
            found = push_pairs(found_pairs, found, s, at, u64::from(mask));
        }
        self.pairs_found = found;
    }
}

/// Appends to `pairs` from entry `found` every pair of slots `(s, t)`, `s < t < n`, of
/// `xs`, `ys` closer than √`r2` (as [`close_flags`] decides it), slot by slot, each from
/// its words of flags: by `s`, then by `t`. Returns the new count; `words` and `pairs`
/// only grow. The slots are padded as `close_flags` requires.
#[inline]
pub(crate) fn flagged_pairs(
    simd: SupportedSimd,
    (xs, ys): (&[f64], &[f64]),
    n: usize,
    r2: f64,
    words: &mut Vec<u64>,
    pairs: &mut Vec<u64>,
    mut found: usize,
) -> usize {
    let per = close::words_per_slot(n);
    if words.len() < n * per {
        words.resize(n * per, 0);
    }
    close_flags(simd, xs, ys, n, r2, words);
    reserve(pairs, found, n * n.saturating_sub(1) / 2);
    if per == 1 {
        // One word per slot (n ≤ 64): the bits above s, without the general loop.
        for (s, &word) in words[..n].iter().enumerate() {
            let above_s = (u64::MAX << s) << 1;
            found = push_pairs(pairs, found, s, 0, word & above_s);
        }
    } else {
        for s in 0..n {
            let row = &words[s * per..][..per];
            found = pairs_above(s, 0, per, |w| row[w], pairs, found);
        }
    }
    found
}

/// Grows `pairs` (never shrinks it) so that `more` pairs fit after entry `found`, with the
/// two spare entries the pushes write ahead of their count.
#[inline]
fn reserve(pairs: &mut Vec<u64>, found: usize, more: usize) {
    let needed = found + more + 2;
    if pairs.len() < needed {
        pairs.resize(needed.max(2 * pairs.len()), 0);
    }
}

/// The largest gathered flock whose close pairs come from [`close_flags`] (its flags take
/// `n²/8` bytes); a larger one sweeps its one row sheep by sheep.
pub(super) const GATHERED_FLAGS: usize = GROUP_MASKS * LANES;

/// Stores the close pairs `(s, t)`, `t > s`, of a group sheep's sweep over `row`: its
/// masks from `masks[at]` as 64-bit words of flags (bit b of word w: slot row.start +
/// 64 w + b; 0 past the row's end), only the words that hold slots above s (bits of slots
/// t ≤ s are s itself or pairs taken from the other side). Returns the new count.
#[inline(always)]
fn row_pairs(
    masks: &[u8],
    at: usize,
    s: usize,
    row: &Range<usize>,
    pairs: &mut [u64],
    found: usize,
) -> usize {
    let word = |w: usize| {
        let bytes = &masks[at + 8 * w..][..8];
        u64::from_le_bytes(bytes.try_into().expect("8 bytes"))
    };
    pairs_above(s, row.start, row.len().div_ceil(64), word, pairs, found)
}

/// Stores the close pairs `(s, t)`, `t > s`, flagged in the `words` of flags of `s` over
/// a row from slot `start` (bit b of word w: slot `start + 64 w + b`), reading only the
/// words that hold slots above s (bits of slots t ≤ s are s itself or pairs taken from the
/// other side). Returns the new count.
#[inline(always)]
fn pairs_above(
    s: usize,
    start: usize,
    words: usize,
    word: impl Fn(usize) -> u64,
    pairs: &mut [u64],
    mut found: usize,
) -> usize {
    let above_s = (s + 1).saturating_sub(start);
    for w in above_s / 64..words {
        let close = word(w) & (u64::MAX << above_s.saturating_sub(64 * w));
        found = push_pairs(pairs, found, s, start + 64 * w, close);
    }
    found
}

/// Stores the pairs `(s, at + b)` for every bit `b` of `close` at `found`, in slot order,
/// and returns the new count. Most slots have no or one such pair and which ones is
/// random, so the first two are stored without a branch (a store past the last pair is
/// overwritten by the next one, or never counted): `pairs` has room for them.
#[inline]
fn push_pairs(pairs: &mut [u64], mut found: usize, s: usize, at: usize, mut close: u64) -> usize {
    for _ in 0..2 {
        pairs[found] = pair(s, at + close.trailing_zeros() as usize);
        found += usize::from(close != 0);
        close &= close.wrapping_sub(1);
    }
    while close != 0 {
        pairs[found] = pair(s, at + close.trailing_zeros() as usize);
        found += 1;
        close &= close - 1;
    }
    found
}
