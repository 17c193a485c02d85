//! The two schedules, as plans built before the run: which inputs are set and which
//! outputs read at each visit of a component, in which order. Both are built exactly as
//! the Python layer's fmpy masters build theirs (`python/eps/system.py`), so that the two
//! masters call the FMUs in the same order with the same values, and give the same numbers
//! bit for bit.
//!
//! * Gauss-Seidel: at each base step every output is brought up to date after the inputs
//!   it depends on directly (the FMUs' declared dependencies) are set from their sources,
//!   in that dependency order, one visit per run of outputs of a component; then every
//!   component that is due has its other inputs set and steps. A component's inputs are
//!   set and its outputs read only at its own communication points: a slow component's
//!   outputs are held between them.
//! * Jacobi (OSP libcosim's fixed-step algorithm): every component that is due steps from
//!   the inputs it has; then the outputs of each that has just completed a step are passed
//!   on. An output is seen one step of its source later.

use std::collections::HashMap;

use crate::rig::Rig;

/// An output of a component, by component and variable index.
pub type Signal = (usize, usize);

/// One visit: set these inputs (from these slots), then read these outputs into the
/// consecutive slots from `first`.
pub struct Visit {
    pub component: usize,
    pub set_vrs: Vec<u32>,
    pub set_from: Vec<usize>,
    pub get_vrs: Vec<u32>,
    pub first: usize,
}

/// The inputs of a component no output depends on: set just before it steps.
pub struct Late {
    pub set_vrs: Vec<u32>,
    pub set_from: Vec<usize>,
}

pub struct GaussSeidel {
    pub visits: Vec<Visit>,
    pub late: Vec<Late>,
    /// the value slot of every output read
    pub slot: HashMap<Signal, usize>,
    pub slots: usize,
}

/// The outputs read at each step, per component: the connected ones in the connections'
/// order, then `extra` (recorded, watched) in its order, each once.
fn needed(rig: &Rig, extra: &[Signal]) -> Vec<Vec<usize>> {
    let mut needed: Vec<Vec<usize>> = vec![Vec::new(); rig.components()];
    let d = &rig.description;
    for k in &d.connections {
        let i = rig.fmus[k.source].md.index(&k.output).expect("resolved");
        if !needed[k.source].contains(&i) {
            needed[k.source].push(i);
        }
    }
    for &(c, i) in extra {
        if !needed[c].contains(&i) {
            needed[c].push(i);
        }
    }
    needed
}

/// (target, input index) -> (source, output index), in the connections' order.
fn sources(rig: &Rig) -> Vec<((usize, usize), Signal)> {
    rig.description
        .connections
        .iter()
        .map(|k| {
            let input = rig.fmus[k.target].md.index(&k.input).expect("resolved");
            let output = rig.fmus[k.source].md.index(&k.output).expect("resolved");
            ((k.target, input), (k.source, output))
        })
        .collect()
}

pub fn gauss_seidel(rig: &Rig, extra: &[Signal]) -> Result<GaussSeidel, String> {
    let n = rig.components();
    let needed = needed(rig, extra);
    let source = sources(rig);
    let source_of = |c: usize, input: usize| {
        source
            .iter()
            .find(|((t, i), _)| *t == c && *i == input)
            .map(|(_, s)| *s)
    };
    // each needed output's direct dependencies on connected inputs
    let deps = |c: usize, x: usize| -> Vec<usize> {
        let md = &rig.fmus[c].md;
        if md.variables[x].causality != "output" {
            return Vec::new();
        }
        md.dependencies(x)
            .into_iter()
            .filter(|&i| source_of(c, i).is_some())
            .collect()
    };
    let mut done: Vec<Signal> = Vec::new();
    let mut pending = needed.clone();
    let mut set_early: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut plan: Vec<(usize, Vec<usize>, Vec<usize>)> = Vec::new();
    while pending.iter().any(|p| !p.is_empty()) {
        let readable = |done: &[Signal], c: usize, x: usize| {
            deps(c, x)
                .iter()
                .all(|&i| done.contains(&source_of(c, i).expect("connected")))
        };
        let full = (0..n)
            .find(|&c| !pending[c].is_empty() && pending[c].iter().all(|&x| readable(&done, c, x)));
        let some = (0..n).find(|&c| pending[c].iter().any(|&x| readable(&done, c, x)));
        let Some(c) = full.or(some) else {
            let mut stuck: Vec<String> = (0..n)
                .flat_map(|c| {
                    pending[c].iter().map(move |&x| {
                        format!("{}.{}", rig.name(c), rig.fmus[c].md.variables[x].name)
                    })
                })
                .collect();
            stuck.sort();
            return Err(format!(
                "{}: an algebraic loop: {} each depend on an input fed from the others",
                rig.description.name,
                stuck.join(", ")
            ));
        };
        let outs: Vec<usize> = pending[c]
            .iter()
            .copied()
            .filter(|&x| readable(&done, c, x))
            .collect();
        let new: Vec<usize> = source
            .iter()
            .filter(|((t, i), s)| *t == c && !set_early[c].contains(i) && done.contains(s))
            .map(|((_, i), _)| *i)
            .collect();
        set_early[c].extend(new.iter().copied());
        done.extend(outs.iter().map(|&x| (c, x)));
        pending[c].retain(|x| !outs.contains(x));
        plan.push((c, new, outs));
    }
    let mut slot: HashMap<Signal, usize> = HashMap::new();
    for (c, _, outs) in &plan {
        for &x in outs {
            let next = slot.len();
            slot.insert((*c, x), next);
        }
    }
    let vr = |c: usize, i: usize| rig.fmus[c].md.variables[i].vr;
    let from = |c: usize, inputs: &[usize]| -> Vec<usize> {
        inputs
            .iter()
            .map(|&i| slot[&source_of(c, i).expect("connected")])
            .collect()
    };
    let visits = plan
        .iter()
        .map(|(c, ins, outs)| Visit {
            component: *c,
            set_vrs: ins.iter().map(|&i| vr(*c, i)).collect(),
            set_from: from(*c, ins),
            get_vrs: outs.iter().map(|&x| vr(*c, x)).collect(),
            first: slot[&(*c, outs[0])],
        })
        .collect();
    let late = (0..n)
        .map(|c| {
            let inputs: Vec<usize> = source
                .iter()
                .filter(|((t, i), _)| *t == c && !set_early[c].contains(i))
                .map(|((_, i), _)| *i)
                .collect();
            Late {
                set_vrs: inputs.iter().map(|&i| vr(c, i)).collect(),
                set_from: from(c, &inputs),
            }
        })
        .collect();
    let slots = slot.len();
    Ok(GaussSeidel {
        visits,
        late,
        slot,
        slots,
    })
}

/// The Jacobi plan: each component's outputs read after its step (the connected and the
/// `extra` ones, sorted by name, as system.jacobi sorts them), and where each goes.
pub struct Jacobi {
    /// per component: (value references, variable indices) of the outputs read
    pub outputs: Vec<(Vec<u32>, Vec<usize>)>,
    /// per component: (target component, input value reference, index into its outputs)
    pub feeds: Vec<Vec<(usize, u32, usize)>>,
}

impl Jacobi {
    /// Where a signal sits among its component's outputs.
    pub fn position(&self, (c, x): Signal) -> usize {
        self.outputs[c]
            .1
            .iter()
            .position(|&i| i == x)
            .expect("read")
    }
}

pub fn jacobi(rig: &Rig, extra: &[Signal]) -> Jacobi {
    let n = rig.components();
    let mut outputs = Vec::with_capacity(n);
    for c in 0..n {
        let md = &rig.fmus[c].md;
        let mut names: Vec<&str> = rig
            .description
            .connections
            .iter()
            .filter(|k| k.source == c)
            .map(|k| k.output.as_str())
            .chain(
                extra
                    .iter()
                    .filter(|(e, _)| *e == c)
                    .map(|&(_, x)| md.variables[x].name.as_str()),
            )
            .collect();
        names.sort_unstable();
        names.dedup();
        let idx: Vec<usize> = names
            .iter()
            .map(|x| md.index(x).expect("resolved"))
            .collect();
        outputs.push((idx.iter().map(|&i| md.variables[i].vr).collect(), idx));
    }
    let mut feeds: Vec<Vec<(usize, u32, usize)>> = vec![Vec::new(); n];
    for ((target, input), (source, output)) in sources(rig) {
        let at = outputs[source]
            .1
            .iter()
            .position(|&i| i == output)
            .expect("read");
        let vr = rig.fmus[target].md.variables[input].vr;
        feeds[source].push((target, vr, at));
    }
    Jacobi { outputs, feeds }
}
