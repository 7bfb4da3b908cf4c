//! The graph builder: grid numbering, neighbourhoods, CSV nodes, and what is left out.

use super::*;
use crate::env::analytic::DeepOcean;

fn grid(rows: usize, cols: usize) -> Vec<Node> {
    GridSpec {
        lat_min_deg: 43.0,
        lon_min_deg: 7.0,
        lat_max_deg: 43.2,
        lon_max_deg: 7.3,
        rows,
        cols,
    }
    .nodes()
}

fn need() -> DepthNeed {
    DepthNeed {
        min_depth_m: 40.0,
        leg_sample_m: 500.0,
    }
}

#[test]
fn a_grid_numbers_its_nodes_from_the_north_west_corner() {
    let nodes = grid(5, 6);
    assert_eq!(nodes.len(), 30);
    assert_eq!((nodes[0].lat_deg, nodes[0].lon_deg), (43.2, 7.0));
    assert_eq!(nodes[5].lon_deg, 7.3);
    assert_eq!(nodes[6].cell, Some((1, 0)));
    assert!((nodes[29].lat_deg - 43.0).abs() < 1e-12 && (nodes[29].lon_deg - 7.3).abs() < 1e-12);
}

#[test]
fn neighbourhoods_have_the_expected_leg_counts() {
    let count = |n: Neighbourhood| {
        Graph::build(grid(5, 6), n, &DeepOcean, need(), &NoGoZones::default())
            .edges
            .len()
    };
    // 4-neighbour: 5·5 horizontal + 4·6 vertical pairs, both ways.
    assert_eq!(count(Neighbourhood::Four), 2 * (25 + 24));
    // 8-neighbour adds 2 diagonals per 4·5 squares.
    assert_eq!(count(Neighbourhood::Eight), 2 * (25 + 24 + 40));
    assert_eq!(count(Neighbourhood::All), 30 * 29);
}

#[test]
fn csv_nodes_join_their_nearest_both_ways() {
    let text = "name,lat_deg,lon_deg\na,43,7\nb,43,7.01\nc,43,7.02\nd,43,7.5\ne,43.4,7\n";
    let nodes = nodes_from_csv(text, "t.csv").unwrap();
    assert_eq!(nodes.len(), 5);
    assert_eq!(nodes[3].id, 3);
    let g = Graph::build(
        nodes,
        Neighbourhood::Four,
        &DeepOcean,
        need(),
        &NoGoZones::default(),
    );
    for &(a, b) in &g.edges {
        assert!(g.edges.contains(&(b, a)), "leg {a}->{b} has no way back");
    }
    // a is among everyone's 4 nearest of 4 others: it joins all.
    assert_eq!(g.edges.iter().filter(|e| e.0 == 0).count(), 4);
}

#[test]
fn bad_csv_rows_are_named() {
    for (text, says) in [
        ("a,43,7\nb,x,7\n", "row 2"),
        ("a,43\n", "2 fields"),
        ("a,95,7\n", "not a position"),
        ("a,43,7\na,43,8\n", "given twice"),
        ("", "no nodes"),
        ("a,NaN,7\n", "not a position"),
    ] {
        let e = nodes_from_csv(text, "n.csv").unwrap_err();
        assert!(e.contains(says) && e.contains("n.csv"), "{text:?}: {e}");
    }
}

#[test]
fn bad_grids_are_refused_with_the_reason() {
    for (text, says) in [
        ("43,7,44,8,5", "LAT_MIN,LON_MIN"),
        ("44,7,43,8,5,6", "north of"),
        ("43,8,44,7,5,6", "east of"),
        ("43,7,44,8,0,6", "at least 1"),
        ("43,7,44,8,1000,1000", "more than"),
        ("43,7,nan,8,5,6", "not a number"),
        ("43,7,44,8,5,6.5", "whole number"),
    ] {
        let e = text.parse::<GridSpec>().unwrap_err();
        assert!(e.contains(says), "{text}: {e}");
    }
}

#[test]
fn land_shallows_and_legs_across_land_are_left_out_and_reported() {
    use crate::env::scenario::LigurianSea;
    let sea = LigurianSea::new(0.0);
    // A row from the French coast out to sea: the first node is ashore, a leg along it
    // from deep water to deep water does not cross land.
    let nodes = vec![
        Node {
            id: 0,
            name: "ashore".into(),
            lat_deg: 43.75,
            lon_deg: 7.27,
            cell: None,
        },
        Node {
            id: 1,
            name: "shelf".into(),
            lat_deg: 43.68,
            lon_deg: 7.30,
            cell: None,
        },
        Node {
            id: 2,
            name: "deep".into(),
            lat_deg: 43.3,
            lon_deg: 7.6,
            cell: None,
        },
    ];
    let shelf_depth = sea
        .seabed_depth_m(GeoPoint::new(43.68, 7.30))
        .expect("analytic");
    let g = Graph::build(
        nodes,
        Neighbourhood::All,
        &sea,
        DepthNeed {
            min_depth_m: shelf_depth + 1.0,
            leg_sample_m: 500.0,
        },
        &NoGoZones::default(),
    );
    assert_eq!(g.nodes.len(), 1, "{:?}", g.excluded);
    assert!(matches!(g.excluded[0].why, Exclusion::Land { .. }));
    assert!(matches!(g.excluded[1].why, Exclusion::TooShallow { .. }));
    assert!(g.require(0).unwrap_err().contains("on land"));
    assert!(g.require(7).unwrap_err().contains("no node 7"));
}
