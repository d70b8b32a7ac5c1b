//! Columnar JSON of sample columns (pure): `{"t": [...], "z_s": [...]}`, the data shape of
//! uPlot. Numbers are written in the shortest form that reads back to the same f64; a
//! non-finite value (never stored, but a derived value could overflow) is `null`.

use super::Column;
use std::fmt::Write as _;

/// Columnar JSON of the columns, in the given order.
#[must_use]
pub fn columns_json(columns: &[Column<'_>]) -> String {
    let n: usize = columns.iter().map(|(_, v)| v.len()).sum();
    let mut out = String::with_capacity(16 + n * 22);
    out.push('{');
    let mut buf = zmij::Buffer::new();
    for (i, (name, values)) in columns.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        let _ = write!(out, "{}:[", serde_json::Value::from(*name));
        for (k, v) in values.iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            if v.is_finite() {
                out.push_str(buf.format_finite(*v));
            } else {
                out.push_str("null");
            }
        }
        out.push(']');
    }
    out.push('}');
    out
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
