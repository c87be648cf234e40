//! Nodes of an expression graph ([`super::graph`]) scheduled as a
//! straight-line register program ([`Program`]), in two parts:
//!
//! - the *prelude*, the nodes that read no state input (the parameters
//!   and every subexpression of them alone, such as (1 − ε)/2 or cos φ),
//!   run once per parameter point in f64 ([`Program::frame`]);
//! - the *body*, the nodes that read the state, run at every evaluation
//!   over any scalar ([`Program::run`]), reading the prelude's values it
//!   needs from that frame.
//!
//! The body is a sequence of *batches*: runs of one operation (say 14
//! multiplications) whose operands are all ready when the run starts, so
//! that the evaluation dispatches once per batch, not once per operation,
//! and the operations of a batch, independent of each other, overlap in
//! the processor. The schedule is a list schedule along the critical
//! path: of the operations whose operands are computed, all those of the
//! kind of the one with the longest chain after it form the next batch
//! (`mm.toml`'s q̈: 213 operations, 16 deep, in 25 batches). sin and cos
//! of one argument are computed together (`sin_cos`).
//! The body's registers are reused once a value is dead (the last read
//! of each value is known ahead), so a program of some hundred nodes runs
//! in a few dozen registers on the stack.

use super::graph::{bin, un, Bin, Graph, Id, Node, Read, Un};
use super::table::Table;
use sailstab_model::sail::{c, Scalar};
use std::collections::HashMap;
use std::sync::Arc;

/// A register index.
type Reg = u32;

#[cfg(target_arch = "x86_64")]
thread_local! {
    /// The register file machine code runs in, one per thread.
    static FILE: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// The body's loop over the registers `$r`, indexed through `$at`.
macro_rules! body {
    ($self:ident, $r:ident, $ops:expr, $at:expr, $at1:expr) => {{
        let ops = $ops;
        for b in &$self.batches {
            let at = $at;
            let (s, e) = (b.start as usize, b.end as usize);
            match b.kind {
                Kind::Mul => {
                    for &[d, x, y] in &ops[s..e] {
                        $r[at(d)] = $r[at(x)] * $r[at(y)];
                    }
                }
                Kind::Add => {
                    for &[d, x, y] in &ops[s..e] {
                        $r[at(d)] = $r[at(x)] + $r[at(y)];
                    }
                }
                Kind::Sub => {
                    for &[d, x, y] in &ops[s..e] {
                        $r[at(d)] = $r[at(x)] - $r[at(y)];
                    }
                }
                Kind::Neg => {
                    for &[d, x, _] in &ops[s..e] {
                        $r[at(d)] = -$r[at(x)];
                    }
                }
                Kind::Div => {
                    for &[d, x, y] in &ops[s..e] {
                        $r[at(d)] = $r[at(x)] / $r[at(y)];
                    }
                }
                Kind::Square => {
                    for &[d, x, _] in &ops[s..e] {
                        $r[at(d)] = $r[at(x)] * $r[at(x)];
                    }
                }
                Kind::Other => {
                    let at = $at1;
                    for single in &$self.singles[s..e] {
                        match *single {
                            Single::Un(f, d, a) => $r[at(d)] = un(f, $r[at(a)]),
                            Single::Bin(f, d, a, b) => $r[at(d)] = bin(f, $r[at(a)], $r[at(b)]),
                            Single::PowI(d, a, n) => $r[at(d)] = $r[at(a)].powi(n),
                            Single::PowF(d, a, n) => $r[at(d)] = $r[at(a)].powf(n),
                            Single::SinCos(ds, dc, a) => {
                                let (sin, cos) = $r[at(a)].sin_cos();
                                $r[at(ds)] = sin;
                                $r[at(dc)] = cos;
                            }
                            Single::Table(t, d, a, w) => {
                                $r[at(d)] = $self.tables[t.table as usize].at(
                                    t.comp as usize,
                                    t.da,
                                    t.dw,
                                    $r[at(a)],
                                    $r[at(w)],
                                )
                            }
                        }
                    }
                }
            }
        }
    }};
}

/// The kinds of batch: one operation each, the last any operation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Kind {
    Mul,
    Add,
    Sub,
    Neg,
    Div,
    Square,
    Other,
}

const KINDS: [Kind; 7] = [
    Kind::Mul,
    Kind::Add,
    Kind::Sub,
    Kind::Neg,
    Kind::Div,
    Kind::Square,
    Kind::Other,
];

/// An operation outside the batched kinds.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Single {
    Un(Un, Reg, Reg),
    Bin(Bin, Reg, Reg, Reg),
    PowI(Reg, Reg, i32),
    PowF(Reg, Reg, f64),
    /// (sin a, cos a) into two registers.
    SinCos(Reg, Reg, Reg),
    /// A table read into d at (a, w).
    Table(Read, Reg, Reg, Reg),
}

impl Single {
    /// The registers it reads and those it writes.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    fn registers(&self) -> (Vec<Reg>, Vec<Reg>) {
        match *self {
            Single::Un(_, d, a) | Single::PowI(d, a, _) | Single::PowF(d, a, _) => {
                (vec![a], vec![d])
            }
            Single::Bin(_, d, a, b) | Single::Table(_, d, a, b) => (vec![a, b], vec![d]),
            Single::SinCos(s, c, a) => (vec![a], vec![s, c]),
        }
    }
}

/// A run of operations of one kind: `ops[start..end]` (dst, a, b) for the
/// arithmetic kinds, `singles[start..end]` for `Other`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Batch {
    kind: Kind,
    start: u32,
    end: u32,
}

/// One prelude step, into register i for step i.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Step {
    Const(f64),
    /// Parameter j (input `state + j`).
    Param(u32),
    Un(Un, Reg),
    Bin(Bin, Reg, Reg),
    PowI(Reg, i32),
    PowF(Reg, f64),
    Table(Read, Reg, Reg),
}

/// A compiled straight-line program over the inputs: `state` state inputs
/// (0..state) and parameters (state..), with some outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Program {
    state: usize,
    prelude: Vec<Step>,
    /// The prelude registers the body reads, in frame order.
    frame_from: Vec<Reg>,
    batches: Vec<Batch>,
    ops: Vec<[Reg; 3]>,
    /// `ops` with one-byte registers, where the body has at most 256.
    ops8: Vec<[u8; 3]>,
    singles: Vec<Single>,
    /// Body registers: the state, the frame, then temporaries.
    registers: usize,
    outputs: Vec<Reg>,
    /// The tables its reads read.
    tables: Vec<Arc<Table>>,
    /// The body as machine code, where it can be had.
    native: Option<NativeCode>,
    /// Why there is none, where there is none.
    interpreted: Option<String>,
}

/// Which code runs a program's f64 body ([`Program::route`]); other
/// scalars (dual numbers, balls) always run the interpreter.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BodyRoute {
    /// x86-64 machine code ([`super::native`]).
    MachineCode,
    /// The interpreter, and why.
    Interpreter(String),
}

/// A program's machine code ([`super::native`]), shared by its clones;
/// two programs of equal operations are equal whatever their code.
#[derive(Debug, Clone)]
struct NativeCode(Arc<Native>);

impl PartialEq for NativeCode {
    fn eq(&self, _: &NativeCode) -> bool {
        true
    }
}

#[cfg(target_arch = "x86_64")]
use super::native::{Layout, Native, Op};

/// Where there is no machine code: never built.
#[cfg(not(target_arch = "x86_64"))]
#[derive(Debug)]
#[allow(dead_code)]
struct Native;

fn kind(n: &Node) -> Kind {
    match *n {
        Node::Bin(Bin::Mul, ..) => Kind::Mul,
        Node::Bin(Bin::Add, ..) => Kind::Add,
        Node::Bin(Bin::Sub, ..) => Kind::Sub,
        Node::Bin(Bin::Div, ..) => Kind::Div,
        Node::Un(Un::Neg, _) => Kind::Neg,
        Node::PowI(_, 2) => Kind::Square,
        _ => Kind::Other,
    }
}

impl Program {
    /// The program computing `outputs` of `graph`, whose inputs below
    /// `state` are the state and the rest parameters.
    pub fn new(graph: &Graph, state: usize, outputs: &[Id]) -> Program {
        let nodes = graph.nodes();
        // The nodes the outputs need, and which of them read the state.
        let mut needed = vec![false; nodes.len()];
        for &o in outputs {
            needed[o as usize] = true;
        }
        for id in (0..nodes.len()).rev() {
            if needed[id] {
                for ch in nodes[id].children().into_iter().flatten() {
                    needed[ch as usize] = true;
                }
            }
        }
        let mut live = vec![false; nodes.len()];
        for (id, n) in nodes.iter().enumerate() {
            live[id] = match *n {
                Node::Input(i) => (i as usize) < state,
                _ => n
                    .children()
                    .into_iter()
                    .flatten()
                    .any(|ch| live[ch as usize]),
            };
        }
        // The prelude, one register per node.
        let mut prelude = Vec::new();
        let mut pre_reg = vec![Reg::MAX; nodes.len()];
        for (id, n) in nodes.iter().enumerate() {
            if !needed[id] || live[id] {
                continue;
            }
            let r = |ch: Id| pre_reg[ch as usize];
            prelude.push(match *n {
                Node::Const(v) => Step::Const(v),
                Node::Input(i) => Step::Param(i - state as u32),
                Node::Un(f, a) => Step::Un(f, r(a)),
                Node::Bin(f, a, b) => Step::Bin(f, r(a), r(b)),
                Node::PowI(a, n) => Step::PowI(r(a), n),
                Node::PowF(a, e) => Step::PowF(r(a), e),
                Node::Table(t, a, w) => Step::Table(t, r(a), r(w)),
            });
            pre_reg[id] = (prelude.len() - 1) as Reg;
        }
        let in_body = |id: usize| needed[id] && live[id] && !matches!(nodes[id], Node::Input(_));
        let groups = schedule(nodes, &in_body);
        // Each value's last reader, in the scheduled order (outputs: never).
        let mut last = vec![0usize; nodes.len()];
        let mut at = 0usize;
        for (_, items) in &groups {
            for item in items {
                for &id in item {
                    for ch in nodes[id as usize].children().into_iter().flatten() {
                        last[ch as usize] = at;
                    }
                }
                at += 1;
            }
        }
        for &o in outputs {
            last[o as usize] = usize::MAX;
        }
        // Registers: the state, then the frame (prelude values the body or
        // the outputs read), then temporaries.
        let mut reg = vec![Reg::MAX; nodes.len()];
        for (id, n) in nodes.iter().enumerate() {
            if let Node::Input(i) = *n {
                if (i as usize) < state {
                    reg[id] = i;
                }
            }
        }
        let mut frame_from = Vec::new();
        let mut to_frame = |id: usize, reg: &mut Vec<Reg>| {
            if reg[id] == Reg::MAX && !live[id] {
                reg[id] = (state + frame_from.len()) as Reg;
                frame_from.push(pre_reg[id]);
            }
        };
        for (_, items) in &groups {
            for &id in items.iter().flatten() {
                for ch in nodes[id as usize].children().into_iter().flatten() {
                    to_frame(ch as usize, &mut reg);
                }
            }
        }
        for &o in outputs {
            to_frame(o as usize, &mut reg);
        }
        let pinned = state + frame_from.len();
        let mut free: Vec<Reg> = Vec::new();
        let mut registers = pinned;
        let (mut batches, mut ops, mut singles) = (Vec::new(), Vec::new(), Vec::new());
        let mut at = 0usize;
        for (k, items) in &groups {
            let start = if *k == Kind::Other {
                singles.len()
            } else {
                ops.len()
            };
            for item in items {
                let operands: Vec<Id> = nodes[item[0] as usize]
                    .children()
                    .into_iter()
                    .flatten()
                    .collect();
                let r: Vec<Reg> = operands.iter().map(|&ch| reg[ch as usize]).collect();
                // Operands read for the last time free their registers
                // first, so that a result may take one of them.
                let mut seen: Vec<Id> = Vec::new();
                for &ch in &operands {
                    let r = reg[ch as usize];
                    if last[ch as usize] == at && r as usize >= pinned && !seen.contains(&ch) {
                        free.push(r);
                        seen.push(ch);
                    }
                }
                let dst: Vec<Reg> = item
                    .iter()
                    .map(|&id| {
                        let d = free.pop().unwrap_or_else(|| {
                            registers += 1;
                            (registers - 1) as Reg
                        });
                        reg[id as usize] = d;
                        d
                    })
                    .collect();
                at += 1;
                if *k != Kind::Other {
                    ops.push([dst[0], r[0], r.get(1).copied().unwrap_or(r[0])]);
                    continue;
                }
                singles.push(match (nodes[item[0] as usize], item.len()) {
                    (Node::Un(_, _), 2) => Single::SinCos(dst[0], dst[1], r[0]),
                    (Node::Un(f, _), _) => Single::Un(f, dst[0], r[0]),
                    (Node::Bin(f, _, _), _) => Single::Bin(f, dst[0], r[0], r[1]),
                    (Node::PowI(_, e), _) => Single::PowI(dst[0], r[0], e),
                    (Node::PowF(_, e), _) => Single::PowF(dst[0], r[0], e),
                    (Node::Table(t, _, _), _) => Single::Table(t, dst[0], r[0], r[1]),
                    (Node::Const(_) | Node::Input(_), _) => unreachable!("not in the body"),
                });
            }
            let end = if *k == Kind::Other {
                singles.len()
            } else {
                ops.len()
            };
            batches.push(Batch {
                kind: *k,
                start: start as u32,
                end: end as u32,
            });
        }
        let ops8 = if registers <= 256 {
            ops.iter().map(|o| o.map(|r| r as u8)).collect()
        } else {
            Vec::new()
        };
        let mut p = Program {
            state,
            prelude,
            frame_from,
            batches,
            ops,
            ops8,
            singles,
            registers,
            outputs: outputs.iter().map(|&o| reg[o as usize]).collect(),
            tables: graph.tables().to_vec(),
            native: None,
            interpreted: None,
        };
        match p.machine_code() {
            Ok(code) => p.native = Some(code),
            Err(why) => p.interpreted = Some(why),
        }
        p
    }

    /// The body as machine code (x86-64), or why not: the interpreter
    /// where `SAILSTAB_MACHINE_CODE=0` asks for it (to measure it, or to
    /// rule the machine code out), and the route says so.
    #[cfg(target_arch = "x86_64")]
    fn machine_code(&self) -> Result<NativeCode, String> {
        static OFF: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        if *OFF.get_or_init(|| std::env::var_os("SAILSTAB_MACHINE_CODE").is_some_and(|v| v == "0"))
        {
            return Err("the interpreter, as SAILSTAB_MACHINE_CODE=0 asks".into());
        }
        Native::compile(&self.native_ops(), self, self.layout(), &self.outputs)
            .map(|n| NativeCode(Arc::new(n)))
            .map_err(|e| format!("the machine code was refused: {e}"))
    }

    /// The body as the machine code's operations: each batch of
    /// arithmetic one instruction per operation, each batch of other
    /// operations one call back with the registers it reads and writes.
    #[cfg(target_arch = "x86_64")]
    pub(super) fn native_ops(&self) -> Vec<Op> {
        let mut code = Vec::new();
        for b in &self.batches {
            let (s, e) = (b.start as usize, b.end as usize);
            let arith = |c: u8| {
                self.ops[s..e]
                    .iter()
                    .map(move |&[d, x, y]| Op::Arith(c, d, x, y))
            };
            match b.kind {
                Kind::Mul => code.extend(arith(0x59)),
                Kind::Add => code.extend(arith(0x58)),
                Kind::Sub => code.extend(arith(0x5C)),
                Kind::Div => code.extend(arith(0x5E)),
                Kind::Square => {
                    code.extend(self.ops[s..e].iter().map(|&[d, x, _]| Op::Square(d, x)))
                }
                Kind::Neg => code.extend(self.ops[s..e].iter().map(|&[d, x, _]| Op::Neg(d, x))),
                Kind::Other => {
                    let (mut reads, mut writes) = (Vec::new(), Vec::new());
                    for single in &self.singles[s..e] {
                        let (r, w) = single.registers();
                        reads.extend(r);
                        writes.extend(w);
                    }
                    code.push(Op::Singles {
                        start: s,
                        end: e,
                        reads,
                        writes,
                    })
                }
            }
        }
        code
    }

    /// Where the machine code finds the body's registers.
    #[cfg(target_arch = "x86_64")]
    pub(super) fn layout(&self) -> Layout {
        Layout {
            state: self.state as u32,
            frame: self.frame_from.len() as u32,
        }
    }

    /// The body's output registers.
    #[cfg(all(test, target_arch = "x86_64"))]
    pub(super) fn output_registers(&self) -> &[Reg] {
        &self.outputs
    }

    #[cfg(not(target_arch = "x86_64"))]
    fn machine_code(&self) -> Result<NativeCode, String> {
        Err(format!(
            "no machine code on {}: it is written for x86-64",
            std::env::consts::ARCH
        ))
    }

    /// Whether the body runs as machine code in f64.
    pub fn is_native(&self) -> bool {
        self.native.is_some()
    }

    /// Which code runs the body in f64, and why.
    pub fn route(&self) -> BodyRoute {
        match &self.interpreted {
            None => BodyRoute::MachineCode,
            Some(why) => BodyRoute::Interpreter(why.clone()),
        }
    }

    /// The number of other operations (the calls back's range).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub(crate) fn singles_len(&self) -> usize {
        self.singles.len()
    }

    /// The registers `singles[k]` reads and writes.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub(crate) fn single_registers(&self, k: usize) -> (Vec<Reg>, Vec<Reg>) {
        self.singles[k].registers()
    }

    /// The other operation `singles[k]` on the register file `r` (the
    /// interpreter's `Other` batches, one by one; the machine code's calls
    /// back).
    pub(crate) fn single<D: Scalar>(&self, r: &mut [D], k: usize) {
        let at = |i: Reg| i as usize;
        match self.singles[k] {
            Single::Un(f, d, a) => r[at(d)] = un(f, r[at(a)]),
            Single::Bin(f, d, a, b) => r[at(d)] = bin(f, r[at(a)], r[at(b)]),
            Single::PowI(d, a, n) => r[at(d)] = r[at(a)].powi(n),
            Single::PowF(d, a, n) => r[at(d)] = r[at(a)].powf(n),
            Single::SinCos(ds, dc, a) => {
                let (sin, cos) = r[at(a)].sin_cos();
                r[at(ds)] = sin;
                r[at(dc)] = cos;
            }
            Single::Table(t, d, a, w) => {
                r[at(d)] = self.tables[t.table as usize].at(
                    t.comp as usize,
                    t.da,
                    t.dw,
                    r[at(a)],
                    r[at(w)],
                )
            }
        }
    }

    /// The number of registers the body runs in.
    pub fn registers(&self) -> usize {
        self.registers
    }

    /// The number of outputs.
    pub fn outputs(&self) -> usize {
        self.outputs.len()
    }

    /// The number of body operations (run at every evaluation).
    pub fn len(&self) -> usize {
        self.ops.len() + self.singles.len()
    }

    /// Whether the body is empty (every output a parameter expression).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The number of batches the body runs in.
    pub fn batches(&self) -> usize {
        self.batches.len()
    }

    /// The prelude's values the body reads, at the parameters `params`.
    pub fn frame(&self, params: &[f64]) -> Vec<f64> {
        // The prelude's registers on the stack where they fit.
        let mut small = [0.0; 64];
        let mut big = Vec::new();
        let r: &mut [f64] = if self.prelude.len() <= small.len() {
            &mut small
        } else {
            big.resize(self.prelude.len(), 0.0);
            &mut big
        };
        for (i, s) in self.prelude.iter().enumerate() {
            let v = match *s {
                Step::Const(v) => v,
                Step::Param(j) => params[j as usize],
                Step::Un(f, a) => un(f, r[a as usize]),
                Step::Bin(f, a, b) => bin(f, r[a as usize], r[b as usize]),
                Step::PowI(a, n) => r[a as usize].powi(n),
                Step::PowF(a, e) => r[a as usize].powf(e),
                Step::Table(t, a, w) => self.tables[t.table as usize].at(
                    t.comp as usize,
                    t.da,
                    t.dw,
                    r[a as usize],
                    r[w as usize],
                ),
            };
            r[i] = v;
        }
        self.frame_from.iter().map(|&i| r[i as usize]).collect()
    }

    /// Runs the body at the state `state` with the prelude's `frame`, and
    /// writes the outputs into `out` (as many as [`Program::outputs`]): in
    /// f64 as machine code where there is some (bit for bit the
    /// interpreter's result), else by [`Program::interpret`].
    pub fn run<D: Scalar>(&self, frame: &[f64], state: &[D], out: &mut [D]) {
        #[cfg(target_arch = "x86_64")]
        if let (Some(native), true) = (
            &self.native,
            std::any::TypeId::of::<D>() == std::any::TypeId::of::<f64>(),
        ) {
            // The thread's register file, kept between runs (the body
            // writes every temporary before it reads it): no zeroing.
            let ran = FILE.with(|file| {
                let Ok(mut r) = file.try_borrow_mut() else {
                    return false;
                };
                if r.len() < self.registers {
                    r.resize(self.registers, 0.0);
                }
                self.run_native(&native.0, &mut r, frame, state, out);
                true
            });
            if ran {
                return;
            }
            match self.registers {
                0..=32 => self.run_native(&native.0, &mut [0.0; 32], frame, state, out),
                33..=64 => self.run_native(&native.0, &mut [0.0; 64], frame, state, out),
                65..=128 => self.run_native(&native.0, &mut [0.0; 128], frame, state, out),
                129..=256 => self.run_native(&native.0, &mut [0.0; 256], frame, state, out),
                n => self.run_native(&native.0, &mut vec![0.0; n], frame, state, out),
            }
            return;
        }
        self.interpret(frame, state, out)
    }

    /// [`Program::run`] as machine code on the register file `r` (at
    /// least [`Program::registers`] long), for D = f64 (checked by the
    /// caller).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn run_native<D: Scalar>(
        &self,
        native: &Native,
        r: &mut [f64],
        frame: &[f64],
        state: &[D],
        out: &mut [D],
    ) {
        assert_eq!(std::any::TypeId::of::<D>(), std::any::TypeId::of::<f64>());
        // SAFETY: D is f64 (asserted): the same type, reborrowed.
        let (state, out) = unsafe {
            (
                std::slice::from_raw_parts(state.as_ptr().cast::<f64>(), state.len()),
                std::slice::from_raw_parts_mut(out.as_mut_ptr().cast::<f64>(), out.len()),
            )
        };
        native.run(r, self, state, frame, out);
    }

    /// The number of state inputs.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub(crate) fn state_inputs(&self) -> usize {
        self.state
    }

    /// The number of frame values the body reads.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub(crate) fn frame_len(&self) -> usize {
        self.frame_from.len()
    }

    /// [`Program::run`] by the interpreter, over any scalar: the reference
    /// the machine code is held to.
    pub fn interpret<D: Scalar>(&self, frame: &[f64], state: &[D], out: &mut [D]) {
        match self.registers {
            0..=64 => self.run_in(&mut [D::zero(); 64], frame, state, out),
            65..=128 => self.run_in(&mut [D::zero(); 128], frame, state, out),
            129..=256 => self.run_in(&mut [D::zero(); 256], frame, state, out),
            _ => {
                let mut r = vec![D::zero(); self.registers];
                self.load(&mut r, frame, state);
                body!(self, r, &self.ops, |i: Reg| i as usize, |i: Reg| i as usize);
                for (o, &reg) in out.iter_mut().zip(&self.outputs) {
                    *o = r[reg as usize];
                }
            }
        }
    }

    /// [`Program::run`] in `M` registers, M a power of two no smaller than
    /// the program's count, with one-byte register numbers: an index
    /// masked by M − 1 is the index itself, and needs no bounds check.
    #[inline(always)]
    fn run_in<D: Scalar, const M: usize>(
        &self,
        r: &mut [D; M],
        frame: &[f64],
        state: &[D],
        out: &mut [D],
    ) {
        self.load(r, frame, state);
        body!(
            self,
            r,
            &self.ops8,
            |i: u8| usize::from(i) & (M - 1),
            |i: Reg| i as usize & (M - 1)
        );
        for (o, &reg) in out.iter_mut().zip(&self.outputs) {
            *o = r[reg as usize & (M - 1)];
        }
    }

    fn load<D: Scalar>(&self, r: &mut [D], frame: &[f64], state: &[D]) {
        r[..self.state].copy_from_slice(&state[..self.state]);
        for (slot, &v) in r[self.state..].iter_mut().zip(frame) {
            *slot = c(v);
        }
    }
}

/// The body's nodes in batches: (kind, items), an item one node or a
/// (sin, cos) pair of one argument. Of the ready nodes, those of the kind
/// of the tallest (the longest chain of readers after it) go next; ties
/// to the kind with more ready, then to the first in [`KINDS`].
fn schedule(nodes: &[Node], in_body: &impl Fn(usize) -> bool) -> Vec<(Kind, Vec<Vec<Id>>)> {
    let n = nodes.len();
    let mut waiting = vec![0u32; n];
    let mut readers: Vec<Vec<Id>> = vec![Vec::new(); n];
    for id in (0..n).filter(|&id| in_body(id)) {
        let mut seen: Option<Id> = None;
        for ch in nodes[id].children().into_iter().flatten() {
            if in_body(ch as usize) && seen != Some(ch) {
                waiting[id] += 1;
                readers[ch as usize].push(id as Id);
                seen = Some(ch);
            }
        }
    }
    // sin(a) and cos(a) in the body: one sin_cos.
    let (mut sin_of, mut cos_of): (HashMap<Id, Id>, HashMap<Id, Id>) = Default::default();
    for id in (0..n).filter(|&id| in_body(id)) {
        match nodes[id] {
            Node::Un(Un::Sin, a) => sin_of.insert(a, id as Id),
            Node::Un(Un::Cos, a) => cos_of.insert(a, id as Id),
            _ => None,
        };
    }
    let mut ready: HashMap<Kind, Vec<Id>> = HashMap::new();
    for id in (0..n).filter(|&id| in_body(id) && waiting[id] == 0) {
        ready.entry(kind(&nodes[id])).or_default().push(id as Id);
    }
    let mut done = vec![false; n];
    let mut groups = Vec::new();
    // Each node's height: the longest chain of body nodes from it to the
    // end (its readers come after it).
    let mut height = vec![0u32; n];
    for id in (0..n).rev().filter(|&id| in_body(id)) {
        height[id] = 1 + readers[id]
            .iter()
            .map(|&r| height[r as usize])
            .max()
            .unwrap_or(0);
    }
    while let Some(k) = KINDS
        .iter()
        .copied()
        .filter(|k| ready.get(k).is_some_and(|v| !v.is_empty()))
        .max_by_key(|k| {
            let v = &ready[k];
            let tallest = v.iter().map(|&id| height[id as usize]).max().unwrap_or(0);
            (tallest, v.len(), std::cmp::Reverse(*k))
        })
    {
        let mut batch = ready.remove(&k).unwrap_or_default();
        batch.sort_unstable();
        let mut items: Vec<Vec<Id>> = Vec::new();
        for &id in &batch {
            if done[id as usize] {
                continue;
            }
            // (sin, cos) whichever of the two comes first.
            let free =
                |of: &HashMap<Id, Id>, a: &Id| of.get(a).copied().filter(|&i| !done[i as usize]);
            let item = match nodes[id as usize] {
                Node::Un(Un::Sin, a) => match free(&cos_of, &a) {
                    Some(cos) => vec![id, cos],
                    None => vec![id],
                },
                Node::Un(Un::Cos, a) => match free(&sin_of, &a) {
                    Some(sin) => vec![sin, id],
                    None => vec![id],
                },
                _ => vec![id],
            };
            for &i in &item {
                done[i as usize] = true;
            }
            items.push(item);
        }
        for &id in items.iter().flatten() {
            for &r in &readers[id as usize] {
                waiting[r as usize] -= 1;
                if waiting[r as usize] == 0 {
                    ready.entry(kind(&nodes[r as usize])).or_default().push(r);
                }
            }
        }
        if !items.is_empty() {
            groups.push((k, items));
        }
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::Formula;
    use num_dual::Dual64;
    use sailstab_testkit::{assert_close, Stream};

    /// The program's outputs are the graph's nodes, bit for bit (the same
    /// operations in the same order), in f64 and in dual numbers, at
    /// random states and parameters; and it runs in fewer registers than
    /// it has nodes.
    #[test]
    fn the_program_computes_the_graph() {
        let names = ["x", "v", "a", "b"];
        let texts = [
            "x*cos(a) + v*sin(b)^2 + (1 - a)/2",
            "sqrt(1 + (x*a)^2) * exp(-b*v) - atan2(x, 1 + a)",
            "a*b + cos(b)",
            "x",
        ];
        let mut g = Graph::new();
        let mut roots: Vec<Id> = texts
            .iter()
            .map(|t| {
                let f = Formula::parse(t, &names).unwrap();
                g.formula(&f, |g, i| g.input(i as u32))
            })
            .collect();
        let d: Vec<Id> = roots.iter().map(|&r| g.diff(r, 0)).collect();
        roots.extend(d);
        let p = Program::new(&g, 2, &roots);
        assert!(p.registers < g.nodes().len(), "{} registers", p.registers);
        let mut s = Stream::new(3);
        for _ in 0..50 {
            let v: [f64; 4] = std::array::from_fn(|_| s.signed());
            let frame = p.frame(&v[2..]);
            let mut out = vec![0.0; p.outputs()];
            p.run(&frame, &v[..2], &mut out);
            for (o, &r) in out.iter().zip(&roots) {
                assert_eq!(o.to_bits(), g.eval(r, &v).to_bits());
            }
            let dual = [Dual64::new(v[0], 1.0), Dual64::new(v[1], 0.0)];
            let mut dout = vec![Dual64::from(0.0); p.outputs()];
            p.run(&frame, &dual, &mut dout);
            for (k, o) in dout[..texts.len()].iter().enumerate() {
                assert_close!(o.eps, out[texts.len() + k], 1e-14, 1.0);
            }
        }
    }

    /// One step of a generated program: which operation, on which two
    /// earlier values (indices into the values so far), with which
    /// constant (an exponent, a derivative order, a literal).
    #[derive(Debug, Clone)]
    struct Step {
        op: u8,
        a: u16,
        b: u16,
        k: f64,
    }

    /// The values a differential test needs: NaN, both zeros, both
    /// infinities, subnormals, the extremes and the ordinary.
    fn special() -> impl proptest::strategy::Strategy<Value = f64> {
        use proptest::prelude::*;
        prop_oneof![
            3 => prop::sample::select(vec![
                f64::NAN,
                -f64::NAN,
                0.0,
                -0.0,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::MIN_POSITIVE,
                -f64::MIN_POSITIVE,
                5e-324,
                -1e-310,
                f64::MAX,
                -f64::MAX,
                1e300,
                -1e-300,
                1.0,
                -1.0,
                0.5,
                2.0,
                std::f64::consts::FRAC_PI_2,
            ]),
            4 => -2.0f64..2.0,
            1 => proptest::num::f64::ANY,
        ]
    }

    /// Two response tables, one over the angle and one over the angle and
    /// the wavelength, whose reads cover both of `Table::at`'s routes.
    fn tables() -> Vec<Arc<Table>> {
        let one =
            "angle,fx,fy\n-0.6,0.2,0.8\n-0.3,0.1,0.95\n0,0,1\n0.25,-0.07,0.96\n0.6,-0.2,0.8\n";
        let mut two = String::from("angle,fx,fy,wavelength\n");
        for a in [-0.6, -0.2, 0.0, 0.3, 0.6] {
            for w in [0.9, 1.0, 1.15, 1.3] {
                let (fx, fy) = (-a * w * 0.3, 1.0 - a * a / w);
                two.push_str(&format!("{a},{fx},{fy},{w}\n"));
            }
        }
        vec![
            Arc::new(Table::parse(one, "one").unwrap()),
            Arc::new(Table::parse(&two, "two").unwrap()),
        ]
    }

    /// The graph of `steps` over three inputs (two state, one parameter)
    /// and its outputs: the last value and every third before it.
    fn generated(steps: &[Step]) -> (Graph, Vec<Id>) {
        use Un::*;
        const UNARY: [Un; 12] = [
            Neg, Sin, Cos, Tan, Asin, Acos, Atan, Sqrt, Exp, Ln, Abs, Sign,
        ];
        let mut g = Graph::with_tables(tables());
        let mut pool: Vec<Id> = (0..3).map(|i| g.input(i)).collect();
        for s in steps {
            let a = pool[s.a as usize % pool.len()];
            let b = pool[s.b as usize % pool.len()];
            let order = (s.k.abs() * 4.0) as u8 % 4;
            let id = match s.op {
                0 => g.mul(a, b),
                1 => g.add(a, b),
                2 => g.sub(a, b),
                3 => g.div(a, b),
                4 => g.neg(a),
                5 => g.powi(a, (s.k * 3.0) as i32),
                6 => g.powf(a, s.k),
                7..=18 => g.un(UNARY[(s.op - 7) as usize], a),
                19 => g.bin(Bin::Pow, a, b),
                20 => g.bin(Bin::Atan2, a, b),
                21 => {
                    // sin and cos of one argument: one call back, two
                    // registers written.
                    let sin = g.un(Sin, a);
                    pool.push(sin);
                    g.un(Cos, a)
                }
                22 => {
                    let zero = g.constant(0.0);
                    let read = Read {
                        table: 0,
                        comp: order % 2,
                        da: order,
                        dw: 0,
                    };
                    g.table(read, a, zero)
                }
                23 => {
                    let read = Read {
                        table: 1,
                        comp: order % 2,
                        da: order,
                        dw: (s.b % 3) as u8,
                    };
                    g.table(read, a, b)
                }
                _ => g.constant(s.k),
            };
            pool.push(id);
        }
        let outputs = pool.iter().rev().step_by(3).copied().collect();
        (g, outputs)
    }

    /// Machine code against the interpreter on generated programs of
    /// every operation (the batched arithmetic, every function, powers,
    /// sine–cosine pairs, both kinds of table read, constants), with
    /// inputs among NaN, ±0, ±∞, subnormals and the extremes, and enough
    /// live values to evict: the same bits, a NaN for a NaN. Cases:
    /// `SAILSTAB_DIFF_CASES` (5000 by default; the seed is proptest's,
    /// `PROPTEST_RNG_SEED` in CI).
    #[test]
    fn machine_code_is_the_interpreter_on_generated_programs() {
        use proptest::prelude::*;
        let cases = std::env::var("SAILSTAB_DIFF_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(5000);
        let step = (0u8..26, any::<u16>(), any::<u16>(), special())
            .prop_map(|(op, a, b, k)| Step { op, a, b, k });
        let config = ProptestConfig {
            cases,
            ..ProptestConfig::default()
        };
        proptest!(config, |(
            steps in prop::collection::vec(step, 1..160),
            inputs in prop::collection::vec(special(), 3),
        )| {
            let (g, outputs) = generated(&steps);
            let p = Program::new(&g, 2, &outputs);
            #[cfg(target_arch = "x86_64")]
            prop_assert!(p.is_native(), "{:?}", p.route());
            let frame = p.frame(&inputs[2..]);
            let mut a = vec![0.0; p.outputs()];
            let mut b = a.clone();
            p.run(&frame, &inputs[..2], &mut a);
            p.interpret(&frame, &inputs[..2], &mut b);
            for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                prop_assert!(
                    x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
                    "output {}: machine code {:e}, interpreter {:e}", i, x, y
                );
                // The graph's own evaluation is the reference both follow.
                let r = g.eval(outputs[i], &inputs);
                prop_assert!(
                    y.to_bits() == r.to_bits() || (y.is_nan() && r.is_nan()),
                    "output {}: interpreter {:e}, graph {:e}", i, y, r
                );
            }
        });
    }

    /// A program with more live values than 256 registers runs on the
    /// heap, with the same values.
    #[test]
    fn a_large_program_runs_in_more_registers() {
        let mut g = Graph::new();
        let (x, v) = (g.input(0), g.input(1));
        let outputs: Vec<Id> = (0..300)
            .map(|i| {
                let c = g.constant(1.0 + f64::from(i) / 300.0);
                let t = g.mul(x, c);
                let s = g.un(Un::Sin, t);
                g.add(s, v)
            })
            .collect();
        let p = Program::new(&g, 2, &outputs);
        assert!(p.registers() > 256, "{} registers", p.registers());
        let state: [f64; 2] = [0.3, -0.7];
        let mut out = vec![0.0f64; p.outputs()];
        p.run(&p.frame(&[]), &state, &mut out);
        for (o, &r) in out.iter().zip(&outputs) {
            assert_eq!(o.to_bits(), g.eval(r, &state).to_bits());
        }
    }
}
