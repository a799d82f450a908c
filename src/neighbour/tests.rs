use super::list::{CLUSTER_WORK, Search, UnionScratch, UnionSlot};
use super::*;
use crate::particles::Kind;
use rand::{RngExt, SeedableRng};

fn random_points<const D: usize>(n: usize, extent: f64, seed: u64) -> Vec<Vector<D>> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    (0..n)
        .map(|_| Vector::<D>::from_fn(|_, _| rng.random::<f64>() * extent))
        .collect()
}

fn check_against_brute_force<const D: usize>(n: usize, radius: f64, seed: u64) {
    for cell in [radius, 0.5 * radius, 0.37 * radius] {
        check_with_cell::<D>(n, radius, cell, seed);
    }
}

fn check_with_cell<const D: usize>(n: usize, radius: f64, cell: f64, seed: u64) {
    let x = random_points::<D>(n, 1.0, seed);
    let mut grid = CellGrid::<D>::new(Vector::<D>::zeros(), Vector::<D>::repeat(1.0), cell);
    grid.build(&x).unwrap();
    let oracle = brute_force_neighbours(&x, radius);
    for (i, xi) in x.iter().enumerate() {
        let mut found = Vec::new();
        grid.for_each_neighbour(xi, &x, radius, |j, r_ij, r2| {
            assert!(((xi - x[j]) - r_ij).norm() < 1e-15);
            assert!((r2 - r_ij.norm_squared()).abs() < 1e-15);
            found.push(j);
        });
        found.sort_unstable();
        assert_eq!(found, oracle[i], "particle {i} in {D}D");
    }
}

#[test]
fn cell_list_equals_brute_force_in_2d() {
    check_against_brute_force::<2>(3000, 0.037, 1);
    check_against_brute_force::<2>(500, 0.3, 2);
}

#[test]
fn cell_list_equals_brute_force_in_3d() {
    check_against_brute_force::<3>(3000, 0.09, 3);
    check_against_brute_force::<3>(400, 0.45, 4);
}

#[test]
fn sorted_order_is_grouped_by_cell_and_stable() {
    let x = random_points::<2>(2000, 1.0, 5);
    let mut grid = CellGrid::<2>::new(Vector::<2>::zeros(), Vector::<2>::repeat(1.0), 0.05);
    grid.build(&x).unwrap();
    let cell = |i: u32| {
        let p = x[i as usize] / 0.05;
        (p[1] as usize, p[0] as usize)
    };
    for w in grid.sorted_indices().windows(2) {
        let (a, b) = (cell(w[0]), cell(w[1]));
        assert!(a < b || (a == b && w[0] < w[1]));
    }
}

#[test]
fn particle_outside_the_grid_is_reported() {
    let mut x = random_points::<2>(100, 1.0, 6);
    x[42][1] = 1.5;
    x[77][0] = f64::NAN;
    let mut grid = CellGrid::<2>::new(Vector::<2>::zeros(), Vector::<2>::repeat(1.0), 0.1);
    assert_eq!(grid.build(&x), Err(OutsideGrid { index: 42 }));
}

#[test]
fn parallel_prefix_sum_matches_serial() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let counts: Vec<u32> = (0..100_000).map(|_| rng.random_range(0..5)).collect();
    let mut scanned = counts.clone();
    exclusive_prefix_sum(&mut scanned);
    let mut running = 0;
    for (c, s) in counts.iter().zip(&scanned) {
        assert_eq!(*s, running);
        running += c;
    }
}

#[test]
fn marked_cells_find_every_selected_particle_within_the_radius() {
    let x = random_points::<3>(2000, 1.0, 8);
    let radius = 0.08;
    let mut grid = CellGrid::<3>::new(Vector::<3>::zeros(), Vector::<3>::repeat(1.0), 0.5 * radius);
    grid.build(&x).unwrap();
    let selected = |i: usize| i.is_multiple_of(7);
    let mut flags = Vec::new();
    grid.mark_cells(&mut flags, selected);
    for xi in random_points::<3>(500, 1.0, 9) {
        let near = x
            .iter()
            .enumerate()
            .any(|(j, xj)| selected(j) && (xi - xj).norm() < radius);
        // Marked cells are a superset test: a true neighbour always implies a marked cell.
        if near {
            assert!(grid.any_marked_near(&xi, radius, &flags));
        }
    }
    let none = vec![false; flags.len()];
    assert!(!grid.any_marked_near(&x[0], radius, &none));
}

/// Every particle moved by a random vector shorter than `reach`.
fn displaced<const D: usize>(x: &[Vector<D>], reach: f64, seed: u64) -> Vec<Vector<D>> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    x.iter()
        .map(|xi| {
            let d = Vector::<D>::from_fn(|_, _| rng.random::<f64>() - 0.5);
            // Inside the unit box, at most `reach` from where it was.
            (xi + d * (reach / d.norm().max(1e-12) * rng.random::<f64>()))
                .map(|c| c.clamp(0.0, 1.0 - 1e-12))
        })
        .collect()
}

/// The neighbour list after moves of up to half its skin equals brute force on the new
/// positions: all pairs for material particles, material neighbours only for boundary ones.
fn check_list_against_brute_force<const D: usize>(n: usize, radius: f64, skin: f64, seed: u64) {
    let x0 = random_points::<D>(n, 1.0, seed);
    let kind: Vec<Kind> = (0..n)
        .map(|i| if i % 3 == 0 { Kind::Wall } else { Kind::Soil })
        .collect();
    let mut list = NeighbourList::<D>::new(radius, skin);
    let mut grid = CellGrid::<D>::new(
        Vector::<D>::zeros(),
        Vector::<D>::repeat(1.0),
        0.5 * list.build_radius(),
    );
    assert!(
        list.update(&mut grid, &x0, &kind).unwrap(),
        "first update builds"
    );
    let x = displaced(&x0, 0.499 * skin, seed + 100);
    assert!(list.holds_for(&x));
    assert!(
        !list.update(&mut grid, &x, &kind).unwrap(),
        "kept while within half the skin"
    );
    let oracle = brute_force_neighbours(&x, radius);
    for i in 0..n {
        let mut found = Vec::new();
        list.for_each_neighbour(i, &x, |j, r_ij, r2| {
            assert!(((x[i] - x[j]) - r_ij).norm() < 1e-15);
            assert!((r2 - r_ij.norm_squared()).abs() < 1e-15);
            found.push(j);
        });
        found.sort_unstable();
        let expected: Vec<usize> = oracle[i]
            .iter()
            .copied()
            .filter(|&j| j != i && (kind[i].is_material() || kind[j].is_material()))
            .collect();
        assert_eq!(found, expected, "particle {i} in {D}D");
    }
    // One particle moved past half the skin forces a rebuild.
    let mut far = x.clone();
    far[n / 2] = x0[n / 2] + Vector::<D>::from_fn(|a, _| if a == 0 { 0.51 * skin } else { 0.0 });
    far[n / 2][0] = far[n / 2][0].clamp(0.0, 1.0 - 1e-12);
    if (far[n / 2] - x0[n / 2]).norm() > 0.5 * skin {
        assert!(!list.holds_for(&far));
        assert!(list.update(&mut grid, &far, &kind).unwrap());
    }
    let builds = list.builds();
    list.invalidate();
    assert!(list.update(&mut grid, &far, &kind).unwrap());
    assert_eq!(list.builds(), builds + 1);
}

#[test]
fn neighbour_list_equals_brute_force_after_moves_within_half_the_skin() {
    check_list_against_brute_force::<2>(3000, 0.037, 0.2 * 0.037, 11);
    check_list_against_brute_force::<3>(3000, 0.09, 0.1 * 0.09, 12);
    // Without a skin the list is exact only where nothing moved: it rebuilds on any motion.
    let x = random_points::<2>(200, 1.0, 13);
    let kind = vec![Kind::Water; 200];
    let mut list = NeighbourList::<2>::new(0.1, 0.0);
    let mut grid = CellGrid::<2>::new(Vector::<2>::zeros(), Vector::<2>::repeat(1.0), 0.05);
    list.update(&mut grid, &x, &kind).unwrap();
    assert!(!list.update(&mut grid, &x, &kind).unwrap());
    let moved = displaced(&x, 1e-9, 14);
    assert!(list.update(&mut grid, &moved, &kind).unwrap());
}

#[test]
fn neighbour_list_rows_widen_for_a_dense_cluster() {
    // 400 particles within a tenth of the radius: every row holds 399, beyond the first stride.
    let mut x = random_points::<2>(400, 0.01, 15);
    x.extend(random_points::<2>(400, 1.0, 16));
    let kind = vec![Kind::Soil; x.len()];
    let mut list = NeighbourList::<2>::new(0.1, 0.01);
    let mut grid = CellGrid::<2>::new(Vector::<2>::zeros(), Vector::<2>::repeat(1.0), 0.055);
    list.update(&mut grid, &x, &kind).unwrap();
    let oracle = brute_force_neighbours(&x, 0.1);
    for i in [0, 1, 399, 400, 799] {
        let mut found = Vec::new();
        list.for_each_neighbour(i, &x, |j, _, _| found.push(j));
        found.sort_unstable();
        let expected: Vec<usize> = oracle[i].iter().copied().filter(|&j| j != i).collect();
        assert_eq!(found, expected, "particle {i}");
    }
    assert!(oracle[0].len() > 399);
}

/// The points `x` in the order of the cells of `grid`.
fn sorted_by_cell<const D: usize>(grid: &mut CellGrid<D>, x: &[Vector<D>]) -> Vec<Vector<D>> {
    grid.build(x).unwrap();
    grid.sorted_indices()
        .iter()
        .map(|&i| x[i as usize])
        .collect()
}

/// Every cluster row is the ascending union of its particles' rows, kept where it pays: for
/// particles sorted by cell nearly every cluster, for the same particles in random order
/// (clusters spread over the whole box) none.
#[test]
fn cluster_rows_are_the_unions_of_their_particles_rows() {
    let n = 4000;
    let radius = 0.03;
    // About 55 neighbours per row, as a 2D scene has 29 (these are not on a lattice).
    let random = random_points::<2>(n, 0.5, 17);
    let kind = vec![Kind::Soil; n];
    let mut grid = CellGrid::<2>::new(Vector::<2>::zeros(), Vector::<2>::repeat(1.0), 0.018);
    let sorted = sorted_by_cell(&mut grid, &random);
    for (x, ordered) in [(&random, false), (&sorted, true)] {
        let mut list = NeighbourList::<2>::new(radius, 0.1 * radius).with_clusters(true);
        list.update(&mut grid, x, &kind).unwrap();
        let mut kept = 0;
        for c in 0..n / CLUSTER {
            let Some(union) = list.cluster_row(c) else {
                continue;
            };
            kept += 1;
            let mut expected: Vec<u32> = (c * CLUSTER..(c + 1) * CLUSTER)
                .flat_map(|i| list.row(i).iter().copied())
                .collect();
            expected.sort_unstable();
            expected.dedup();
            assert_eq!(union, expected.as_slice(), "cluster {c}");
        }
        let clusters = n / CLUSTER;
        if ordered {
            assert!(
                kept * 10 >= clusters * 9,
                "{kept} of {clusters} sorted clusters kept"
            );
        } else {
            assert_eq!(kept, 0, "clusters of random particles kept");
        }
        let off = list.clone().with_clusters(false);
        assert!((0..clusters).all(|c| off.cluster_row(c).is_none()));
    }
}

/// A cluster searched as one ([`Search::cluster_rows`]) finds for each of its particles the row
/// that a search around that particle alone finds ([`Search::row`]), in the same order, and the
/// same length where a row overflows its stride: particles sorted by cell and then moved (not
/// in cell order any more), walls among the material and a block of walls far from it.
fn check_cluster_search<const D: usize>(radius: f64, seed: u64) {
    let n = 4000;
    let mut grid = CellGrid::<D>::new(Vector::<D>::zeros(), Vector::<D>::repeat(1.0), radius / 2.0);
    let sorted = sorted_by_cell(&mut grid, &random_points::<D>(n, 1.0, seed));
    let x = displaced(&sorted, 0.1 * radius, seed + 1);
    grid.build(&x).unwrap();
    let kind: Vec<Kind> = (0..n)
        .map(|i| match i {
            _ if x[i][0] > 0.8 => Kind::Wall,
            _ if i % 3 == 0 => Kind::Wall,
            _ => Kind::Soil,
        })
        .collect();
    let mut material_cells = Vec::new();
    grid.mark_cells(&mut material_cells, |i| kind[i].is_material());
    let mut scratch = UnionScratch::new();
    for stride in [256, 6] {
        let search = Search {
            grid: &grid,
            x: &x,
            kind: &kind,
            material_cells: &material_cells,
            r2max: radius * radius,
            radius,
            stride,
        };
        let mut searched = 0;
        for first in (0..n - CLUSTER).step_by(CLUSTER) {
            let mut rows = vec![u32::MAX; CLUSTER * stride];
            let mut counts = [0u32; CLUSTER];
            let Some(longest) = search.cluster_rows(first, &mut rows, &mut counts, None) else {
                continue;
            };
            searched += 1;
            let mut most = 0;
            for l in 0..CLUSTER {
                let mut row = vec![u32::MAX; stride];
                let k = search.row(first + l, &mut row);
                most = most.max(k);
                assert_eq!(
                    counts[l] as usize,
                    k.min(stride),
                    "particle {} in {D}D",
                    first + l
                );
                let found = &rows[l * stride..l * stride + k.min(stride)];
                assert_eq!(
                    found,
                    &row[..k.min(stride)],
                    "particle {} in {D}D",
                    first + l
                );
            }
            assert_eq!(longest, most, "cluster at {first} in {D}D");
            // The union marked while searching is the ascending union of the rows, kept where it
            // pays.
            let (mut slot, mut kept) = (vec![0u32; 3 * stride], 0u32);
            let union = UnionSlot {
                row: &mut slot,
                count: &mut kept,
                scratch: &mut scratch,
            };
            let mut again = vec![u32::MAX; CLUSTER * stride];
            search.cluster_rows(first, &mut again, &mut counts, Some(&mut { union }));
            assert!(again == rows, "cluster at {first} in {D}D searched again");
            if longest <= stride {
                let mut expected: Vec<u32> = (0..CLUSTER)
                    .flat_map(|l| rows[l * stride..l * stride + counts[l] as usize].to_vec())
                    .collect();
                let listed = expected.len();
                expected.sort_unstable();
                expected.dedup();
                if (expected.len() * CLUSTER) as f64 <= CLUSTER_WORK * listed as f64 {
                    assert_eq!(
                        &slot[..kept as usize],
                        expected.as_slice(),
                        "cluster at {first}"
                    );
                } else {
                    assert_eq!(kept, 0, "cluster at {first} in {D}D");
                }
            }
        }
        // Those that straddle two rows of cells span the box, and are searched one by one.
        assert!(
            searched * 2 >= n / CLUSTER,
            "{searched} clusters searched as one in {D}D"
        );
    }
    // Eight particles from the corners of the box are searched one by one.
    let spread: Vec<usize> = (0..CLUSTER).map(|l| l * (n / CLUSTER)).collect();
    let apart: Vec<_> = spread
        .iter()
        .map(|&i| x[i])
        .chain(x.iter().copied())
        .collect();
    let kinds: Vec<_> = spread
        .iter()
        .map(|&i| kind[i])
        .chain(kind.iter().copied())
        .collect();
    grid.build(&apart).unwrap();
    grid.mark_cells(&mut material_cells, |i| kinds[i].is_material());
    let search = Search {
        grid: &grid,
        x: &apart,
        kind: &kinds,
        material_cells: &material_cells,
        r2max: radius * radius,
        radius,
        stride: 256,
    };
    let (mut rows, mut counts) = (vec![0u32; CLUSTER * 256], [0u32; CLUSTER]);
    assert!(
        search
            .cluster_rows(0, &mut rows, &mut counts, None)
            .is_none()
    );
}

#[test]
fn a_cluster_searched_as_one_finds_the_rows_of_its_particles() {
    // About 2.5 particles per cell, 31 neighbours per row in 2D and 82 in 3D.
    check_cluster_search::<2>(0.05, 21);
    check_cluster_search::<3>(0.17, 22);
}

/// The union of rows, by bitset over a narrow range of indices and by sorting over a wide one,
/// is the ascending set of their entries.
#[test]
fn union_of_rows_by_bitset_and_by_sorting() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(18);
    let mut scratch = UnionScratch::new();
    for (base, spread) in [(1000u32, 900u32), (5, 200_000), (3000, 700)] {
        let rows: Vec<Vec<u32>> = (0..CLUSTER)
            .map(|_| {
                (0..40)
                    .map(|_| base + rng.random_range(0..spread))
                    .collect()
            })
            .collect();
        let mut expected: Vec<u32> = rows.iter().flatten().copied().collect();
        expected.sort_unstable();
        expected.dedup();
        let union = scratch.union_of(rows.iter().map(Vec::as_slice));
        assert_eq!(union, expected.as_slice(), "spread {spread}");
    }
    assert!(scratch.union_of(std::iter::empty()).is_empty());
}
