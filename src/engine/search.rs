//! Finding the first item past a point in ordered items, where the points asked for
//! usually ascend (a profile's stations): walking on from the last answer is cheaper
//! than a binary search each, and finds the same item.

/// The first of `items` from `from` that does not satisfy `below` (true on a prefix of
/// the items): a walk from `from`, which must be at or below the answer, else (None)
/// bisection.
#[inline(always)]
pub(crate) fn first_not<T>(items: &[T], from: Option<usize>, below: impl Fn(&T) -> bool) -> usize {
    match from {
        Some(h) => (h..items.len())
            .find(|&i| !below(&items[i]))
            .unwrap_or(items.len()),
        None => items.partition_point(below),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_walk_finds_what_bisection_finds() {
        let items = [0.0, 1.0, 1.0, 2.5, 4.0, 4.0, 7.0];
        for k in -2..=18 {
            let s = 0.5 * f64::from(k);
            let below = |x: &f64| *x < s;
            let want = items.partition_point(below);
            for from in 0..=want {
                assert_eq!(
                    first_not(&items, Some(from), below),
                    want,
                    "s {s} from {from}"
                );
            }
            assert_eq!(first_not(&items, None, below), want);
        }
    }
}
