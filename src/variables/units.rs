//! SI units with their base-unit exponents and display units, as declared in the
//! UnitDefinitions of every model description.

/// A display unit: `display = factor * value + offset`.
#[derive(Debug)]
pub struct DisplayUnit {
    pub name: &'static str,
    pub factor: f64,
    pub offset: f64,
}

/// A unit: `value_in_base_units = factor * value + offset`, base exponents in the order
/// kg, m, s, A, K, mol, cd, rad.
#[derive(Debug)]
pub struct Unit {
    pub name: &'static str,
    pub exponents: [i32; 8],
    pub factor: f64,
    pub display: &'static [DisplayUnit],
}

pub const BASE_UNIT_NAMES: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

const fn unit(name: &'static str, exponents: [i32; 8], display: &'static [DisplayUnit]) -> Unit {
    Unit {
        name,
        exponents,
        factor: 1.0,
        display,
    }
}

const fn du(name: &'static str, factor: f64) -> DisplayUnit {
    DisplayUnit {
        name,
        factor,
        offset: 0.0,
    }
}

const DEG: f64 = 180.0 / std::f64::consts::PI;

//                                   kg  m   s   A  K mol cd rad
pub static S: Unit = unit("s", [0, 0, 1, 0, 0, 0, 0, 0], &[du("ms", 1e3)]);
pub static RAD: Unit = unit("rad", [0, 0, 0, 0, 0, 0, 0, 1], &[du("deg", DEG)]);
pub static RAD_PER_S: Unit = unit(
    "rad/s",
    [0, 0, -1, 0, 0, 0, 0, 1],
    &[
        du("deg/s", DEG),
        du("rpm", 60.0 / (2.0 * std::f64::consts::PI)),
    ],
);
pub static M: Unit = unit("m", [0, 1, 0, 0, 0, 0, 0, 0], &[du("mm", 1e3)]);
pub static M_PER_S: Unit = unit(
    "m/s",
    [0, 1, -1, 0, 0, 0, 0, 0],
    &[du("mm/s", 1e3), du("km/h", 3.6)],
);
pub static N: Unit = unit("N", [1, 1, -2, 0, 0, 0, 0, 0], &[du("kN", 1e-3)]);
pub static N_M: Unit = unit("N.m", [1, 2, -2, 0, 0, 0, 0, 0], &[]);
pub static A: Unit = unit("A", [0, 0, 0, 1, 0, 0, 0, 0], &[]);
pub static KG: Unit = unit("kg", [1, 0, 0, 0, 0, 0, 0, 0], &[]);
pub static KG_M2: Unit = unit("kg.m2", [1, 2, 0, 0, 0, 0, 0, 0], &[]);
/// Rotational damping, N.m per rad/s.
pub static N_M_S_PER_RAD: Unit = unit("N.m.s/rad", [1, 2, -1, 0, 0, 0, 0, -1], &[]);
/// Translational damping, N per m/s.
pub static N_S_PER_M: Unit = unit("N.s/m", [1, 0, -1, 0, 0, 0, 0, 0], &[]);
/// Torsional stiffness.
pub static N_M_PER_RAD: Unit = unit("N.m/rad", [1, 2, -2, 0, 0, 0, 0, -1], &[]);
/// Motor torque constant.
pub static N_M_PER_A: Unit = unit("N.m/A", [1, 2, -2, -1, 0, 0, 0, 0], &[]);
/// Screw lead: metres of travel per revolution (1 m/rev = 1/(2 pi) m/rad).
pub static M_PER_REV: Unit = Unit {
    name: "m/rev",
    exponents: [0, 1, 0, 0, 0, 0, 0, -1],
    factor: 1.0 / (2.0 * std::f64::consts::PI),
    display: &[du("mm/rev", 1e3)],
};
pub static M_PER_S2: Unit = unit("m/s2", [0, 1, -2, 0, 0, 0, 0, 0], &[]);
pub static N_PER_A: Unit = unit("N/A", [1, 1, -2, -1, 0, 0, 0, 0], &[]);
pub static RAD_PER_M: Unit = unit(
    "rad/m",
    [0, -1, 0, 0, 0, 0, 0, 1],
    &[du("deg/mm", DEG * 1e-3)],
);
pub static PER_S: Unit = unit("1/s", [0, 0, -1, 0, 0, 0, 0, 0], &[]);
pub static RAD_PER_S4: Unit = unit("rad/s4", [0, 0, -4, 0, 0, 0, 0, 1], &[]);
pub static M_PER_S4: Unit = unit("m/s4", [0, 1, -4, 0, 0, 0, 0, 0], &[]);
pub static HZ: Unit = unit("Hz", [0, 0, -1, 0, 0, 0, 0, 0], &[]);
/// Linear spring rate.
pub static N_PER_M: Unit = unit("N/m", [1, 0, -2, 0, 0, 0, 0, 0], &[]);
/// Aerodynamic drag coefficient ½ρ·Cd·A: N per (m/s)².
pub static KG_PER_M: Unit = unit("kg/m", [1, -1, 0, 0, 0, 0, 0, 0], &[]);
/// Current slew rate.
pub static A_PER_S: Unit = unit("A/s", [0, 0, -1, 1, 0, 0, 0, 0], &[]);
pub static RAD_S2_PER_M: Unit = unit("rad.s2/m", [0, -1, 2, 0, 0, 0, 0, 1], &[]);
