//! The boost curve: assist torque against input torque and vehicle speed, a table read
//! from a CSV file and interpolated bilinearly.
//!
//! The file's first line that is not a comment holds the speeds: a label, then the speeds
//! in m/s, increasing. Each further line is an input torque in N·m, increasing from 0,
//! then the assist torque at the pinion in N·m for each speed, non-decreasing down each
//! column and 0 at input 0 (so that the curve is continuous through 0). The curve is odd,
//! assist(−T) = −assist(T), and held beyond the table: at the last row's assist for larger
//! torques, at the first or last column for speeds outside the table.

/// The table, as parsed.
#[derive(Clone, Debug, PartialEq)]
pub struct BoostCurve {
    /// Speeds of the columns, m/s, increasing.
    pub speeds: Vec<f64>,
    /// Input torques of the rows, N·m, increasing from 0.
    pub torques: Vec<f64>,
    /// Assist torque, N·m, row by row: `assist[row * speeds.len() + column]`.
    pub assist: Vec<f64>,
}

fn numbers(fields: &[&str]) -> Option<Vec<f64>> {
    fields
        .iter()
        .map(|f| f.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect()
}

impl BoostCurve {
    /// Parses the file's text; errors name the file, the line and what was expected.
    pub fn parse(name: &str, text: &str) -> Result<BoostCurve, String> {
        let err = |line: usize, what: String| format!("boost table {name}, line {line}: {what}");
        let mut speeds: Option<Vec<f64>> = None;
        let mut torques: Vec<f64> = Vec::new();
        let mut assist: Vec<f64> = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let n = i + 1;
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split([',', ';']).map(str::trim).collect();
            let Some(columns) = &speeds else {
                let s = numbers(&fields[1..])
                    .filter(|s| !s.is_empty())
                    .ok_or_else(|| {
                        err(
                            n,
                            format!(
                                "expected the speeds 'label, v1, v2, ...' (m/s), found '{line}'"
                            ),
                        )
                    })?;
                if s[0] < 0.0 || s.windows(2).any(|w| w[1] <= w[0]) {
                    return Err(err(
                        n,
                        format!("speeds must be ≥ 0 m/s and increasing, found '{line}'"),
                    ));
                }
                speeds = Some(s);
                continue;
            };
            let m = columns.len();
            let row = numbers(&fields)
                .filter(|r| r.len() == m + 1)
                .ok_or_else(|| {
                    err(
                        n,
                        format!(
                            "expected {} finite numbers 'inputTorque, assist at each of the {m} speeds', found '{line}'",
                            m + 1
                        ),
                    )
                })?;
            let t = row[0];
            match torques.last() {
                None if t != 0.0 => {
                    return Err(err(
                        n,
                        format!("the first row is the input torque 0 N·m, found {t}"),
                    ));
                }
                None if row[1..].iter().any(|&a| a != 0.0) => {
                    return Err(err(
                        n,
                        "the assist at input 0 must be 0 (the curve is odd and continuous through 0)".into(),
                    ));
                }
                Some(&last) if t <= last => {
                    return Err(err(
                        n,
                        format!("input torque {t} N·m is not after the previous {last} N·m"),
                    ));
                }
                _ => {}
            }
            if !torques.is_empty() {
                let prev = &assist[assist.len() - m..];
                if let Some(j) = (0..m).find(|&j| row[1 + j] < prev[j]) {
                    return Err(err(
                        n,
                        format!(
                            "the assist at {} m/s falls from {} to {} N·m; a boost curve does not decrease with the input torque",
                            columns[j],
                            prev[j],
                            row[1 + j]
                        ),
                    ));
                }
            }
            torques.push(t);
            assist.extend_from_slice(&row[1..]);
        }
        let Some(speeds) = speeds else {
            return Err(format!("boost table {name}: no speeds line and no rows"));
        };
        if torques.len() < 2 {
            return Err(format!(
                "boost table {name}: needs at least two torque rows, found {}",
                torques.len()
            ));
        }
        Ok(BoostCurve {
            speeds,
            torques,
            assist,
        })
    }

    /// Assist torque for input torque `t` at speed `v` (|v| is used): odd in `t`, bilinear
    /// inside the table, held outside it. Binary searches only: no allocation.
    pub fn at(&self, t: f64, v: f64) -> f64 {
        let (ti, tf) = locate(&self.torques, t.abs());
        let (vi, vf) = locate(&self.speeds, v.abs());
        let m = self.speeds.len();
        let a = |r: usize, c: usize| self.assist[r * m + c];
        let r1 = (ti + 1).min(self.torques.len() - 1);
        let c1 = (vi + 1).min(m - 1);
        let low = a(ti, vi) + vf * (a(ti, c1) - a(ti, vi));
        let high = a(r1, vi) + vf * (a(r1, c1) - a(r1, vi));
        let a = low + tf * (high - low);
        if t < 0.0 { -a } else { a }
    }

    /// The largest slope d(assist)/d(input) of any column: the highest local boost gain.
    pub fn max_slope(&self) -> f64 {
        let m = self.speeds.len();
        let mut best = 0.0_f64;
        for r in 1..self.torques.len() {
            let dt = self.torques[r] - self.torques[r - 1];
            for c in 0..m {
                best = best.max((self.assist[r * m + c] - self.assist[(r - 1) * m + c]) / dt);
            }
        }
        best
    }
}

/// The interval of `x` in the increasing `grid` and the fraction within it; 0 below the
/// grid, the last point (fraction 0) above it.
fn locate(grid: &[f64], x: f64) -> (usize, f64) {
    let n = grid.len();
    // a NaN takes the first point too, rather than an index before the grid
    if n == 1 || x.is_nan() || x <= grid[0] {
        return (0, 0.0);
    }
    if x >= grid[n - 1] {
        return (n - 1, 0.0);
    }
    let i = grid.partition_point(|&g| g <= x) - 1;
    (i, (x - grid[i]) / (grid[i + 1] - grid[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = "# a test table\n\
        torque \\ speed [m/s], 0, 10\n\
        0, 0, 0\n\
        1, 4, 1\n\
        3, 10, 2\n";

    #[test]
    fn interpolates_bilinearly_odd_and_held() {
        let c = BoostCurve::parse("small.csv", SMALL).unwrap();
        assert_eq!(c.at(0.0, 0.0), 0.0);
        assert_eq!(c.at(1.0, 0.0), 4.0);
        assert_eq!(c.at(0.5, 0.0), 2.0);
        // bilinear, by hand: at t = 2 the rows 1 and 3 give 7 (v = 0) and 1.5 (v = 10);
        // at v = 4, 7 + 0.4·(1.5 − 7) = 4.8
        assert!((c.at(2.0, 4.0) - 4.8).abs() < 1e-12);
        assert!((c.at(-2.0, -4.0) + 4.8).abs() < 1e-12);
        // held beyond the table in both directions
        assert_eq!(c.at(10.0, 0.0), 10.0);
        assert_eq!(c.at(10.0, 50.0), 2.0);
        assert_eq!(c.at(-10.0, 50.0), -2.0);
        assert_eq!(c.max_slope(), 4.0);
    }

    /// A NaN input or speed takes the curve's first point instead of indexing before the
    /// grid (the panic fuzz/ found behind a restored state).
    #[test]
    fn a_nan_takes_the_first_point() {
        let c = BoostCurve::parse("small.csv", SMALL).unwrap();
        assert_eq!(c.at(f64::NAN, 0.0), c.at(0.0, 0.0));
        assert_eq!(c.at(1.0, f64::NAN), c.at(1.0, 0.0));
    }

    #[test]
    fn the_shipped_curve_parses() {
        let text = include_str!("../../../resources/assist/boost_curve.csv");
        let c = BoostCurve::parse("boost_curve.csv", text).unwrap();
        assert!(c.speeds.len() >= 3 && c.torques.len() >= 5);
        // parking needs the most: the assist falls with speed at every torque
        for t in [1.0, 2.0, 4.0] {
            let a: Vec<f64> = c.speeds.iter().map(|&v| c.at(t, v)).collect();
            assert!(a.windows(2).all(|w| w[1] <= w[0]), "{t}: {a:?}");
        }
    }

    #[test]
    fn malformed_tables_name_the_file_the_line_and_what_was_expected() {
        let cases: &[(&str, &str)] = &[
            ("", "no speeds line and no rows"),
            (
                "label\n0,0\n",
                "line 1: expected the speeds 'label, v1, v2, ...' (m/s), found 'label'",
            ),
            (
                "x, 10, 5\n",
                "line 1: speeds must be ≥ 0 m/s and increasing",
            ),
            (
                "x, 0, 10\n0, 0\n",
                "line 2: expected 3 finite numbers 'inputTorque, assist at each of the 2 speeds', found '0, 0'",
            ),
            (
                "x, 0, 10\n0, 0, zero\n",
                "line 2: expected 3 finite numbers",
            ),
            ("x, 0, 10\n0, 0, inf\n", "line 2: expected 3 finite numbers"),
            (
                "x, 0, 10\n0.5, 0, 0\n",
                "line 2: the first row is the input torque 0 N·m, found 0.5",
            ),
            (
                "x, 0, 10\n0, 1, 0\n",
                "line 2: the assist at input 0 must be 0",
            ),
            (
                "x, 0, 10\n0, 0, 0\n\n# c\n2, 3, 1\n1, 4, 1\n",
                "line 6: input torque 1 N·m is not after the previous 2 N·m",
            ),
            (
                "x, 0, 10\n0, 0, 0\n1, 4, 1\n2, 3, 1\n",
                "line 4: the assist at 0 m/s falls from 4 to 3 N·m",
            ),
            (
                "x, 0, 10\n0, 0, 0\n",
                "needs at least two torque rows, found 1",
            ),
        ];
        for (text, want) in cases {
            let e = BoostCurve::parse("bad.csv", text).unwrap_err();
            assert!(e.starts_with("boost table bad.csv"), "{e}");
            assert!(e.contains(want), "{text:?}: {e}");
        }
    }
}
