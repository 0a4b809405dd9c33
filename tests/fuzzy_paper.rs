//! The fuzzy term against the paper's own numbers (Sahamijoo, Piltan et al. 2016): its
//! worked example (e = -0.06664, de = -0.6: centre of gravity +1.5) and the cells of its
//! Table 2 that the project has (the row de = -0.6 at e = -0.06 .. 0.04, and the corner
//! cells F(-0.1, -1) = 1.40, F(0, -1) = 1.25), under both readings of the output universe
//! (docs/spec.md section 4). The paper is not consistent with itself: Table 2's inside
//! agrees with the universe cut at +-1.5 to its printed digits, the worked example only with
//! full NB/PB triangles and without a rule that fires, and the corner cells with neither.

use smc_fmu::fuzzy::{pd_like_with, OutputSupport};

/// Fine enough that the grid's error is far below the paper's printed 3 decimals.
const FINE: usize = 100_001;

/// Table 2, row de = -0.6: (e, F) with the digits the paper prints.
const ROW: [(f64, f64); 6] = [
    (-0.06, 0.923),
    (-0.04, 0.888),
    (-0.02, 0.635),
    (0.0, 0.619),
    (0.02, 0.464),
    (0.04, 0.222),
];

#[test]
fn table_2_inside_is_the_universe_cut_at_its_printed_digits() {
    let f = pd_like_with(OutputSupport::Universe);
    for (e, paper) in ROW {
        let got = f.infer(e, -0.6, 101);
        // The engine's default, 101 points: within the paper's rounding (half a unit of
        // its last digit) plus 1e-3 of the discrete centroid's grid error.
        assert!(
            (got - paper).abs() < 1.5e-3,
            "F({e}, -0.6) = {got}, Table 2 {paper}"
        );
    }
    // The fit is the 101-point discrete centroid's: the continuous one (the limit of a fine
    // grid) is off the printed digits by more than their rounding in some cells.
    let limit_off = ROW
        .iter()
        .filter(|(e, paper)| (f.infer(*e, -0.6, FINE) - paper).abs() > 5e-4)
        .count();
    assert!(limit_off > 0, "the continuous centroid fits Table 2 too");
    // The full-triangle reading is far off there: it is not what Table 2 computed.
    let full = pd_like_with(OutputSupport::FullSets);
    let off = ROW
        .iter()
        .filter(|(e, paper)| (full.infer(*e, -0.6, FINE) - paper).abs() > 0.05);
    assert_eq!(
        off.count(),
        5,
        "only e = 0.04 (no PB or NB clipped there) agrees"
    );
}

#[test]
fn the_corner_cells_agree_with_neither_reading() {
    // F(-0.1, -1) and F(0, -1): one rule fires fully, to PB. Cut at 1.5 its centroid is
    // that of the triangle's rising half, 4/3 (on 101 points 1.343); whole, 1.5. The paper
    // prints 1.40 and 1.25: the same rule, two different numbers.
    let cut = pd_like_with(OutputSupport::Universe);
    let full = pd_like_with(OutputSupport::FullSets);
    for (e, paper) in [(-0.1, 1.40), (0.0, 1.25)] {
        let (c, w) = (cut.infer(e, -1.0, FINE), full.infer(e, -1.0, FINE));
        assert!(
            (c - 4.0 / 3.0).abs() < 1e-4 && (w - 1.5).abs() < 1e-9,
            "{c} {w}"
        );
        assert!(
            (c - paper).abs() > 0.05 && (w - paper).abs() > 0.05,
            "F({e}, -1)"
        );
        assert!((cut.infer(e, -1.0, 101) - 1.343).abs() < 1e-3);
    }
}

#[test]
fn the_worked_example_needs_full_triangles_and_one_rule_fewer() {
    // e = -0.06664: NM ~ 1 (NS 0.0008); de = -0.6: N 0.5, Z 0.25. The rules fired are
    // (NM, N) -> PB at 0.5, (NM, Z) -> PM at 0.25 and the NS ones at 0.0008. The paper's
    // +1.5 is the centroid of PB clipped at 0.5 alone, whole: (NM, Z) -> PM is left out.
    let (e, de) = (-0.06664, -0.6);
    let cut = pd_like_with(OutputSupport::Universe).infer(e, de, FINE);
    let full = pd_like_with(OutputSupport::FullSets).infer(e, de, FINE);
    assert!((cut - 1.107).abs() < 1e-3, "{cut}");
    assert!((full - 1.327).abs() < 1e-3, "{full}");
    // PB clipped at 0.5 alone, whole: exactly the paper's 1.5.
    let pb_alone = pd_like_with(OutputSupport::FullSets).infer(-0.1, -0.6, FINE);
    assert!((pb_alone - 1.5).abs() < 1e-9, "{pb_alone}");
}
