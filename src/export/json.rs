//! Columnar JSON of sample columns (pure): `{"t": [...], "z_s": [...]}`, the data shape of
//! uPlot. Numbers are written in the shortest form that reads back to the same f64; a
//! non-finite value (never stored, but a derived value could overflow) is `null`.

use super::Column;
use super::chunks::JsonChunks;

/// Columnar JSON of the columns, in the given order.
#[must_use]
pub fn columns_json(columns: &[Column<'_>]) -> String {
    JsonChunks::new(columns.to_vec()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_is_columnar_and_reads_back_exactly() {
        let t = [0.0, 0.001];
        let z = [1.0 / 3.0, f64::NAN];
        let text = columns_json(&[("t", &t), ("z_s", &z)]);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["z_s"][0].as_f64(), Some(1.0 / 3.0));
        assert!(v["z_s"][1].is_null());
    }
}
