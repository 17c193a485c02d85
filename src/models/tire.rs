//! Pacejka Magic Formula PAC2002 (MF 5.2) pure-slip tyre forces (paper §III-C, eq 9),
//! with coefficients read from a `.tir` property file. Formulas as in DOMAIN.md §3.1
//! (ISO W-axis signs: Fy < 0 for α > 0; γ in rad).

use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::Path;

/// Sections a PAC2002/MF 5.x property file may contain.
/// The tyre file the FrontAssembly and the Vehicle ship in their FMUs' resources folder
/// (their `tyreFile` default), with its licence beside it: (relative path, contents).
pub const SHIPPED_TYRE: &[(&str, &[u8])] = &[
    (
        "tires/Sedan_Pac02Tire.tir",
        include_bytes!("../../resources/tires/Sedan_Pac02Tire.tir"),
    ),
    (
        "tires/LICENSE-Sedan_Pac02Tire.txt",
        include_bytes!("../../resources/tires/LICENSE-Sedan_Pac02Tire.txt"),
    ),
];

const KNOWN_SECTIONS: &[&str] = &[
    "UNITS",
    "MODEL",
    "DIMENSION",
    "SHAPE",
    "VERTICAL",
    "LONG_SLIP_RANGE",
    "SLIP_ANGLE_RANGE",
    "INCLINATION_ANGLE_RANGE",
    "VERTICAL_FORCE_RANGE",
    "SCALING_COEFFICIENTS",
    "LONGITUDINAL_COEFFICIENTS",
    "OVERTURNING_COEFFICIENTS",
    "LATERAL_COEFFICIENTS",
    "ROLLING_COEFFICIENTS",
    "ALIGNING_COEFFICIENTS",
    "TURNSLIP_COEFFICIENTS",
    "CONTACT_COEFFICIENTS",
    "OPERATING_CONDITIONS",
    "INERTIA",
    "STRUCTURAL",
    "TYRE_CONDITIONS",
    "LOADED_RADIUS_COEFFICIENTS",
];

/// Sections whose body is a numeric table, not `KEY = value` lines.
const TABLE_SECTIONS: &[&str] = &["SHAPE"];

/// Keys without which the pure-slip formulas are meaningless; other coefficients default
/// to 0 and scaling factors (L...) to 1.
const REQUIRED: &[&str] = &[
    "FNOMIN",
    "UNLOADED_RADIUS",
    "PCX1",
    "PDX1",
    "PKX1",
    "PCY1",
    "PDY1",
    "PKY1",
    "PKY2",
    "QBZ1",
    "QCZ1",
    "QDZ1",
];

/// Expected units (the formulas are in SI; no conversion is done).
const UNITS: &[(&str, &str)] = &[
    ("LENGTH", "meter"),
    ("FORCE", "newton"),
    ("ANGLE", "radian"),
    ("MASS", "kg"),
    ("TIME", "second"),
];

#[derive(Clone, Debug, PartialEq)]
enum Value {
    Number(f64),
    Text(String),
}

/// A parsed `.tir` file: numeric coefficients by key, text values, ranges.
#[derive(Clone, Debug)]
pub struct TireFile {
    pub name: String,
    numbers: HashMap<String, f64>,
    texts: HashMap<String, String>,
}

impl TireFile {
    pub fn read(path: &Path) -> Result<TireFile, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("tyre file {}: cannot read: {e}", path.display()))?;
        TireFile::parse(&path.display().to_string(), &text)
    }

    /// Parses property-file text; `name` is used in error messages.
    pub fn parse(name: &str, text: &str) -> Result<TireFile, String> {
        let mut numbers = HashMap::new();
        let mut texts = HashMap::new();
        let mut section: Option<String> = None;
        for (i, raw) in text.lines().enumerate() {
            let lineno = i + 1;
            let at = |msg: String| format!("tyre file {name}, line {lineno}: {msg}");
            // comments: '$' and '!' start a comment anywhere outside quotes
            let line = strip_comment(raw).trim();
            if line.is_empty() {
                continue;
            }
            if let Some(rest) = line.strip_prefix('[') {
                let Some(sec) = rest.strip_suffix(']') else {
                    return Err(at(format!("malformed section header '{line}'")));
                };
                let sec = sec.trim().to_ascii_uppercase();
                if !KNOWN_SECTIONS.contains(&sec.as_str()) {
                    return Err(at(format!(
                        "unknown section [{sec}]; expected one of: {}",
                        KNOWN_SECTIONS.join(", ")
                    )));
                }
                section = Some(sec);
                continue;
            }
            let Some(sec) = section.as_deref() else {
                return Err(at(format!("'{line}' before the first [SECTION]")));
            };
            if TABLE_SECTIONS.contains(&sec) {
                continue;
            }
            let Some((key, value)) = line.split_once('=') else {
                return Err(at(format!(
                    "expected 'KEY = value' in section [{sec}], found '{line}'"
                )));
            };
            let key = key.trim().to_ascii_uppercase();
            if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(at(format!("invalid key '{key}'")));
            }
            let value = value.trim();
            let parsed = if let Some(q) = value.strip_prefix('\'') {
                match q.strip_suffix('\'') {
                    Some(s) => Value::Text(s.to_string()),
                    None => {
                        return Err(at(format!("key {key}: unterminated string {value}")));
                    }
                }
            } else {
                match value.parse::<f64>() {
                    Ok(x) if x.is_finite() => Value::Number(x),
                    _ => {
                        return Err(at(format!("key {key}: expected a number, found '{value}'")));
                    }
                }
            };
            match parsed {
                Value::Number(x) => {
                    numbers.insert(key, x);
                }
                Value::Text(s) => {
                    texts.insert(key, s);
                }
            }
        }
        let file = TireFile {
            name: name.to_string(),
            numbers,
            texts,
        };
        file.check()?;
        Ok(file)
    }

    fn check(&self) -> Result<(), String> {
        let name = &self.name;
        for key in REQUIRED {
            if !self.numbers.contains_key(*key) {
                return Err(format!(
                    "tyre file {name}: missing key {key} (a number is required)"
                ));
            }
        }
        if let Some(fmt) = self.texts.get("PROPERTY_FILE_FORMAT") {
            let f = fmt.to_ascii_uppercase();
            if !(f == "PAC2002" || f.starts_with("MF_05") || f == "MF-TYRE") {
                return Err(format!(
                    "tyre file {name}: PROPERTY_FILE_FORMAT '{fmt}' is not supported; expected 'PAC2002' (MF 5.2)"
                ));
            }
        }
        if let Some(fit) = self.numbers.get("FITTYP")
            && *fit != 5.0
            && *fit != 52.0
        {
            return Err(format!(
                "tyre file {name}: FITTYP = {fit} (MF 6.x) is not supported; expected a PAC2002 / MF 5.2 file"
            ));
        }
        for (key, want) in UNITS {
            if let Some(u) = self.texts.get(*key)
                && !u.eq_ignore_ascii_case(want)
            {
                return Err(format!(
                    "tyre file {name}: [UNITS] {key} = '{u}' is not supported; expected '{want}'"
                ));
            }
        }
        for key in ["FNOMIN", "UNLOADED_RADIUS"] {
            let v = self.numbers[key];
            if v <= 0.0 {
                return Err(format!("tyre file {name}: {key} = {v} must be > 0"));
            }
        }
        for (lo, hi) in [
            ("FZMIN", "FZMAX"),
            ("KPUMIN", "KPUMAX"),
            ("ALPMIN", "ALPMAX"),
            ("CAMMIN", "CAMMAX"),
        ] {
            if let (Some(a), Some(b)) = (self.numbers.get(lo), self.numbers.get(hi))
                && a >= b
            {
                return Err(format!("tyre file {name}: {lo} = {a} must be < {hi} = {b}"));
            }
        }
        Ok(())
    }

    pub fn number(&self, key: &str) -> Option<f64> {
        self.numbers.get(key).copied()
    }

    pub fn text(&self, key: &str) -> Option<&str> {
        self.texts.get(key).map(String::as_str)
    }
}

fn strip_comment(line: &str) -> &str {
    let mut in_quote = false;
    for (i, c) in line.char_indices() {
        match c {
            '\'' => in_quote = !in_quote,
            '$' | '!' if !in_quote => return &line[..i],
            _ => {}
        }
    }
    line
}

/// A validity range from the file; unbounded when absent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub min: f64,
    pub max: f64,
}

impl Range {
    fn from(file: &TireFile, lo: &str, hi: &str) -> Range {
        Range {
            min: file.number(lo).unwrap_or(f64::NEG_INFINITY),
            max: file.number(hi).unwrap_or(f64::INFINITY),
        }
    }

    /// The value clamped into the range, and whether clamping happened.
    pub fn clamp(&self, x: f64) -> (f64, bool) {
        let c = x.clamp(self.min, self.max);
        (c, c != x)
    }
}

/// A PAC2002 tyre: coefficients and the file's validity ranges.
#[derive(Clone, Debug)]
pub struct Pac2002 {
    pub tire: Compiled,
    /// VXLOW: speed below which slip quantities are regularised [m/s].
    pub vxlow: f64,
    /// The side the file describes (TYRESIDE): true for LEFT (the default).
    pub left_side: bool,
    pub fz_range: Range,
    pub kappa_range: Range,
    pub alpha_range: Range,
    pub gamma_range: Range,
}

const COEFFICIENTS: &[&str] = &[
    "PCX1", "PDX1", "PDX2", "PDX3", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2", "PKX3", "PHX1",
    "PHX2", "PVX1", "PVX2", "PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PKY1",
    "PKY2", "PKY3", "PHY1", "PHY2", "PHY3", "PVY1", "PVY2", "PVY3", "PVY4", "QBZ1", "QBZ2", "QBZ3",
    "QBZ4", "QBZ5", "QBZ9", "QBZ10", "QCZ1", "QDZ1", "QDZ2", "QDZ3", "QDZ4", "QDZ6", "QDZ7",
    "QDZ8", "QDZ9", "QEZ1", "QEZ2", "QEZ3", "QEZ4", "QEZ5", "QHZ1", "QHZ2", "QHZ3", "QHZ4",
];

const SCALING: &[&str] = &[
    "LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LCY", "LMUY", "LEY", "LKY", "LHY", "LVY",
    "LTR", "LRES",
];

/// Pure-slip forces and moment at one operating point (ISO W axes).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TireForces {
    pub fx: f64,
    pub fy: f64,
    pub mz: f64,
}

impl Pac2002 {
    /// +1 for a wheel on the side the file describes (TYRESIDE), −1 for the other: that
    /// tyre is the file's mirrored, F_y(α, γ) = −F_y,file(−α, −γ) (Mz likewise).
    pub fn mirror(&self, left: bool) -> f64 {
        if left == self.left_side { 1.0 } else { -1.0 }
    }

    /// Coefficients from the file; absent coefficients are 0, absent scaling factors 1.
    pub fn new(file: &TireFile) -> Pac2002 {
        let mut v = [0.0; COEFFICIENTS.len() + SCALING.len()];
        for (i, k) in COEFFICIENTS.iter().enumerate() {
            v[i] = file.number(k).unwrap_or(0.0);
        }
        for (j, k) in SCALING.iter().enumerate() {
            v[COEFFICIENTS.len() + j] = file.number(k).unwrap_or(1.0);
        }
        Pac2002 {
            tire: Compiled {
                v,
                fnomin: file.number("FNOMIN").expect("checked"),
                r0: file.number("UNLOADED_RADIUS").expect("checked"),
            },
            vxlow: file.number("VXLOW").unwrap_or(1.0),
            left_side: !file
                .text("TYRESIDE")
                .is_some_and(|s| s.eq_ignore_ascii_case("RIGHT")),
            fz_range: Range::from(file, "FZMIN", "FZMAX"),
            kappa_range: Range::from(file, "KPUMIN", "KPUMAX"),
            alpha_range: Range::from(file, "ALPMIN", "ALPMAX"),
            gamma_range: Range::from(file, "CAMMIN", "CAMMAX"),
        }
    }
}

/// Coefficients in a fixed array: evaluation without hashing or allocation.
#[derive(Clone, Debug)]
pub struct Compiled {
    v: [f64; COEFFICIENTS.len() + SCALING.len()],
    pub fnomin: f64,
    pub r0: f64,
}

macro_rules! idx {
    ($name:literal) => {{
        const I: usize = index_of($name);
        I
    }};
}

const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

const fn index_of(name: &str) -> usize {
    let mut i = 0;
    while i < COEFFICIENTS.len() {
        if str_eq(COEFFICIENTS[i], name) {
            return i;
        }
        i += 1;
    }
    let mut j = 0;
    while j < SCALING.len() {
        if str_eq(SCALING[j], name) {
            return COEFFICIENTS.len() + j;
        }
        j += 1;
    }
    panic!("unknown coefficient");
}

fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl Compiled {
    /// The same tyre on a road whose friction is `mu` times the file's (scales LMUX, LMUY;
    /// a copy on the stack, no allocation).
    pub fn with_friction_scale(&self, mu: f64) -> Compiled {
        let mut c = self.clone();
        c.v[idx!("LMUX")] *= mu;
        c.v[idx!("LMUY")] *= mu;
        c
    }

    /// Pure-slip Fx(κ), Fy(α, γ), Mz(α, γ) at load `fz` (all inputs already in range).
    pub fn forces(&self, fz: f64, kappa: f64, alpha: f64, gamma: f64) -> TireForces {
        let c = &self.v;
        macro_rules! p {
            ($n:literal) => {
                c[idx!($n)]
            };
        }
        let (fz0, dfz) = self.load(fz);
        let (kya, kxk) = self.stiffness(fz, gamma);
        let (mux, muy) = self.friction(fz, gamma);

        // longitudinal
        let shx = (p!("PHX1") + p!("PHX2") * dfz) * p!("LHX");
        let kx = kappa + shx;
        let cx = p!("PCX1") * p!("LCX");
        let dx = mux * fz;
        let ex = ((p!("PEX1") + p!("PEX2") * dfz + p!("PEX3") * dfz * dfz)
            * (1.0 - p!("PEX4") * sgn(kx))
            * p!("LEX"))
        .min(1.0);
        let bx = kxk / (cx * dx);
        let svx = fz * (p!("PVX1") + p!("PVX2") * dfz) * p!("LVX") * p!("LMUX");
        let fx = dx * (cx * (bx * kx - ex * (bx * kx - (bx * kx).atan())).atan()).sin() + svx;

        // lateral
        let shy = (p!("PHY1") + p!("PHY2") * dfz) * p!("LHY") + p!("PHY3") * gamma;
        let ay = alpha + shy;
        let cy = p!("PCY1") * p!("LCY");
        let dy = muy * fz;
        let ey = ((p!("PEY1") + p!("PEY2") * dfz)
            * (1.0 - (p!("PEY3") + p!("PEY4") * gamma) * sgn(ay))
            * p!("LEY"))
        .min(1.0);
        let by = kya / (cy * dy);
        let svy = fz
            * ((p!("PVY1") + p!("PVY2") * dfz) * p!("LVY")
                + (p!("PVY3") + p!("PVY4") * dfz) * gamma)
            * p!("LMUY");
        let fy = dy * (cy * (by * ay - ey * (by * ay - (by * ay).atan())).atan()).sin() + svy;

        // aligning moment
        let sht = p!("QHZ1") + p!("QHZ2") * dfz + (p!("QHZ3") + p!("QHZ4") * dfz) * gamma;
        let at = alpha + sht;
        let ar = alpha + shy + svy / kya;
        let bt = (p!("QBZ1") + p!("QBZ2") * dfz + p!("QBZ3") * dfz * dfz)
            * (1.0 + p!("QBZ4") * gamma + p!("QBZ5") * gamma.abs())
            * p!("LKY")
            / p!("LMUY");
        let ct = p!("QCZ1");
        let dt = fz
            * (p!("QDZ1") + p!("QDZ2") * dfz)
            * (1.0 + p!("QDZ3") * gamma + p!("QDZ4") * gamma * gamma)
            * (self.r0 / fz0)
            * p!("LTR");
        let et = ((p!("QEZ1") + p!("QEZ2") * dfz + p!("QEZ3") * dfz * dfz)
            * (1.0 + (p!("QEZ4") + p!("QEZ5") * gamma) * (2.0 / PI) * (bt * ct * at).atan()))
        .min(1.0);
        let t =
            dt * (ct * (bt * at - et * (bt * at - (bt * at).atan())).atan()).cos() * alpha.cos();
        let br = p!("QBZ9") * p!("LKY") / p!("LMUY") + p!("QBZ10") * by * cy;
        let dr = fz
            * ((p!("QDZ6") + p!("QDZ7") * dfz) * p!("LRES")
                + (p!("QDZ8") + p!("QDZ9") * dfz) * gamma)
            * self.r0
            * p!("LMUY");
        let mzr = dr * (br * ar).atan().cos() * alpha.cos();
        TireForces {
            fx,
            fy,
            mz: -t * fy + mzr,
        }
    }

    fn p(&self, i: usize) -> f64 {
        self.v[i]
    }

    /// Fz0' and dfz of DOMAIN.md §3.1.
    fn load(&self, fz: f64) -> (f64, f64) {
        let fz0 = self.fnomin * self.p(idx!("LFZO"));
        (fz0, (fz - fz0) / fz0)
    }

    /// Cornering stiffness Kyα [N/rad] and longitudinal slip stiffness Kxκ [N].
    pub fn stiffness(&self, fz: f64, gamma: f64) -> (f64, f64) {
        let p = |i| self.p(i);
        let (fz0, dfz) = self.load(fz);
        let kya = p(idx!("PKY1"))
            * fz0
            * (2.0 * (fz / (p(idx!("PKY2")) * fz0)).atan()).sin()
            * (1.0 - p(idx!("PKY3")) * gamma.abs())
            * p(idx!("LKY"));
        let kxk = fz
            * (p(idx!("PKX1")) + p(idx!("PKX2")) * dfz)
            * (p(idx!("PKX3")) * dfz).exp()
            * p(idx!("LKX"));
        (kya, kxk)
    }

    /// Peak friction coefficients μx, μy at load `fz`.
    pub fn friction(&self, fz: f64, gamma: f64) -> (f64, f64) {
        let p = |i| self.p(i);
        let (_, dfz) = self.load(fz);
        let g2 = gamma * gamma;
        (
            (p(idx!("PDX1")) + p(idx!("PDX2")) * dfz)
                * (1.0 - p(idx!("PDX3")) * g2)
                * p(idx!("LMUX")),
            (p(idx!("PDY1")) + p(idx!("PDY2")) * dfz)
                * (1.0 - p(idx!("PDY3")) * g2)
                * p(idx!("LMUY")),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SEDAN: &str = include_str!("../../resources/tires/Sedan_Pac02Tire.tir");

    fn sedan() -> Compiled {
        Pac2002::new(&TireFile::parse("Sedan_Pac02Tire.tir", SEDAN).unwrap()).tire
    }

    fn close(a: f64, b: f64, rel: f64) {
        assert!((a - b).abs() <= rel * b.abs(), "{a} vs {b}");
    }

    /// DOMAIN.md §3.3, to 0.1 %.
    #[test]
    fn reproduces_domain_table_3_3() {
        let t = sedan();
        let d = |x: f64| x.to_radians();
        let (ky, kx) = t.stiffness(4000.0, 0.0);
        close(ky, -69_608.0, 1e-3);
        close(kx, 89_593.0, 1e-3);
        let (mux, muy) = t.friction(4000.0, 0.0);
        close(mux, 1.1709, 1e-3);
        close(muy, 1.0456, 1e-3);
        for (fz, ky_want, kx_want) in [
            (3000.0, -57_367.0, 63_301.0),
            (5000.0, -77_989.0, 118_877.0),
        ] {
            let (ky, kx) = t.stiffness(fz, 0.0);
            close(ky, ky_want, 1e-3);
            close(kx, kx_want, 1e-3);
        }
        for (a, fy, mz) in [
            (0.0, -37.63, -7.968),
            (1.0, -1202.43, 28.516),
            (2.0, -2173.19, 52.312),
            (4.0, -3359.38, 53.542),
            (8.0, -3998.48, 8.184),
            (10.19, -4033.9, f64::NAN),
        ] {
            let f = t.forces(4000.0, 0.0, d(a), 0.0);
            close(f.fy, fy, 1e-3);
            if !mz.is_nan() {
                close(f.mz, mz, 1e-3);
            }
        }
        let f = t.forces(4000.0, 0.0, d(2.0), d(2.0));
        close(f.fy, -2300.93, 1e-3);
        close(f.mz, 44.992, 1e-3);
        for (k, fx) in [
            (0.02, 1801.02),
            (0.05, 3518.01),
            (0.10, 4532.56),
            (0.20, 4614.21),
        ] {
            close(t.forces(4000.0, k, 0.0, 0.0).fx, fx, 1e-3);
        }
        // the lateral peak sits at 10.19 deg: |Fy| there exceeds its neighbours
        let fy = |a: f64| t.forces(4000.0, 0.0, d(a), 0.0).fy.abs();
        assert!(fy(10.19) > fy(9.5) && fy(10.19) > fy(11.0));
        close(fy(10.19), 4033.9, 1e-3);
    }

    #[test]
    fn cornering_stiffness_is_the_slope_at_zero_slip() {
        let t = sedan();
        let h = 1e-6;
        let slope =
            (t.forces(4000.0, 0.0, h, 0.0).fy - t.forces(4000.0, 0.0, -h, 0.0).fy) / (2.0 * h);
        // the slope at the horizontal shift equals Kya; at alpha = 0 it is within 1 %
        let (ky, _) = t.stiffness(4000.0, 0.0);
        close(slope, ky, 1e-2);
    }

    fn parse_err(text: &str) -> String {
        TireFile::parse("bad.tir", text).unwrap_err()
    }

    #[test]
    fn malformed_files_are_reported_with_line_and_key() {
        let missing = SEDAN.replace("PKY1                     = -21.92", "");
        let e = parse_err(&missing);
        assert!(
            e.contains("bad.tir") && e.contains("missing key PKY1"),
            "{e}"
        );

        let bad = SEDAN.replace("PDY1                     = 1.0489", "PDY1 = 1.0x89");
        let e = parse_err(&bad);
        let line = SEDAN.lines().position(|l| l.starts_with("PDY1")).unwrap() + 1;
        assert!(
            e.contains(&format!("line {line}"))
                && e.contains("key PDY1")
                && e.contains("expected a number, found '1.0x89'"),
            "{e}"
        );

        let unknown = SEDAN.replace("[VERTICAL]", "[VERTICALS]");
        let e = parse_err(&unknown);
        assert!(
            e.contains("unknown section [VERTICALS]") && e.contains("line "),
            "{e}"
        );

        let e = parse_err("FNOMIN = 4000\n");
        assert!(e.contains("before the first [SECTION]"), "{e}");
        let e = parse_err("[MODEL]\nFNOMIN 4000\n");
        assert!(e.contains("expected 'KEY = value'"), "{e}");
        let e = parse_err(&SEDAN.replace("'PAC2002'", "'MF_61'"));
        assert!(e.contains("not supported"), "{e}");
        let e = parse_err(&SEDAN.replace("='meter'", "='millimeter'"));
        assert!(e.contains("LENGTH"), "{e}");
        let e = parse_err(&SEDAN.replace("FZMAX                    = 10125", "FZMAX = 100"));
        assert!(e.contains("FZMIN = 225 must be < FZMAX = 100"), "{e}");
    }

    #[test]
    fn friction_scale_scales_the_peaks_not_the_stiffness() {
        let t = sedan();
        let half = t.with_friction_scale(0.5);
        let (m1, _) = t.friction(4000.0, 0.0);
        let (m2, _) = half.friction(4000.0, 0.0);
        close(m2, 0.5 * m1, 1e-12);
        assert_eq!(t.stiffness(4000.0, 0.0), half.stiffness(4000.0, 0.0));
    }

    #[test]
    fn ranges_clamp() {
        let p = Pac2002::new(&TireFile::parse("s", SEDAN).unwrap());
        assert_eq!(p.fz_range.clamp(20000.0), (10125.0, true));
        assert_eq!(p.fz_range.clamp(4000.0), (4000.0, false));
        assert_eq!(p.vxlow, 1.0);
        assert!(p.left_side);
    }
}
