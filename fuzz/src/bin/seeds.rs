//! Writes the seed corpora (fuzz/corpus/<target>/): the rig's answers as rig-emulator
//! sends them (the shipped codec, a run of periods with realistic values and counters), a
//! saved state of every model in both FMI versions (after five steps; the Driver in each
//! of its modes), the shipped files
//! (the tyre file, the boost tables, the head of the track, the DBC, the rig
//! descriptions), and call sequences from fixed pseudo-random bytes.
//!
//!     cargo run -p eps_fuzz --bin seeds

use std::fs;
use std::path::{Path, PathBuf};

use eps_testbed::fmi::Version;
use eps_testbed::models::MODEL_TYPES;
use eps_testbed::rig::cannelloni::{self, MAX_DATAGRAM};
use eps_testbed::rig::codec::{Analog, Encoders, RIG_DBC, RigCodec};

fn write(dir: &Path, name: &str, bytes: &[u8]) {
    fs::create_dir_all(dir).expect("a corpus folder");
    fs::write(dir.join(name), bytes).expect("writable");
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let repo = root.join("..");
    let corpus = root.join("corpus");

    // the rig: 20 periods of both answers, then one period with the analog frame missing
    let codec = RigCodec::from_dbc("eps_rig.dbc", RIG_DBC).expect("the shipped DBC");
    let mut seed = vec![0u8];
    for k in 0..21u64 {
        let counter = (k % codec.counter_modulus()) as u8;
        let t = k as f64 * 1e-3;
        let e = codec.encode_encoders(&Encoders {
            column: 0.3 * t,
            load_motor: -2.0 * t,
            counter,
            fault: false,
        });
        let a = codec.encode_analog(&Analog {
            torque: 2.5 * t,
            load_current: 1.2,
            assist_current: -0.4,
            counter,
        });
        let frames = if k < 20 { vec![e, a] } else { vec![e] };
        let mut out = vec![0u8; MAX_DATAGRAM];
        let n = cannelloni::encode(k as u8, &frames, &mut out);
        seed.extend_from_slice(&(n as u16).to_le_bytes());
        seed.extend_from_slice(&out[..n]);
    }
    write(&corpus.join("rig"), "emulator-periods", &seed);

    // a saved state of every model, FMI 2 and FMI 3, and of the Driver in its
    // path-following modes (eps_fuzz::PRESETS)
    for (i, m) in MODEL_TYPES.iter().enumerate() {
        let presets = 1 + eps_fuzz::PRESETS
            .iter()
            .filter(|(name, _)| *name == m.name)
            .count();
        for preset in 0..presets as u8 {
            for (v, version) in [(0u8, Version::Fmi2), (1, Version::Fmi3)] {
                let mut bytes = vec![0u8, i as u8, v];
                bytes.extend_from_slice(&eps_fuzz::stepped(m, version, preset, 5).save());
                let name = match preset {
                    0 => format!("{}-fmi{}", m.name, v + 2),
                    p => format!("{}-preset{p}-fmi{}", m.name, v + 2),
                };
                write(&corpus.join("state"), &name, &bytes);
            }
        }
    }

    // the shipped files, each behind its reader's index (eps_fuzz::files's READERS)
    let head = |path: &Path, lines: usize| -> Vec<u8> {
        let text = fs::read_to_string(path).expect("a shipped file");
        text.lines()
            .take(lines)
            .map(|l| format!("{l}\n"))
            .collect::<String>()
            .into_bytes()
    };
    let files: [(u8, &str, Vec<u8>); 7] = [
        (
            0,
            "tire-Sedan_Pac02Tire.tir",
            fs::read(repo.join("resources/tires/Sedan_Pac02Tire.tir")).expect("tyre"),
        ),
        (
            1,
            "boost-boost_curve.csv",
            fs::read(repo.join("resources/assist/boost_curve.csv")).expect("boost"),
        ),
        (
            1,
            "boost-linear_boost.csv",
            fs::read(repo.join("resources/assist/linear_boost.csv")).expect("boost"),
        ),
        (
            2,
            "track-synthetic_track-head.csv",
            head(&repo.join("resources/tracks/synthetic_track.csv"), 40),
        ),
        (
            3,
            "table-reference.csv",
            b"time, angle\n0, 0\n1, 0.5 # ramp\n3; 0.5\n4, -1\n".to_vec(),
        ),
        (4, "dbc-eps_rig.dbc", RIG_DBC.as_bytes().to_vec()),
        (
            5,
            "system-parking.toml",
            fs::read(repo.join("systems/parking.toml")).expect("parking"),
        ),
    ];
    for (which, name, bytes) in files {
        write(
            &corpus.join("files"),
            name,
            &[&[which][..], &bytes].concat(),
        );
    }
    let system =
        fs::read(repo.join("systems/assisted_cornering.toml")).expect("assisted cornering");
    write(
        &corpus.join("files"),
        "system-assisted_cornering.toml",
        &[&[5u8][..], &system].concat(),
    );

    // call sequences: fixed pseudo-random bytes (splitmix64)
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    for k in 0..8 {
        let bytes: Vec<u8> = (0..512)
            .map(|_| {
                x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
                let mut z = x;
                z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
                (z ^ (z >> 31)) as u8
            })
            .collect();
        write(&corpus.join("fmi"), &format!("random-{k}"), &bytes);
    }
    println!("wrote {}", corpus.display());
}
