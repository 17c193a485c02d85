//! The files a user gives: the tyre file (.tir, PAC2002), the AssistController's boost
//! table, the Driver's track and reference CSVs, the rig's DBC (through can-dbc) and a rig
//! description (systems/*.toml, through the reader the packaging and the compiled master
//! share, then the packaging's SSP and OSP writers). The input's first byte picks the
//! reader, the rest is the file. A reader answers with its value or an error; what it
//! takes is then used as the models use it, and a description's SSP and OSP files must be
//! well-formed XML.

use eps_package::system::{Importers, System};
use eps_testbed::models::assist_controller::boost::BoostCurve;
use eps_testbed::models::driver::Table;
use eps_testbed::models::driver::track::Track;
use eps_testbed::models::tire::{Pac2002, TireFile};
use eps_testbed::rig::codec::{Command, RigCodec};
use quick_xml::Reader;
use quick_xml::events::Event;

/// The readers, by the input's first byte (modulo their number).
pub const READERS: &[&str] = &["tire", "boost", "track", "table", "dbc", "system"];

fn well_formed(what: &str, xml: &str) {
    let mut r = Reader::from_str(xml);
    loop {
        match r.read_event() {
            Ok(Event::Eof) => return,
            Ok(_) => {}
            Err(e) => panic!("{what} is not well-formed XML: {e}\n{xml}"),
        }
    }
}

fn tire(text: &str) {
    if let Ok(file) = TireFile::parse("fuzz.tir", text) {
        let tyre = Pac2002::new(&file);
        for (fz, kappa, alpha) in [
            (4000.0, 0.0, 0.02),
            (1000.0, 0.1, -0.1),
            (8000.0, -0.5, 0.3),
        ] {
            let _ = tyre.tire.forces(fz, kappa, alpha, 0.0);
        }
    }
}

fn boost(text: &str) {
    if let Ok(curve) = BoostCurve::parse("fuzz.csv", text) {
        for (t, v) in [(0.0, 0.0), (1.5, 3.0), (-4.0, 40.0), (1e9, -1.0)] {
            let a = curve.at(t, v);
            assert!(a.is_finite(), "boost at ({t}, {v}) = {a}");
        }
        let _ = curve.max_slope();
    }
}

fn track(text: &str) {
    if let Ok(track) = Track::parse("fuzz.csv", text) {
        let l = track.length();
        for s in [0.0, 0.5 * l, l, 2.0 * l, -1.0] {
            let _ = (track.curvature_at(s), track.speed_at(s), track.point_at(s));
        }
        let _ = track.project(10.0, -3.0, 0);
    }
}

fn table(text: &str) {
    let _ = Table::parse("fuzz.csv", text);
}

fn dbc(text: &str) {
    if let Ok(codec) = RigCodec::from_dbc("fuzz.dbc", text) {
        let counter = (3 % codec.counter_modulus()) as u8;
        let c = Command {
            load_current: 1.5,
            assist_current: -2.0,
            enable: true,
            counter,
        };
        let (frame, _) = codec.encode_command(&c);
        let _ = codec.decode_command(&frame);
        let _ = codec.decode_answer(&frame);
    }
}

fn system(text: &str) {
    if let Ok(s) = System::parse(text) {
        for importers in [Importers::Standard, Importers::Osp] {
            well_formed("the SSD", &s.ssd(importers));
        }
        for set in &s.parameter_sets {
            well_formed("an SSV", &s.ssv(set));
            well_formed("an OSP file", &s.osp(set, "../../fmi2"));
            for i in 0..s.components.len() {
                well_formed("a component's SSV", &s.component_ssv(i, set));
            }
        }
    }
}

pub fn files(data: &[u8]) {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    // the readers take text; bytes that are not UTF-8 are refused before them
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    match READERS[usize::from(which) % READERS.len()] {
        "tire" => tire(text),
        "boost" => boost(text),
        "track" => track(text),
        "table" => table(text),
        "dbc" => dbc(text),
        _ => system(text),
    }
}
