//! The order in which libcarla visits roads: its road table is a libstdc++
//! `std::unordered_map<RoadId, Road>` filled in file order, so `generate_waypoints` and
//! `get_topology` list roads in that hash table's iteration order. We reproduce it (identity
//! hash, prime bucket counts 13, 29, 59, 127, 257, 541, ..., insertion at the front of a bucket,
//! rehash by relinking) so our lists come out in CARLA's order too; checked on six towns.

/// libstdc++'s prime bucket counts (from the 7th entry on, as its policy searches them).
const PRIMES: [u64; 60] = [
    13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89, 97, 103, 109, 113,
    127, 137, 139, 149, 157, 167, 179, 193, 199, 211, 227, 241, 257, 277, 293, 313, 337, 359, 383,
    409, 439, 467, 503, 541, 577, 619, 661, 709, 761, 823, 887, 953, 1031, 1109, 1193, 1289, 1381,
];
const PRIMES_MORE: [u64; 42] = [
    1493, 1613, 1741, 1879, 2029, 2179, 2357, 2549, 2753, 2971, 3209, 3469, 3739, 4027, 4349, 4703,
    5087, 5503, 5953, 6427, 6949, 7517, 8123, 8783, 9497, 10273, 11113, 12011, 12983, 14033, 15173,
    16411, 17749, 19183, 20753, 22447, 24281, 26267, 28411, 30727, 33223, 35933,
];

fn next_prime(n: u64) -> u64 {
    const FAST: [u64; 14] = [2, 2, 2, 3, 5, 5, 7, 7, 11, 11, 11, 11, 13, 13];
    if n < FAST.len() as u64 {
        return FAST[n as usize];
    }
    PRIMES
        .iter()
        .chain(PRIMES_MORE.iter())
        .copied()
        .find(|&p| p >= n)
        // Beyond the table (over ~36k roads) the order no longer matters for matching CARLA.
        .unwrap_or_else(|| {
            let mut p = n | 1;
            while (3..)
                .step_by(2)
                .take_while(|d| d * d <= p)
                .any(|d| p % d == 0)
            {
                p += 2;
            }
            p
        })
}

const NIL: usize = usize::MAX;
/// Marker for "the bucket's predecessor is the list head".
const HEAD: usize = usize::MAX - 1;

/// Indices into `ids` in libstdc++ `unordered_map` iteration order after inserting `ids` in
/// order (duplicates are not expected: road ids are unique).
pub(crate) fn unordered_map_order(ids: &[u64]) -> Vec<usize> {
    let n = ids.len();
    let mut next = vec![NIL; n];
    let mut first = NIL;
    let mut nb: u64 = 1;
    let mut next_resize: u64 = 0;
    // bucket -> index of the node before the bucket's first node (HEAD = list head).
    let mut buckets: Vec<usize> = vec![NIL; 1];
    for (count, (k, &key)) in ids
        .iter()
        .enumerate()
        .enumerate()
        .map(|(c, x)| (c as u64, x))
    {
        // Rehash policy (_Prime_rehash_policy::_M_need_rehash with max load factor 1).
        if count + 1 > next_resize {
            let min_bkts = (count + 1).max(if next_resize == 0 { 11 } else { 0 });
            if min_bkts >= nb {
                let new_nb = next_prime((min_bkts + 1).max(nb * 2));
                next_resize = new_nb;
                // Relink every node into the new buckets, in list order.
                let mut nbk = vec![NIL; new_nb as usize];
                let mut p = first;
                first = NIL;
                let mut bbegin = 0usize;
                while p != NIL {
                    let pn = next[p];
                    let b = (ids[p] % new_nb) as usize;
                    if nbk[b] == NIL {
                        next[p] = first;
                        first = p;
                        nbk[b] = HEAD;
                        if next[p] != NIL {
                            nbk[bbegin] = p;
                        }
                        bbegin = b;
                    } else if nbk[b] == HEAD {
                        next[p] = first;
                        first = p;
                    } else {
                        let before = nbk[b];
                        next[p] = next[before];
                        next[before] = p;
                    }
                    p = pn;
                }
                buckets = nbk;
                nb = new_nb;
            } else {
                next_resize = nb;
            }
        }
        let b = (key % nb) as usize;
        match buckets[b] {
            NIL => {
                next[k] = first;
                first = k;
                if next[k] != NIL {
                    buckets[(ids[next[k]] % nb) as usize] = k;
                }
                buckets[b] = HEAD;
            }
            HEAD => {
                next[k] = first;
                first = k;
            }
            before => {
                next[k] = next[before];
                next[before] = k;
            }
        }
    }
    let mut out = Vec::with_capacity(n);
    let mut p = first;
    while p != NIL {
        out.push(p);
        p = next[p];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_tables_keep_front_insertion() {
        // 13 buckets after the first insert: distinct buckets, each new key goes in front.
        assert_eq!(unordered_map_order(&[1, 2, 3]), vec![2, 1, 0]);
        // Same bucket (1 and 14 mod 13): inserted right after the bucket's predecessor.
        assert_eq!(unordered_map_order(&[1, 14]), vec![1, 0]);
        assert_eq!(unordered_map_order(&[]), Vec::<usize>::new());
    }
}
