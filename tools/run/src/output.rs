//! A run's recorded rows as a file: CSV (a `time` column and `component.variable`
//! headers, every value with the digits that read back to the same double) or NumPy's
//! `.npy` (a structured array of float64 fields under the same names, which
//! `numpy.load` reads without parsing).

use std::io::{self, BufWriter, Write};
use std::path::Path;

pub fn write(path: &Path, columns: &[String], rows: &[f64]) -> io::Result<()> {
    let f = std::fs::File::create(path)?;
    let mut w = BufWriter::with_capacity(1 << 20, f);
    if path.extension().is_some_and(|e| e == "npy") {
        npy(&mut w, columns, rows)?;
    } else {
        csv(&mut w, columns, rows)?;
    }
    w.flush()
}

fn csv(w: &mut impl Write, columns: &[String], rows: &[f64]) -> io::Result<()> {
    let quoted: Vec<String> = columns.iter().map(|c| csv_field(c)).collect();
    writeln!(w, "{}", quoted.join(","))?;
    for row in rows.chunks(columns.len().max(1)) {
        for (i, x) in row.iter().enumerate() {
            if i > 0 {
                w.write_all(b",")?;
            }
            // Debug: the shortest text that reads back as the same double
            write!(w, "{x:?}")?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// NPY format 1.0 (2.0 when the header is longer than 65535 bytes): a little-endian
/// structured array of shape (rows,).
fn npy(w: &mut impl Write, columns: &[String], rows: &[f64]) -> io::Result<()> {
    let fields: Vec<String> = columns
        .iter()
        .map(|c| {
            format!(
                "('{}', '<f8')",
                c.replace('\\', "\\\\").replace('\'', "\\'")
            )
        })
        .collect();
    let n = rows.len() / columns.len().max(1);
    let mut header = format!(
        "{{'descr': [{}], 'fortran_order': False, 'shape': ({n},), }}",
        fields.join(", ")
    );
    // magic (6) + version (2) + length (2 or 4) + header, padded with spaces to a multiple
    // of 64 and ended by a newline
    let long = header.len() + 11 > 65535;
    let prefix = if long { 12 } else { 10 };
    let total = (prefix + header.len() + 1).div_ceil(64) * 64;
    header.push_str(&" ".repeat(total - prefix - header.len() - 1));
    header.push('\n');
    w.write_all(b"\x93NUMPY")?;
    if long {
        w.write_all(&[2, 0])?;
        w.write_all(&(header.len() as u32).to_le_bytes())?;
    } else {
        w.write_all(&[1, 0])?;
        w.write_all(&(header.len() as u16).to_le_bytes())?;
    }
    w.write_all(header.as_bytes())?;
    for x in rows {
        w.write_all(&x.to_le_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_values_read_back_exactly() {
        let mut b = Vec::new();
        let cols = ["time".to_string(), "a.x".to_string()];
        let rows = [0.0, 0.1, 1e-3, 1.0 / 3.0];
        csv(&mut b, &cols, &rows).unwrap();
        let text = String::from_utf8(b).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "time,a.x");
        let back: Vec<f64> = lines[1..]
            .iter()
            .flat_map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()))
            .collect();
        assert_eq!(back, rows);
    }

    #[test]
    fn npy_header_is_aligned_and_describes_the_fields() {
        let mut b = Vec::new();
        let cols = ["time".to_string(), "plant.rack'Position".to_string()];
        npy(&mut b, &cols, &[0.0, 1.5, 0.001, -2.0]).unwrap();
        assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
        let len = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + len) % 64, 0);
        let header = std::str::from_utf8(&b[10..10 + len]).unwrap();
        assert!(
            header.contains("('plant.rack\\'Position', '<f8')"),
            "{header}"
        );
        assert!(header.contains("'shape': (2,)") && header.ends_with('\n'));
        let data = &b[10 + len..];
        assert_eq!(data.len(), 32);
        assert_eq!(f64::from_le_bytes(data[8..16].try_into().unwrap()), 1.5);
    }
}
