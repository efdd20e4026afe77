//! Holm–Bonferroni adjustment of one family of tests, as
//! `statsmodels.stats.multitest.multipletests(p, method="holm")[1]`: sort the m p-values
//! ascending, multiply the k-th smallest (k from 0) by m − k, carry the running maximum so
//! the adjusted values keep the order of the raw ones, cap at 1. A NaN p-value (a test that
//! could not be computed) is no member of the family: it stays NaN and does not count in m.

/// The Holm-adjusted p-values of `p`, in the order of `p`.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..p.len()).filter(|&i| !p[i].is_nan()).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]).then(i.cmp(&j)));
    let m = order.len();
    let mut adjusted = vec![f64::NAN; p.len()];
    let mut running = 0.0_f64;
    for (k, &i) in order.iter().enumerate() {
        running = running.max(((m - k) as f64 * p[i]).min(1.0));
        adjusted[i] = running;
    }
    adjusted
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holm_multiplies_by_the_remaining_count_and_keeps_the_order() {
        // m = 4: 0.01·4 = 0.04, 0.02·3 = 0.06, 0.03·2 = 0.06, 0.5·1 = 0.5.
        let a = holm(&[0.03, 0.01, 0.5, 0.02]);
        let want = [0.06, 0.04, 0.5, 0.06];
        for (x, y) in a.iter().zip(want) {
            assert!((x - y).abs() < 1e-15, "{a:?}");
        }
    }

    #[test]
    fn untestable_members_stay_out_of_the_family() {
        let a = holm(&[f64::NAN, 0.01, 0.04]);
        assert!(a[0].is_nan());
        assert_eq!((a[1], a[2]), (0.02, 0.04));
    }

    #[test]
    fn adjusted_values_are_capped_at_one() {
        assert_eq!(holm(&[0.6, 0.7]), vec![1.0, 1.0]);
    }
}
