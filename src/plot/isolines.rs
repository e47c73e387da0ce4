//! The geometry of a contour plot, apart from drawing it: round contour levels, the level sets
//! of a gridded surface by marching squares (joined into polylines) and the convex hull of a
//! design's points (the region it spans).

use std::collections::HashMap;

/// Contour levels at a round step (1, 2, 2.5 or 5 times a power of ten) that give at most
/// `max_bands` bands, the first at or below `lo`, the last at or above `hi`.
pub fn nice_levels(lo: f64, hi: f64, max_bands: usize) -> Vec<f64> {
    let span = hi - lo;
    if span.is_nan() || span <= 0.0 || !span.is_finite() {
        let pad = 0.5_f64.max(0.05 * lo.abs());
        return vec![lo - pad, lo + pad];
    }
    let raw = span / max_bands.max(1) as f64;
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| (hi / s).ceil() - (lo / s).floor() <= max_bands as f64)
        .unwrap_or(10.0 * p);
    let (a, b) = ((lo / step).floor() as i64, (hi / step).ceil() as i64);
    (a..=b).map(|k| k as f64 * step).collect()
}

/// A crossing of the level on a grid edge: horizontal (`false`, between nodes (i, j) and
/// (i+1, j)) or vertical (`true`, between (i, j) and (i, j+1)).
type Edge = (bool, usize, usize);

/// The level sets `z = level` of a grid of values as polylines (marching squares with linear
/// interpolation along the cell edges; a saddle cell is resolved by the mean of its corners).
/// `z[j][i]` is the value at `(xs[i], ys[j])`. A closed curve's polyline ends where it starts.
pub fn contour_lines(xs: &[f64], ys: &[f64], z: &[Vec<f64>], level: f64) -> Vec<Vec<(f64, f64)>> {
    let (nx, ny) = (xs.len(), ys.len());
    if nx < 2 || ny < 2 || z.len() != ny || z.iter().any(|r| r.len() != nx) {
        return Vec::new();
    }
    let above = |i: usize, j: usize| z[j][i] >= level;
    let mut segments: Vec<(Edge, Edge)> = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            // Corners counter-clockwise from (i, j); edges bottom, right, top, left.
            let c = [
                above(i, j),
                above(i + 1, j),
                above(i + 1, j + 1),
                above(i, j + 1),
            ];
            let edges = [
                (false, i, j),
                (true, i + 1, j),
                (false, i, j + 1),
                (true, i, j),
            ];
            let cut: Vec<Edge> = (0..4)
                .filter(|&k| c[k] != c[(k + 1) % 4])
                .map(|k| edges[k])
                .collect();
            match cut.len() {
                2 => segments.push((cut[0], cut[1])),
                4 => {
                    let mean = (z[j][i] + z[j][i + 1] + z[j + 1][i + 1] + z[j + 1][i]) / 4.0;
                    // The centre on the side of corner (i, j): that corner is cut off alone.
                    if (mean >= level) == c[0] {
                        segments.push((cut[0], cut[1]));
                        segments.push((cut[2], cut[3]));
                    } else {
                        segments.push((cut[0], cut[3]));
                        segments.push((cut[1], cut[2]));
                    }
                }
                _ => {}
            }
        }
    }
    let point = |(vertical, i, j): Edge| {
        let (i2, j2) = if vertical { (i, j + 1) } else { (i + 1, j) };
        let (a, b) = (z[j][i], z[j2][i2]);
        let t = if b == a { 0.5 } else { (level - a) / (b - a) };
        (xs[i] + t * (xs[i2] - xs[i]), ys[j] + t * (ys[j2] - ys[j]))
    };
    chain(&segments)
        .into_iter()
        .map(|edges| edges.into_iter().map(point).collect())
        .collect()
}

/// Joins segments that share an edge crossing into chains: open chains from their ends first,
/// then the closed loops (which repeat their first crossing at the end).
fn chain(segments: &[(Edge, Edge)]) -> Vec<Vec<Edge>> {
    let mut at: HashMap<Edge, Vec<usize>> = HashMap::new();
    for (k, (a, b)) in segments.iter().enumerate() {
        at.entry(*a).or_default().push(k);
        at.entry(*b).or_default().push(k);
    }
    let mut used = vec![false; segments.len()];
    let ends: Vec<Edge> = {
        let mut e: Vec<Edge> = at
            .iter()
            .filter(|(_, v)| v.len() == 1)
            .map(|(e, _)| *e)
            .collect();
        e.sort_unstable();
        e
    };
    let starts = ends
        .into_iter()
        .chain(segments.iter().map(|s| s.0))
        .collect::<Vec<_>>();
    let mut out = Vec::new();
    for start in starts {
        let mut line = vec![start];
        let mut here = start;
        while let Some(&k) = at.get(&here).and_then(|v| v.iter().find(|&&k| !used[k])) {
            used[k] = true;
            let (a, b) = segments[k];
            here = if a == here { b } else { a };
            line.push(here);
        }
        if line.len() > 1 {
            out.push(line);
        }
    }
    out
}

/// The convex hull of `points` counter-clockwise (Andrew's monotone chain), without repeats.
pub(crate) fn convex_hull(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut p = points.to_vec();
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * p.len());
    for pass in [p.clone(), p.iter().rev().copied().collect()] {
        let floor = hull.len();
        for q in pass {
            while hull.len() >= floor + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(lo: f64, hi: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
            .collect()
    }

    fn values(xs: &[f64], ys: &[f64], f: impl Fn(f64, f64) -> f64) -> Vec<Vec<f64>> {
        ys.iter()
            .map(|&y| xs.iter().map(|&x| f(x, y)).collect())
            .collect()
    }

    #[test]
    fn a_plane_gives_one_straight_line_exactly() {
        // z = x + 2y is linear along every edge, so the interpolated crossings are exact:
        // every vertex satisfies x + 2y = 1 to rounding, and the line crosses the whole square.
        let (xs, ys) = (axis(-1.0, 1.0, 21), axis(-1.0, 1.0, 21));
        let z = values(&xs, &ys, |x, y| x + 2.0 * y);
        let lines = contour_lines(&xs, &ys, &z, 1.0);
        assert_eq!(lines.len(), 1, "{lines:?}");
        for &(x, y) in &lines[0] {
            assert!((x + 2.0 * y - 1.0).abs() < 1e-12, "({x}, {y})");
        }
        let xs_on: Vec<f64> = lines[0].iter().map(|p| p.0).collect();
        let (lo, hi) = xs_on
            .iter()
            .fold((9.0_f64, -9.0_f64), |(a, b), &x| (a.min(x), b.max(x)));
        // x + 2y = 1 meets y = 1 at x = -1 and y = 0 at x = 1: from x = -1 to x = 1.
        assert!(
            (lo + 1.0).abs() < 1e-12 && (hi - 1.0).abs() < 1e-12,
            "{lo} {hi}"
        );
    }

    #[test]
    fn a_paraboloid_gives_circles_of_the_known_radius() {
        // z = x^2 + y^2 on [-1.5, 1.5]^2 with h = 0.05 (0 a node, so no edge straddles an axis).
        // The level r^2 is the circle of radius r. Along an edge from x0 to x1 = x0 + h (both
        // >= 0) the interpolated crossing x and the true one x* satisfy
        // |x - x*| = t (h - t) / (x0 + x1) <= h^2 / (4 (x0 + x1)), t = x* - x0, and
        // x + x* <= 2 x1 <= 2 (x0 + x1), so |rho^2 - r^2| = |x^2 - x*^2| <= h^2 / 2 and
        // |rho - r| <= h^2 / (2 r) (the same along vertical edges).
        let h = 0.05;
        let (xs, ys) = (axis(-1.5, 1.5, 61), axis(-1.5, 1.5, 61));
        let z = values(&xs, &ys, |x, y| x * x + y * y);
        for r in [0.5_f64, 1.0, 1.37] {
            let lines = contour_lines(&xs, &ys, &z, r * r);
            assert_eq!(lines.len(), 1, "r = {r}: {} lines", lines.len());
            let l = &lines[0];
            assert_eq!(l.first(), l.last(), "r = {r}: the circle is closed");
            for &(x, y) in l {
                let rho = x.hypot(y);
                assert!(
                    (rho - r).abs() <= h * h / (2.0 * r) + 1e-12,
                    "r {r}: rho {rho}"
                );
            }
            // Shoelace area of the closed polygon against pi r^2: inscribed-ish polygon of
            // more than 8 r / h vertices, within 1 %.
            let area: f64 = l
                .windows(2)
                .map(|w| w[0].0 * w[1].1 - w[1].0 * w[0].1)
                .sum();
            let rel = (area.abs() / 2.0 - std::f64::consts::PI * r * r).abs()
                / (std::f64::consts::PI * r * r);
            assert!(rel < 0.01, "r {r}: area off by {rel}");
        }
        // Above the surface's maximum over the grid there is nothing to draw.
        assert!(contour_lines(&xs, &ys, &z, 5.0).is_empty());
    }

    #[test]
    fn a_saddle_cell_is_split_by_its_centre() {
        // One cell, corners 1 (lower left), 0, 1 (upper right), 0: level 0.5 cuts it twice.
        // The centre is 0.5 >= level, on the side of the high corners: the two segments cut
        // off the low corners (lower right and upper left).
        let (xs, ys) = (vec![0.0, 1.0], vec![0.0, 1.0]);
        let z = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
        let mut lines = contour_lines(&xs, &ys, &z, 0.5);
        lines.sort_by(|a, b| a[0].0.total_cmp(&b[0].0));
        assert_eq!(lines.len(), 2);
        let mut ends: Vec<Vec<(f64, f64)>> = lines
            .into_iter()
            .map(|mut l| {
                l.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
                l
            })
            .collect();
        ends.sort_by(|a, b| a[0].1.total_cmp(&b[0].1));
        assert_eq!(ends[0], vec![(0.5, 0.0), (1.0, 0.5)]);
        assert_eq!(ends[1], vec![(0.0, 0.5), (0.5, 1.0)]);
    }

    #[test]
    fn levels_are_round_and_cover_the_range() {
        assert_eq!(
            nice_levels(0.3, 9.6, 10),
            (0..=10).map(f64::from).collect::<Vec<_>>()
        );
        let l = nice_levels(76.2, 80.4, 10);
        assert_eq!(l.first(), Some(&76.0));
        assert!(l.len() <= 11 && *l.last().unwrap() >= 80.4, "{l:?}");
        assert_eq!(l[1] - l[0], 0.5);
    }

    #[test]
    fn hull_of_a_ccd_is_its_octagon() {
        // A two-factor CCD: 4 cube points, 4 axial at +-1.414, the centre (inside).
        let a = 1.414;
        let pts = [
            (-1.0, -1.0),
            (1.0, -1.0),
            (-1.0, 1.0),
            (1.0, 1.0),
            (-a, 0.0),
            (a, 0.0),
            (0.0, -a),
            (0.0, a),
            (0.0, 0.0),
        ];
        let h = convex_hull(&pts);
        assert_eq!(h.len(), 8, "{h:?}");
        assert!(!h.contains(&(0.0, 0.0)));
    }
}
