//! Clusters (docs/model.md, Clusters): connected components of the graph "distance < R_Λ",
//! the centre of mass of the largest cluster (LCCM), the global centre of mass (GCM), the
//! sheep furthest from the GCM (π*), and each sheep's neighbour count (for Eq. 5) — one
//! pass over pairs.

use crate::geometry::{all_within, Vec2};
use crate::neighbours::{NeighbourGrid, BRUTE_FORCE_MAX};
use crate::simd::SupportedSimd;

mod within;

/// What one pass over the flock knows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Flock {
    /// Cluster label per sheep, numbered by the lowest sheep index in each cluster
    /// (sheep 0 is in cluster 0; the next sheep not in it starts cluster 1, …).
    pub labels: Vec<u32>,
    /// Sheep count per cluster label.
    pub cluster_sizes: Vec<u32>,
    /// The largest cluster (ties: the one holding the lowest sheep index).
    pub largest: u32,
    /// LCCM: centroid of the largest cluster.
    pub lccm: Vec2,
    /// GCM: centroid of all sheep.
    pub gcm: Vec2,
    /// π*: the sheep furthest from the GCM (ties: lowest index).
    pub furthest: usize,
    /// Neighbours within R_Λ per sheep.
    pub neighbour_counts: Vec<u32>,
}

impl Flock {
    /// Indices of the sheep in the largest cluster, ascending.
    pub fn largest_members(&self) -> Vec<usize> {
        let mut members = Vec::new();
        self.largest_members_into(&mut members);
        members
    }

    /// [`Self::largest_members`] written to `members` (its contents replaced), so a caller
    /// that keeps the buffer allocates nothing.
    pub fn largest_members_into(&self, members: &mut Vec<usize>) {
        members.clear();
        members.extend((0..self.labels.len()).filter(|&i| self.labels[i] == self.largest));
    }
}

/// Reusable buffers for [`FlockKernel::analyse`].
#[derive(Debug, Default, Clone)]
pub struct FlockKernel {
    grid: NeighbourGrid,
    parent: Vec<u32>,
    root_label: Vec<u32>,
    /// Per sheep, the bitset of its neighbours within R_Λ (small flocks), from the
    /// positions' coordinates `xs`, `ys`.
    rows: Vec<u64>,
    xs: Vec<f64>,
    ys: Vec<f64>,
    /// The SIMD path of the gathered test and the bitset rows, [`crate::simd::selected`] at
    /// the first analysis.
    simd: Option<SupportedSimd>,
    seen: Vec<u64>,
    stack: Vec<u32>,
}

impl FlockKernel {
    pub fn new() -> Self {
        FlockKernel::default()
    }

    /// Analyses a non-empty flock; `flock` is overwritten (its buffers reused).
    pub fn analyse(&mut self, sheep: &[Vec2], r_cohesion: f64, flock: &mut Flock) {
        let n = sheep.len();
        assert!(n > 0, "a flock has at least one sheep");
        flock.labels.clear();
        flock.cluster_sizes.clear();
        flock.neighbour_counts.clear();
        if all_within(self.simd(), sheep, r_cohesion * r_cohesion) {
            // One cluster, every sheep the neighbour of every other: what either pass below
            // finds, without visiting the pairs (the usual case of a gathered flock).
            flock.labels.resize(n, 0);
            flock.cluster_sizes.push(n as u32);
            flock.neighbour_counts.resize(n, n as u32 - 1);
        } else if n <= BRUTE_FORCE_MAX {
            self.components_by_bitsets(sheep, r_cohesion, flock);
        } else {
            self.components_by_union_find(sheep, r_cohesion, flock);
        }

        // Strictly greater keeps the lowest label, i.e. the cluster of the lowest index.
        let mut largest = 0;
        for (label, &size) in flock.cluster_sizes.iter().enumerate() {
            if size > flock.cluster_sizes[largest] {
                largest = label;
            }
        }
        flock.largest = largest as u32;
        flock.lccm = centroid(
            sheep
                .iter()
                .zip(&flock.labels)
                .filter(|(_, &l)| l == flock.largest)
                .map(|(p, _)| *p),
        );
        flock.gcm = centroid(sheep.iter().copied());
        flock.furthest = furthest_from(sheep, flock.gcm);
    }

    /// The SIMD path of the analysis, [`crate::simd::selected`] at its first use.
    fn simd(&mut self) -> SupportedSimd {
        *self.simd.get_or_insert_with(SupportedSimd::selected)
    }

    /// Small flocks: every sheep's neighbours as a bitset row (`words` u64 per sheep), the
    /// counts their popcounts, and the components grown from the lowest unlabelled sheep
    /// through the rows.
    fn components_by_bitsets(&mut self, sheep: &[Vec2], r_cohesion: f64, flock: &mut Flock) {
        let n = sheep.len();
        let words = n.div_ceil(64);
        let r2 = r_cohesion * r_cohesion;
        let path = self.simd();
        let (xs, ys, rows) = (&mut self.xs, &mut self.ys, &mut self.rows);
        // NaN padding to whole chunks: never within R_Λ.
        let padded = n.div_ceil(within::CHUNK) * within::CHUNK;
        xs.clear();
        xs.extend(sheep.iter().map(|p| p.x));
        xs.resize(padded, f64::NAN);
        ys.clear();
        ys.extend(sheep.iter().map(|p| p.y));
        ys.resize(padded, f64::NAN);
        rows.clear();
        rows.resize(n * words, 0);
        for (i, &pi) in sheep.iter().enumerate() {
            let row = &mut rows[i * words..(i + 1) * words];
            within::within_row(path, xs, ys, pi, r2, row);
            // A sheep is not its own neighbour (its distance 0 is below any R_Λ > 0).
            row[i / 64] &= !(1u64 << (i % 64));
            let count: u32 = row.iter().map(|w| w.count_ones()).sum();
            flock.neighbour_counts.push(count);
        }
        const UNSEEN: u32 = u32::MAX;
        flock.labels.resize(n, UNSEEN);
        let (seen, stack) = (&mut self.seen, &mut self.stack);
        seen.clear();
        seen.resize(words, 0);
        for start in 0..n {
            if flock.labels[start] != UNSEEN {
                continue;
            }
            let label = flock.cluster_sizes.len() as u32;
            let mut size = 0;
            seen[start / 64] |= 1u64 << (start % 64);
            stack.push(start as u32);
            while let Some(k) = stack.pop() {
                let k = k as usize;
                flock.labels[k] = label;
                size += 1;
                for (w, (&adjacent, seen)) in rows[k * words..(k + 1) * words]
                    .iter()
                    .zip(seen.iter_mut())
                    .enumerate()
                {
                    let mut new = adjacent & !*seen;
                    *seen |= new;
                    while new != 0 {
                        stack.push((w * 64) as u32 + new.trailing_zeros());
                        new &= new - 1;
                    }
                }
            }
            flock.cluster_sizes.push(size);
        }
    }

    /// Large flocks: union-find over the pairs within R_Λ that the neighbour grid finds,
    /// labels by first appearance in index order.
    fn components_by_union_find(&mut self, sheep: &[Vec2], r_cohesion: f64, flock: &mut Flock) {
        let n = sheep.len();
        self.parent.clear();
        self.parent.extend(0..n as u32);
        flock.neighbour_counts.resize(n, 0);
        let (parent, counts) = (&mut self.parent, &mut flock.neighbour_counts);
        self.grid
            .for_each_pair_within(sheep, r_cohesion, |i, j, _, _| {
                counts[i] += 1;
                counts[j] += 1;
                union(parent, i as u32, j as u32);
            });

        // A component's root gets a label the first time one of its sheep is met.
        const UNSEEN: u32 = u32::MAX;
        self.root_label.clear();
        self.root_label.resize(n, UNSEEN);
        for i in 0..n {
            let root = find(&mut self.parent, i as u32) as usize;
            if self.root_label[root] == UNSEEN {
                self.root_label[root] = flock.cluster_sizes.len() as u32;
                flock.cluster_sizes.push(0);
            }
            let label = self.root_label[root];
            flock.labels.push(label);
            flock.cluster_sizes[label as usize] += 1;
        }
    }
}

/// The mean of a non-empty set of points.
pub fn centroid(points: impl Iterator<Item = Vec2>) -> Vec2 {
    let (mut sum, mut count) = (Vec2::ZERO, 0usize);
    for p in points {
        sum += p;
        count += 1;
    }
    sum / count.max(1) as f64
}

/// The index of the point furthest from `centre` (ties: lowest index).
pub fn furthest_from(points: &[Vec2], centre: Vec2) -> usize {
    let mut best = (0, f64::NEG_INFINITY);
    for (i, p) in points.iter().enumerate() {
        let d2 = p.distance_squared(centre);
        if d2 > best.1 {
            best = (i, d2);
        }
    }
    best.0
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let grand = parent[parent[x as usize] as usize];
        parent[x as usize] = grand; // path halving
        x = grand;
    }
    x
}

fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    // The lower root wins, which keeps trees shallow enough here without ranks.
    if ra < rb {
        parent[rb as usize] = ra;
    } else if rb < ra {
        parent[ra as usize] = rb;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use smartcore::cluster::dbscan::{DBSCANParameters, DBSCAN};
    use smartcore::linalg::basic::matrix::DenseMatrix;

    fn analyse(sheep: &[Vec2], r: f64) -> Flock {
        let mut flock = Flock::default();
        FlockKernel::new().analyse(sheep, r, &mut flock);
        flock
    }

    #[test]
    fn two_groups_and_a_straggler() {
        let sheep = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(50.0, 50.0),
            Vec2::new(3.0, 0.0),
            Vec2::new(51.0, 50.0),
            Vec2::new(6.0, 0.0), // chained to sheep 2, 6 from sheep 0
            Vec2::new(90.0, 0.0),
        ];
        let f = analyse(&sheep, 5.0);
        assert_eq!(f.labels, vec![0, 1, 0, 1, 0, 2]);
        assert_eq!(f.cluster_sizes, vec![3, 2, 1]);
        assert_eq!(f.largest, 0);
        assert!((f.lccm - Vec2::new(3.0, 0.0)).norm() < 1e-12);
        assert_eq!(f.neighbour_counts, vec![1, 1, 2, 1, 1, 0]);
        assert_eq!(f.furthest, 5);
        assert_eq!(f.largest_members(), vec![0, 2, 4]);
    }

    #[test]
    fn ties_go_to_the_lowest_sheep_index() {
        let sheep = vec![
            Vec2::new(50.0, 50.0),
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(51.0, 50.0),
        ];
        let f = analyse(&sheep, 5.0);
        assert_eq!(f.largest, 0);
        assert!((f.lccm - Vec2::new(50.5, 50.0)).norm() < 1e-12);
    }

    /// Labels equal up to renaming: the same partition.
    fn same_partition(a: &[u32], b: &[i32]) -> bool {
        let mut map = std::collections::HashMap::new();
        let mut back = std::collections::HashMap::new();
        a.iter()
            .zip(b)
            .all(|(x, y)| *map.entry(*x).or_insert(*y) == *y && *back.entry(*y).or_insert(*x) == *x)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// Small flocks' bitset components equal the union-find's exactly: labels, sizes
        /// and neighbour counts (coincident sheep included).
        #[test]
        fn bitsets_and_union_find_agree(
            pts in prop::collection::vec((0u8..40, 0u8..40), 1..=BRUTE_FORCE_MAX),
            r in prop::sample::select(vec![0.0, 1.0, 2.5, 4.0, 55.0]),
        ) {
            let sheep: Vec<Vec2> = pts.iter().map(|&(x, y)| Vec2::new(f64::from(x) * 0.5, f64::from(y) * 0.5)).collect();
            let (mut a, mut b) = (Flock::default(), Flock::default());
            let mut kernel = FlockKernel::new();
            kernel.components_by_bitsets(&sheep, r, &mut a);
            kernel.components_by_union_find(&sheep, r, &mut b);
            prop_assert_eq!(&a.labels, &b.labels);
            prop_assert_eq!(&a.cluster_sizes, &b.cluster_sizes);
            prop_assert_eq!(&a.neighbour_counts, &b.neighbour_counts);
            // The whole analysis (with its one-cluster shortcut) finds the same.
            let c = analyse(&sheep, r);
            prop_assert_eq!(&a.labels, &c.labels);
            prop_assert_eq!(&a.cluster_sizes, &c.cluster_sizes);
            prop_assert_eq!(&a.neighbour_counts, &c.neighbour_counts);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(120))]
        /// The labelling equals DBSCAN with min_samples = 1 (every point a core point, so
        /// its clusters are the components of the eps-graph).
        #[test]
        fn components_match_dbscan(
            pts in prop::collection::vec((0.0f64..60.0, 0.0f64..60.0), 1..160),
            r in 1.0f64..8.0,
        ) {
            let sheep: Vec<Vec2> = pts.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
            let rows: Vec<Vec<f64>> = pts.iter().map(|&(x, y)| vec![x, y]).collect();
            let x = DenseMatrix::from_2d_vec(&rows).unwrap();
            let labels: Vec<i32> = DBSCAN::fit(&x, DBSCANParameters::default().with_eps(r).with_min_samples(1))
                .unwrap()
                .predict(&x)
                .unwrap();
            let f = analyse(&sheep, r);
            prop_assert!(same_partition(&f.labels, &labels), "ours {:?} dbscan {:?}", f.labels, labels);
        }
    }
}
