//! `Driver`: the driver torque on the steering wheel (paper §V-B, V-C; DOMAIN.md §4.2, §5.2).
//!
//! Mode `angleTracking` (the parking manoeuvre): an arm impedance holding the wheel,
//! `Td = K·(θref − θc) + B·(θ̇ref − θ̇c)`, with θref a sine (default ±1.5 turns, 12 s,
//! DOMAIN.md §7.2) or a table of (time, angle) read from a CSV file. The inputs are the
//! true wheel angle and speed (the driver holds the real wheel), with direct feedthrough.
//!
//! The sampled loop matters: with the driver sampled every T the damping term is stable
//! only for `B·T/Jc < 2`; the default B = 4 N·m·s/rad is stable at the paper's 10 ms with
//! Jc = 0.04 kg·m² (DOMAIN.md's 8 N·m·s/rad assumed 1 ms).
//!
//! The path-following mode of §V-C comes later as another `driverMode` item; its inputs
//! will be added beside these.

use std::f64::consts::PI;

use super::units::*;
use super::{Config, EnumItem, EnumType, Log, Model, ModelType, StepError, Var};

pub static DRIVER_MODE: EnumType = EnumType {
    name: "DriverMode",
    items: &[EnumItem {
        name: "angleTracking",
        value: 1,
        description: "Track a steering-wheel angle reference with an arm impedance (parking manoeuvre)",
    }],
};

pub static REFERENCE_PROFILE: EnumType = EnumType {
    name: "ReferenceProfile",
    items: &[
        EnumItem {
            name: "sine",
            value: 1,
            description: "θref = referenceAmplitude·sin(2π t / referencePeriod)",
        },
        EnumItem {
            name: "table",
            value: 2,
            description: "θref interpolated linearly in the CSV file referenceTable (time [s], angle [rad])",
        },
    ],
};

const FEEDTHROUGH: &[&str] = &["steeringWheelAngle", "steeringWheelSpeed"];
const NONE: &[&str] = &[];

crate::declare_variables! {
    Time = Var::time(),
    SteeringWheelAngle = Var::input("steeringWheelAngle", 0.0, "True steering-wheel angle θc (the wheel the driver holds)").unit(&RAD).display("deg"),
    SteeringWheelSpeed = Var::input("steeringWheelSpeed", 0.0, "True steering-wheel speed θ̇c").unit(&RAD_PER_S).display("deg/s"),
    DriverTorque = Var::output("driverTorque", "Driver torque Td on the steering wheel").unit(&N_M).depends_on(FEEDTHROUGH),
    SteeringWheelAngleReference = Var::output("steeringWheelAngleReference", "The angle the driver aims at, θref").unit(&RAD).display("deg").depends_on(NONE),
    SteeringWheelSpeedReference = Var::output("steeringWheelSpeedReference", "Its rate θ̇ref").unit(&RAD_PER_S).display("deg/s").depends_on(NONE),
    DriverModeParameter = Var::enum_parameter("driverMode", &DRIVER_MODE, 1, "What the driver does"),
    ReferenceProfileParameter = Var::enum_parameter("referenceProfile", &REFERENCE_PROFILE, 1, "Where the angle reference comes from"),
    ReferenceAmplitude = Var::parameter("referenceAmplitude", 3.0 * PI, "Amplitude of the sine reference (default 1.5 turns)").unit(&RAD).display("deg").range(0.0, 50.0),
    ReferencePeriod = Var::parameter("referencePeriod", 12.0, "Period of the sine reference").unit(&S).range(1e-3, 1e4),
    ReferenceTable = Var::string_parameter("referenceTable", "", "CSV file of the table reference: rows 'time, angle' in s and rad, times increasing; relative to the FMU's resources folder, or absolute"),
    ArmStiffness = Var::parameter("armStiffness", 300.0, "Arm stiffness K of the angle-tracking impedance").unit(&N_M_PER_RAD).range(0.0, 1e5),
    ArmDamping = Var::parameter("armDamping", 4.0, "Arm damping B of the angle-tracking impedance (B·T/Jc < 2 for a driver sampled every T)").unit(&N_M_S_PER_RAD).range(0.0, 1e3),
}

pub static MODEL_TYPE: ModelType = ModelType {
    name: "Driver",
    description: "Driver model (Nehaoua et al. 2013, sections V-B, V-C): steering-wheel angle tracking by an arm impedance (parking manoeuvre)",
    variables: VARIABLES,
    default_experiment: (0.0, 12.0, 1e-2),
    documentation: "<p>Td = K(θref − θc) + B(θ̇ref − θ̇c), θref a sine or a CSV table. \
        With the driver sampled every T, the damping term is stable for B·T/Jc &lt; 2.</p>",
    create,
    resources: &[],
};

/// A piecewise-linear reference read from CSV.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub t: Vec<f64>,
    pub angle: Vec<f64>,
}

impl Table {
    pub fn parse(name: &str, text: &str) -> Result<Table, String> {
        let (mut t, mut angle) = (Vec::new(), Vec::new());
        for (i, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split([',', ';']).map(str::trim).collect();
            let nums: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
            let nums = match nums {
                Ok(n) => n,
                // a header line before any data
                Err(_) if t.is_empty() && fields.iter().all(|f| f.parse::<f64>().is_err()) => {
                    continue;
                }
                Err(_) => {
                    return Err(format!(
                        "reference table {name}, line {}: expected two numbers 'time, angle', found '{line}'",
                        i + 1
                    ));
                }
            };
            if nums.len() != 2 || !nums.iter().all(|x| x.is_finite()) {
                return Err(format!(
                    "reference table {name}, line {}: expected two finite numbers 'time, angle', found '{line}'",
                    i + 1
                ));
            }
            if let Some(&last) = t.last()
                && nums[0] <= last
            {
                return Err(format!(
                    "reference table {name}, line {}: time {} s is not after the previous {last} s",
                    i + 1,
                    nums[0]
                ));
            }
            t.push(nums[0]);
            angle.push(nums[1]);
        }
        if t.len() < 2 {
            return Err(format!(
                "reference table {name}: needs at least two rows, found {}",
                t.len()
            ));
        }
        Ok(Table { t, angle })
    }

    /// Angle and rate at `time` (held at the ends). Binary search: no allocation.
    pub fn at(&self, time: f64) -> (f64, f64) {
        let n = self.t.len();
        if time < self.t[0] {
            return (self.angle[0], 0.0);
        }
        if time >= self.t[n - 1] {
            return (self.angle[n - 1], 0.0);
        }
        let i = self.t.partition_point(|&x| x <= time) - 1;
        let slope = (self.angle[i + 1] - self.angle[i]) / (self.t[i + 1] - self.t[i]);
        (self.angle[i] + slope * (time - self.t[i]), slope)
    }
}

enum Reference {
    Sine { amplitude: f64, omega: f64 },
    Table(Table),
}

pub struct Driver {
    reference: Reference,
    k: f64,
    b: f64,
    time: f64,
}

fn create(cfg: &Config<'_>) -> Result<super::AnyModel, String> {
    Ok(Driver::new(cfg)?.into())
}

impl Driver {
    pub fn new(cfg: &Config<'_>) -> Result<Driver, String> {
        let v = cfg.values;
        let mode = v[Vr::DriverModeParameter as usize] as i64;
        if mode != 1 {
            return Err(format!(
                "driverMode = {mode} is not allowed; allowed: {}",
                DRIVER_MODE.allowed()
            ));
        }
        let reference = match v[Vr::ReferenceProfileParameter as usize] as i64 {
            1 => Reference::Sine {
                amplitude: v[Vr::ReferenceAmplitude as usize],
                omega: 2.0 * PI / v[Vr::ReferencePeriod as usize],
            },
            2 => {
                let name = &cfg.strings[Vr::ReferenceTable as usize];
                if name.is_empty() {
                    return Err(
                        "referenceProfile = table (2) needs referenceTable, a CSV file".into(),
                    );
                }
                let path = cfg.resource_path("referenceTable", name)?;
                let text = std::fs::read_to_string(&path)
                    .map_err(|e| format!("reference table {}: cannot read: {e}", path.display()))?;
                Reference::Table(Table::parse(&path.display().to_string(), &text)?)
            }
            p => {
                return Err(format!(
                    "referenceProfile = {p} is not allowed; allowed: {}",
                    REFERENCE_PROFILE.allowed()
                ));
            }
        };
        Ok(Driver {
            reference,
            k: v[Vr::ArmStiffness as usize],
            b: v[Vr::ArmDamping as usize],
            time: v[0],
        })
    }

    pub fn reference(&self, t: f64) -> (f64, f64) {
        match &self.reference {
            Reference::Sine { amplitude, omega } => {
                let (s, c) = (omega * t).sin_cos();
                (amplitude * s, amplitude * omega * c)
            }
            Reference::Table(table) => table.at(t),
        }
    }
}

impl Model for Driver {
    fn step(&mut self, v: &mut [f64], t: f64, h: f64, _log: &mut dyn Log) -> Result<(), StepError> {
        self.time = t + h;
        self.update_outputs(v);
        Ok(())
    }

    fn update_outputs(&self, v: &mut [f64]) {
        let (r, rd) = self.reference(self.time);
        let theta = v[Vr::SteeringWheelAngle as usize];
        let speed = v[Vr::SteeringWheelSpeed as usize];
        v[Vr::DriverTorque as usize] = self.k * (r - theta) + self.b * (rd - speed);
        v[Vr::SteeringWheelAngleReference as usize] = r;
        v[Vr::SteeringWheelSpeedReference as usize] = rd;
    }

    fn save_state(&self, out: &mut Vec<f64>) {
        out.push(self.time);
    }

    fn restore_state(&mut self, s: &[f64]) -> Result<(), String> {
        self.time = s[0];
        Ok(())
    }

    fn state_len(&self) -> usize {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_interpolates_and_holds() {
        let t = Table::parse("t.csv", "time,angle\n0, 0\n1, 2 # ramp\n3; 2\n").unwrap();
        assert_eq!(t.at(0.5), (1.0, 2.0));
        assert_eq!(t.at(0.0), (0.0, 2.0));
        assert_eq!(t.at(2.0), (2.0, 0.0));
        assert_eq!(t.at(-1.0), (0.0, 0.0));
        assert_eq!(t.at(9.0), (2.0, 0.0));
    }

    #[test]
    fn bad_tables_are_reported() {
        let e = Table::parse("t.csv", "0,0\n1,x\n").unwrap_err();
        assert!(e.contains("t.csv, line 2") && e.contains("'1,x'"), "{e}");
        let e = Table::parse("t.csv", "0,0\n0,1\n").unwrap_err();
        assert!(e.contains("not after"), "{e}");
        let e = Table::parse("t.csv", "0,0\n").unwrap_err();
        assert!(e.contains("at least two rows"), "{e}");
        let e = Table::parse("t.csv", "0,0,3\n1,1\n").unwrap_err();
        assert!(e.contains("two finite numbers"), "{e}");
    }

    #[test]
    fn sine_reference_and_impedance() {
        let v = MODEL_TYPE.start_values();
        let strings = MODEL_TYPE.start_strings();
        let cfg = Config {
            values: &v,
            strings: &strings,
            resources: None,
        };
        let d = Driver::new(&cfg).unwrap();
        let (r, rd) = d.reference(3.0);
        assert!((r - 3.0 * PI).abs() < 1e-12 && rd.abs() < 1e-9);
        let mut w = v.clone();
        w[Vr::SteeringWheelAngle as usize] = 0.1;
        w[Vr::SteeringWheelSpeed as usize] = -0.2;
        d.update_outputs(&mut w);
        let (r0, rd0) = d.reference(0.0);
        let want = 300.0 * (r0 - 0.1) + 4.0 * (rd0 + 0.2);
        assert!((w[Vr::DriverTorque as usize] - want).abs() < 1e-12);
    }
}
