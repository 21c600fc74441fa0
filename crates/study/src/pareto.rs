//! The Pareto front of (time, error) points: the settings that no other
//! setting beats on both at once.
//!
//! A point is on the front when no other point is at most as slow and at
//! most as wrong and strictly better in one of the two. Among exact
//! duplicates the first is kept. Points with a non-finite coordinate are
//! never on the front.

/// Indices of the points on the Pareto front of `(time, error)` (both
/// minimised), ordered by increasing time.
pub fn front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].0.is_finite() && points[i].1.is_finite())
        .collect();
    // By time, then error, then index: the first of equal points wins.
    idx.sort_by(|&a, &b| {
        points[a]
            .0
            .total_cmp(&points[b].0)
            .then(points[a].1.total_cmp(&points[b].1))
            .then(a.cmp(&b))
    });
    let mut out = Vec::new();
    let mut best = f64::INFINITY;
    for i in idx {
        if points[i].1 < best {
            best = points[i].1;
            out.push(i);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::front;

    #[test]
    fn a_hand_made_front() {
        let p = [
            (10.0, 0.10), // 0: on the front
            (20.0, 0.12), // 1: slower and worse than 0
            (5.0, 0.30),  // 2: fastest: on the front
            (40.0, 0.02), // 3: on the front
            (30.0, 0.05), // 4: on the front
            (35.0, 0.05), // 5: as wrong as 4, slower
            (10.0, 0.20), // 6: as fast as 0, worse
            (50.0, 0.02), // 7: as wrong as 3, slower
            (f64::NAN, 0.0),
        ];
        assert_eq!(front(&p), vec![2, 0, 4, 3]);
    }

    #[test]
    fn duplicates_and_empty() {
        assert_eq!(front(&[]), Vec::<usize>::new());
        assert_eq!(front(&[(1.0, 1.0), (1.0, 1.0)]), vec![0]);
        assert_eq!(front(&[(1.0, 1.0), (2.0, 2.0)]), vec![0]);
    }
}
