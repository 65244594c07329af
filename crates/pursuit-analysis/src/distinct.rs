//! Equal rows, found once: the game features repeat (games that went the same way; 100,000
//! greedy games have 12,758 distinct feature rows), so K-means ([`crate::kmeans`]) runs on the
//! distinct rows weighted by their counts, and the exact neighbours ([`crate::neighbours`]) are
//! computed between distinct rows only.

use std::collections::HashMap;
use std::hash::Hash;

/// Groups the rows by their keys (equal keys, equal rows): the first row of each group, in the
/// order the groups first occur, and the group of every row.
pub(crate) fn group_equal<K: Hash + Eq>(keys: impl IntoIterator<Item = K>) -> (Vec<usize>, Vec<usize>) {
    let mut index: HashMap<K, usize> = HashMap::new();
    let mut first = Vec::new();
    let of_row = keys
        .into_iter()
        .enumerate()
        .map(|(i, key)| {
            *index.entry(key).or_insert_with(|| {
                first.push(i);
                first.len() - 1
            })
        })
        .collect();
    (first, of_row)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_are_numbered_by_first_occurrence() {
        let (first, of_row) = group_equal(["b", "a", "b", "c", "a"]);
        assert_eq!(first, [0, 1, 3]);
        assert_eq!(of_row, [0, 1, 0, 2, 1]);
        let (first, of_row) = group_equal(Vec::<u8>::new());
        assert!(first.is_empty() && of_row.is_empty());
    }
}
