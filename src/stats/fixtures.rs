//! Data sets shared by the unit tests of several stages (test builds only).

use super::factor::FactorColumn;

/// The paper's Table 6 (Xue, Shen & Wang 2016): the L9(3^4) columns of nose, material and
/// velocity in run order, and the nine measured critical angles 51 57 63 53 59 67 65 68 69 (deg).
pub(crate) fn table6_l9() -> (Vec<FactorColumn>, [f64; 9]) {
    let nose = ["1", "1", "1", "2", "2", "2", "3", "3", "3"];
    let material = ["1", "2", "3", "1", "2", "3", "1", "2", "3"];
    let velocity = ["1", "2", "3", "2", "3", "1", "3", "1", "2"];
    let y = [51.0, 57.0, 63.0, 53.0, 59.0, 67.0, 65.0, 68.0, 69.0];
    let f = vec![
        FactorColumn::from_labels("nose", nose),
        FactorColumn::from_labels("material", material),
        FactorColumn::from_labels("velocity", velocity),
    ];
    (f, y)
}
