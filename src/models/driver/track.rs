//! A track for the path-following driver: curvature and speed against arc length from a
//! CSV file, its centre line integrated from the origin heading along +x, and the
//! projection of a vehicle position onto it (Frenet coordinates).

/// The track, sampled at the file's rows.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    pub s: Vec<f64>,
    pub curvature: Vec<f64>,
    pub speed: Vec<f64>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub heading: Vec<f64>,
}

/// Where a point lies relative to the track.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// Arc length of the closest centre-line point.
    pub s: f64,
    /// Signed distance from the centre line, positive to the left of the direction of travel.
    pub lateral: f64,
    /// Track heading at `s`.
    pub heading: f64,
    /// The segment the point projects on (a hint for the next search).
    pub segment: usize,
}

/// Sub-steps per row interval when integrating the centre line (the curvature is linear
/// between rows, so the heading is exact; the position error is of the order of
/// (ds/n)²·|κ'|).
const SUBSTEPS: usize = 20;

impl Track {
    /// Rows `arcLength, curvature, speed` (m, 1/m, m/s); `#` comments and a header line
    /// allowed; arc length strictly increasing, speed ≥ 0.
    pub fn parse(name: &str, text: &str) -> Result<Track, String> {
        let rows = super::csv::numeric_rows::<3>(
            "track",
            name,
            text,
            "arcLength, curvature, speed",
            ("arc length", "m"),
            |r| (r[2] < 0.0).then(|| format!("speed {} m/s is negative", r[2])),
        )?;
        let column = |c: usize| -> Vec<f64> { rows.iter().map(|(_, r)| r[c]).collect() };
        let (s, curvature, speed) = (column(0), column(1), column(2));
        let n = s.len();
        let (mut x, mut y, mut heading) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 1..n {
            let ds = (s[i] - s[i - 1]) / SUBSTEPS as f64;
            let (k0, k1) = (curvature[i - 1], curvature[i]);
            let (mut px, mut py, mut h) = (x[i - 1], y[i - 1], heading[i - 1]);
            for j in 0..SUBSTEPS {
                // midpoint rule on the position, exact heading for linear curvature
                let f = |t: f64| k0 + (k1 - k0) * t;
                let (t0, t1) = (j as f64 / SUBSTEPS as f64, (j + 1) as f64 / SUBSTEPS as f64);
                let hm = h + ds * (f(t0) + f((t0 + t1) / 2.0)) / 4.0;
                px += ds * hm.cos();
                py += ds * hm.sin();
                h += ds * (f(t0) + f(t1)) / 2.0;
            }
            x[i] = px;
            y[i] = py;
            heading[i] = h;
        }
        Ok(Track {
            s,
            curvature,
            speed,
            x,
            y,
            heading,
        })
    }

    pub fn length(&self) -> f64 {
        self.s[self.s.len() - 1] - self.s[0]
    }

    /// Linear interpolation of a sampled quantity at arc length `s` (held at the ends).
    fn at(&self, values: &[f64], s: f64) -> f64 {
        let n = self.s.len();
        if s <= self.s[0] {
            return values[0];
        }
        if s >= self.s[n - 1] {
            return values[n - 1];
        }
        let i = self.s.partition_point(|&x| x <= s) - 1;
        let t = (s - self.s[i]) / (self.s[i + 1] - self.s[i]);
        values[i] + t * (values[i + 1] - values[i])
    }

    pub fn curvature_at(&self, s: f64) -> f64 {
        self.at(&self.curvature, s)
    }

    pub fn speed_at(&self, s: f64) -> f64 {
        self.at(&self.speed, s)
    }

    /// The centre-line point at arc length `s`, and the heading there. Between rows the
    /// curvature is linear, so the heading is a quadratic in the distance from the row and
    /// the position is its cosine and sine integrated by Simpson's rule (rows are a metre
    /// or so apart: the error is far below a millimetre). Beyond either end the line goes on
    /// straight along the end's heading.
    pub fn point_at(&self, s: f64) -> (f64, f64, f64) {
        let n = self.s.len();
        let (i, d) = if s <= self.s[0] {
            (0, s - self.s[0])
        } else if s >= self.s[n - 1] {
            (n - 1, s - self.s[n - 1])
        } else {
            let i = self.s.partition_point(|&x| x <= s) - 1;
            (i, s - self.s[i])
        };
        let (k0, dk) = if i + 1 < n && d > 0.0 {
            let k0 = self.curvature[i];
            (
                k0,
                (self.curvature[i + 1] - k0) / (self.s[i + 1] - self.s[i]),
            )
        } else {
            (0.0, 0.0)
        };
        let heading = |q: f64| self.heading[i] + k0 * q + 0.5 * dk * q * q;
        let (h0, hm, h1) = (heading(0.0), heading(0.5 * d), heading(d));
        let x = self.x[i] + d / 6.0 * (h0.cos() + 4.0 * hm.cos() + h1.cos());
        let y = self.y[i] + d / 6.0 * (h0.sin() + 4.0 * hm.sin() + h1.sin());
        (x, y, h1)
    }

    /// Projects (x, y) onto the centre line, searching the segments near `hint` first (a
    /// vehicle moves a few metres per sample) and the whole track when that finds nothing
    /// within 20 m. Deterministic; no allocation.
    pub fn project(&self, x: f64, y: f64, hint: usize) -> Projection {
        let n = self.s.len() - 1;
        let best_in = |lo: usize, hi: usize| {
            let mut best = (f64::INFINITY, 0usize, 0.0);
            for i in lo..hi.min(n) {
                let (ax, ay) = (self.x[i], self.y[i]);
                let (dx, dy) = (self.x[i + 1] - ax, self.y[i + 1] - ay);
                let len2 = dx * dx + dy * dy;
                let t = (((x - ax) * dx + (y - ay) * dy) / len2).clamp(0.0, 1.0);
                let (px, py) = (ax + t * dx - x, ay + t * dy - y);
                let d2 = px * px + py * py;
                if d2 < best.0 {
                    best = (d2, i, t);
                }
            }
            best
        };
        let lo = hint.saturating_sub(10);
        let mut best = best_in(lo, hint + 60);
        if best.0 > 400.0 {
            best = best_in(0, n);
        }
        let (_, i, t) = best;
        let (dx, dy) = (self.x[i + 1] - self.x[i], self.y[i + 1] - self.y[i]);
        let len = (dx * dx + dy * dy).sqrt();
        let (rx, ry) = (x - self.x[i], y - self.y[i]);
        Projection {
            s: self.s[i] + t * (self.s[i + 1] - self.s[i]),
            lateral: (dx * ry - dy * rx) / len,
            heading: self.heading[i] + t * (self.heading[i + 1] - self.heading[i]),
            segment: i,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Independent figures of DOMAIN.md §7.3: 2050 m, 101.8 s, curvature in
    /// [−1/40, 1/80], speed 39.4–90 km/h; the heading turned by Σ∫κ ds of the segments.
    #[test]
    fn the_shipped_track_is_the_synthetic_track() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("resources/tracks/synthetic_track.csv");
        let t = Track::parse("synthetic", &std::fs::read_to_string(path).unwrap()).unwrap();
        assert_eq!(t.length(), 2050.0);
        let duration: f64 =
            t.s.windows(2)
                .zip(t.speed.windows(2))
                .map(|(s, v)| (s[1] - s[0]) / (0.5 * (v[0] + v[1])))
                .sum();
        assert!((duration - 101.8).abs() < 0.05, "{duration}");
        let (kmin, kmax) = t
            .curvature
            .iter()
            .fold((0.0f64, 0.0f64), |(a, b), &k| (a.min(k), b.max(k)));
        assert!((kmin + 1.0 / 40.0).abs() < 1e-12 && (kmax - 1.0 / 80.0).abs() < 1e-12);
        let vmin = t.speed.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!((vmin * 3.6 - 39.4).abs() < 0.05, "{}", vmin * 3.6);
        // clothoid–arc–clothoid turns by (l1/2 + l2 + l3/2)·κ
        let turns = (20.0 + 120.0 + 20.0) / 120.0 - (15.0 + 70.0 + 15.0) / 60.0
            + (25.0 + 200.0 + 25.0) / 250.0
            - (12.5 + 50.0 + 12.5) / 40.0;
        let end = *t.heading.last().unwrap();
        assert!((end - turns).abs() < 1e-9, "{end} vs {turns}");
    }

    #[test]
    fn a_circle_is_a_circle_and_points_project_onto_it() {
        // a quarter circle of radius 50 m, 1 m rows
        let r = 50.0;
        let n = (r * std::f64::consts::FRAC_PI_2) as usize;
        let text: String = (0..=n).map(|i| format!("{i}, {}, 10\n", 1.0 / r)).collect();
        let t = Track::parse("circle", &text).unwrap();
        let (i, s) = (n, n as f64);
        // the centre line lies on the circle around (0, r)
        let d = (t.x[i].powi(2) + (t.y[i] - r).powi(2)).sqrt();
        assert!((d - r).abs() < 1e-5, "{d}");
        assert!((t.heading[i] - s / r).abs() < 1e-12);
        // a point 0.5 m inside (to the left) of the arc at s = 30 m
        let a = 30.0 / r;
        let (x, y) = ((r - 0.5) * a.sin(), r - (r - 0.5) * a.cos());
        let p = t.project(x, y, 0);
        assert!((p.lateral - 0.5).abs() < 1e-3, "{p:?}");
        assert!((p.s - 30.0).abs() < 0.02, "{p:?}");
        assert!((p.heading - a).abs() < 1e-3, "{p:?}");
    }

    #[test]
    fn bad_tracks_are_reported_with_the_line() {
        let e = Track::parse("t.csv", "0,0,1\n1,x,1\n").unwrap_err();
        assert!(
            e.contains("t.csv, line 2") && e.contains("three numbers"),
            "{e}"
        );
        let e = Track::parse("t.csv", "0,0,1\n0,0,1\n").unwrap_err();
        assert!(e.contains("not after"), "{e}");
        let e = Track::parse("t.csv", "0,0,1\n1,0,-1\n").unwrap_err();
        assert!(e.contains("negative"), "{e}");
        let e = Track::parse("t.csv", "0,0\n1,0\n").unwrap_err();
        assert!(e.contains("line 1") && e.contains("three finite"), "{e}");
    }
}
