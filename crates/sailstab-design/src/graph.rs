//! A design's formulas as one expression graph with shared subexpressions,
//! and its exact symbolic derivatives ([`Graph`]).
//!
//! Every node is hash-consed: building `cos(theta)` twice gives the same
//! node, so the formulas of a design (where cos θ and sin θ recur in every
//! position and force) and the derivatives taken from them share their
//! common parts. The builder simplifies as it goes, with rules that are
//! exact in floating point for finite operands: constants fold (with the
//! same f64 operations an evaluation runs), x + 0 = x, x·1 = x, x·0 = 0,
//! x − x = 0, −(−x) = x, x⁰ = 1, x¹ = x, and the operands of + and · are put
//! in a canonical order (both are commutative in IEEE arithmetic).
//!
//! [`Graph::diff`] is forward-mode differentiation done once on the graph
//! instead of at every evaluation: the chain rule on each node, memoised,
//! its results again hash-consed. Evaluated at a point, a derivative node
//! is the derivative of the formula's value there, up to rounding (the
//! operations are those of the dual numbers' rules, in another order).
//! [`super::program`] schedules a graph's nodes as a straight-line
//! program.

use super::expr::{Formula, Op};
pub use super::functions::{bin, un, Bin, Un};
use super::table::Table;
use sailstab_model::sail::{c, Scalar};
use std::collections::HashMap;
use std::sync::Arc;

/// A node's index in its graph.
pub type Id = u32;

/// A read of a design's response table ([`Table::at`]): which table,
/// which component (0: f_x, 1: f_y), and the derivative orders along the
/// angle and the wavelength.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Read {
    pub table: u16,
    pub comp: u8,
    pub da: u8,
    pub dw: u8,
}

/// One node of a graph; children have smaller ids than their parents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Node {
    Const(f64),
    /// Input slot i (the caller's numbering).
    Input(u32),
    Un(Un, Id),
    Bin(Bin, Id, Id),
    /// x^n for a constant integer n.
    PowI(Id, i32),
    /// x^a for a constant a.
    PowF(Id, f64),
    /// A table read at (angle, wavelength) (the wavelength a constant 0
    /// on a one-axis table).
    Table(Read, Id, Id),
}

impl Node {
    /// The node's operands (none, one or two).
    pub fn children(&self) -> [Option<Id>; 2] {
        match *self {
            Node::Const(_) | Node::Input(_) => [None, None],
            Node::Un(_, a) | Node::PowI(a, _) | Node::PowF(a, _) => [Some(a), None],
            Node::Bin(_, a, b) | Node::Table(_, a, b) => [Some(a), Some(b)],
        }
    }
}

/// A node as a hash key (constants by their bits).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Key {
    Const(u64),
    Input(u32),
    Un(Un, Id),
    Bin(Bin, Id, Id),
    PowI(Id, i32),
    PowF(Id, u64),
    Table(Read, Id, Id),
}

impl From<Node> for Key {
    fn from(n: Node) -> Key {
        match n {
            Node::Const(v) => Key::Const(v.to_bits()),
            Node::Input(i) => Key::Input(i),
            Node::Un(f, a) => Key::Un(f, a),
            Node::Bin(f, a, b) => Key::Bin(f, a, b),
            Node::PowI(a, n) => Key::PowI(a, n),
            Node::PowF(a, e) => Key::PowF(a, e.to_bits()),
            Node::Table(r, a, w) => Key::Table(r, a, w),
        }
    }
}

/// An expression graph: nodes, their index, the derivatives taken, and
/// the tables its [`Node::Table`] reads.
///
/// A graph holds at most [`MAX_NODES`] nodes: past that, building a new
/// node gives node 0 instead and marks the graph [`Graph::is_full`], whose
/// nodes then no longer mean what was built (the caller refuses it).
#[derive(Debug, Clone, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Key, Id>,
    derivatives: HashMap<(Id, u32), Id>,
    tables: Vec<Arc<Table>>,
    full: bool,
}

/// The most nodes a graph holds (some 50 MB of nodes and index).
pub const MAX_NODES: usize = 1 << 20;

impl Graph {
    pub fn new() -> Graph {
        Graph::default()
    }

    /// A graph whose table reads read `tables` (by index).
    pub fn with_tables(tables: Vec<Arc<Table>>) -> Graph {
        Graph {
            tables,
            ..Graph::default()
        }
    }

    /// The tables its reads read.
    pub fn tables(&self) -> &[Arc<Table>] {
        &self.tables
    }

    /// The read `r` of its table at (angle, wavelength); a derivative past
    /// the cubic's third (or along the wavelength of a one-axis table) is
    /// 0; constant operands fold.
    pub fn table(&mut self, r: Read, angle: Id, wavelength: Id) -> Id {
        let t = &self.tables[r.table as usize];
        if r.da > 3 || r.dw > 3 || (r.dw > 0 && !t.has_wavelength()) {
            return self.constant(0.0);
        }
        if let (Some(a), Some(w)) = (self.value(angle), self.value(wavelength)) {
            let v = t.at::<f64>(r.comp as usize, r.da, r.dw, a, w);
            return self.constant(v);
        }
        self.intern(Node::Table(r, angle, wavelength))
    }

    /// Whether a node was refused for want of room ([`MAX_NODES`]): the
    /// graph is then not the one built.
    pub fn is_full(&self) -> bool {
        self.full
    }

    /// The nodes, children before parents.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    fn intern(&mut self, n: Node) -> Id {
        let key = Key::from(n);
        if let Some(&id) = self.index.get(&key) {
            return id;
        }
        if self.nodes.len() >= MAX_NODES {
            self.full = true;
            return 0;
        }
        let id = self.nodes.len() as Id;
        self.nodes.push(n);
        self.index.insert(key, id);
        id
    }

    fn value(&self, id: Id) -> Option<f64> {
        match self.nodes[id as usize] {
            Node::Const(v) => Some(v),
            _ => None,
        }
    }

    fn is(&self, id: Id, v: f64) -> bool {
        self.value(id) == Some(v)
    }

    pub fn constant(&mut self, v: f64) -> Id {
        self.intern(Node::Const(v))
    }

    pub fn input(&mut self, i: u32) -> Id {
        self.intern(Node::Input(i))
    }

    pub fn un(&mut self, f: Un, a: Id) -> Id {
        if let Some(x) = self.value(a) {
            return self.constant(un(f, x));
        }
        match (f, self.nodes[a as usize]) {
            (Un::Neg, Node::Un(Un::Neg, x)) => x,
            (Un::Sign, Node::Un(Un::Sign, _)) => a,
            _ => self.intern(Node::Un(f, a)),
        }
    }

    pub fn neg(&mut self, a: Id) -> Id {
        self.un(Un::Neg, a)
    }

    pub fn bin(&mut self, f: Bin, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.value(a), self.value(b)) {
            return self.constant(bin(f, x, y));
        }
        let zero = |g: &Self, i| g.is(i, 0.0);
        let one = |g: &Self, i| g.is(i, 1.0);
        match f {
            Bin::Add if zero(self, a) => return b,
            Bin::Add | Bin::Sub if zero(self, b) => return a,
            Bin::Sub if zero(self, a) => return self.neg(b),
            Bin::Sub if a == b => return self.constant(0.0),
            Bin::Mul if zero(self, a) || zero(self, b) => return self.constant(0.0),
            Bin::Mul if one(self, a) => return b,
            Bin::Mul | Bin::Div if one(self, b) => return a,
            Bin::Mul if self.is(a, -1.0) => return self.neg(b),
            Bin::Mul if self.is(b, -1.0) => return self.neg(a),
            Bin::Div if zero(self, a) => return self.constant(0.0),
            Bin::Pow => {
                if let Some(e) = self.value(b) {
                    return self.pow_const(a, e);
                }
            }
            _ => {}
        }
        let (a, b) = match f {
            Bin::Add | Bin::Mul if b < a => (b, a),
            _ => (a, b),
        };
        self.intern(Node::Bin(f, a, b))
    }

    pub fn add(&mut self, a: Id, b: Id) -> Id {
        self.bin(Bin::Add, a, b)
    }

    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        self.bin(Bin::Sub, a, b)
    }

    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        self.bin(Bin::Mul, a, b)
    }

    pub fn div(&mut self, a: Id, b: Id) -> Id {
        self.bin(Bin::Div, a, b)
    }

    /// a^e for a constant e, as the formulas compile it (an integer power
    /// where e is an integer of at most 64 in size).
    fn pow_const(&mut self, a: Id, e: f64) -> Id {
        if e == e.trunc() && e.abs() <= 64.0 {
            self.powi(a, e as i32)
        } else {
            self.powf(a, e)
        }
    }

    pub fn powi(&mut self, a: Id, n: i32) -> Id {
        if let Some(x) = self.value(a) {
            return self.constant(x.powi(n));
        }
        match n {
            0 => self.constant(1.0),
            1 => a,
            _ => self.intern(Node::PowI(a, n)),
        }
    }

    pub fn powf(&mut self, a: Id, e: f64) -> Id {
        if let Some(x) = self.value(a) {
            return self.constant(x.powf(e));
        }
        self.intern(Node::PowF(a, e))
    }

    /// The sum of `terms`, pairwise (a balanced tree: its depth grows with
    /// the logarithm of the count, so that a program runs more of its
    /// additions side by side); 0 for none.
    pub fn sum(&mut self, terms: impl IntoIterator<Item = Id>) -> Id {
        let mut level: Vec<Id> = terms.into_iter().collect();
        if level.is_empty() {
            return self.constant(0.0);
        }
        while level.len() > 1 {
            level = level
                .chunks(2)
                .map(|p| match *p {
                    [a, b] => self.add(a, b),
                    [a] => a,
                    _ => unreachable!("chunks of two"),
                })
                .collect();
        }
        level[0]
    }

    /// The formula `f` with its slot i read from the node `slot(i)`.
    pub fn formula(&mut self, f: &Formula, slot: impl Fn(&mut Graph, usize) -> Id) -> Id {
        let mut stack: Vec<Id> = Vec::with_capacity(16);
        for op in f.code() {
            let top = match *op {
                Op::Const(v) => self.constant(v),
                Op::Var(i) => slot(self, i),
                Op::Neg | Op::PowI(_) | Op::PowF(_) | Op::Call(_) => {
                    let a = stack.pop().expect("a compiled formula is well formed");
                    match *op {
                        Op::Neg => self.neg(a),
                        Op::PowI(n) => self.powi(a, n),
                        Op::PowF(e) => self.powf(a, e),
                        Op::Call(f) => self.un(f, a),
                        _ => unreachable!(),
                    }
                }
                Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow | Op::Atan2 => {
                    let b = stack.pop().expect("a compiled formula is well formed");
                    let a = stack.pop().expect("a compiled formula is well formed");
                    let f = match *op {
                        Op::Add => Bin::Add,
                        Op::Sub => Bin::Sub,
                        Op::Mul => Bin::Mul,
                        Op::Div => Bin::Div,
                        Op::Pow => Bin::Pow,
                        _ => Bin::Atan2,
                    };
                    self.bin(f, a, b)
                }
            };
            stack.push(top);
        }
        stack.pop().expect("a compiled formula has a value")
    }

    /// ∂(node)/∂(input k), memoised. The chain rule is walked with an
    /// explicit stack (a node's derivative waits on its operands'), so a
    /// deep graph costs no recursion.
    pub fn diff(&mut self, id: Id, k: u32) -> Id {
        let mut stack = vec![id];
        while let Some(&top) = stack.last() {
            if self.derivatives.contains_key(&(top, k)) {
                stack.pop();
                continue;
            }
            match self.diff_step(top, k) {
                Ok(d) => {
                    self.derivatives.insert((top, k), d);
                    stack.pop();
                }
                Err(operand) => stack.push(operand),
            }
        }
        self.derivatives[&(id, k)]
    }

    /// ∂(node)/∂(input k) from its operands' derivatives, or the first
    /// operand whose derivative is not yet known (nothing built then).
    fn diff_step(&mut self, id: Id, k: u32) -> Result<Id, Id> {
        let d = |g: &Graph, c: Id| g.derivatives.get(&(c, k)).copied().ok_or(c);
        Ok(match self.nodes[id as usize] {
            Node::Const(_) => self.constant(0.0),
            Node::Input(i) => self.constant(if i == k { 1.0 } else { 0.0 }),
            Node::Un(f, a) => {
                let da = d(self, a)?;
                if self.is(da, 0.0) || f == Un::Sign {
                    self.constant(0.0)
                } else {
                    self.diff_un(f, id, a, da)
                }
            }
            Node::Bin(f, a, b) => {
                let (da, db) = (d(self, a)?, d(self, b)?);
                self.diff_bin(f, id, a, b, da, db)
            }
            Node::PowI(a, n) => {
                let da = d(self, a)?;
                let p = self.powi(a, n - 1);
                let n = self.constant(f64::from(n));
                let t = self.mul(n, p);
                self.mul(t, da)
            }
            Node::PowF(a, e) => {
                let da = d(self, a)?;
                let p = self.powf(a, e - 1.0);
                let e = self.constant(e);
                let t = self.mul(e, p);
                self.mul(t, da)
            }
            Node::Table(r, a, w) => {
                // ∂_ϑ T · dϑ + ∂_λ T · dλ.
                let (da, dw) = (d(self, a)?, d(self, w)?);
                let ta = self.table(Read { da: r.da + 1, ..r }, a, w);
                let tw = self.table(Read { dw: r.dw + 1, ..r }, a, w);
                let (x, y) = (self.mul(ta, da), self.mul(tw, dw));
                self.add(x, y)
            }
        })
    }

    /// d f(a) from da, with `id` the node f(a).
    fn diff_un(&mut self, f: Un, id: Id, a: Id, da: Id) -> Id {
        let one = self.constant(1.0);
        match f {
            Un::Neg => self.neg(da),
            Un::Sin => {
                let c = self.un(Un::Cos, a);
                self.mul(c, da)
            }
            Un::Cos => {
                let s = self.un(Un::Sin, a);
                let t = self.mul(s, da);
                self.neg(t)
            }
            Un::Tan => {
                let t2 = self.mul(id, id);
                let s = self.add(one, t2);
                self.mul(s, da)
            }
            Un::Asin | Un::Acos => {
                let a2 = self.mul(a, a);
                let r = self.sub(one, a2);
                let r = self.un(Un::Sqrt, r);
                let d = self.div(da, r);
                if f == Un::Acos {
                    self.neg(d)
                } else {
                    d
                }
            }
            Un::Atan => {
                let a2 = self.mul(a, a);
                let r = self.add(one, a2);
                self.div(da, r)
            }
            Un::Sqrt => {
                let two = self.constant(2.0);
                let r = self.mul(two, id);
                self.div(da, r)
            }
            Un::Exp => self.mul(id, da),
            Un::Ln => self.div(da, a),
            Un::Abs => {
                let s = self.un(Un::Sign, a);
                self.mul(s, da)
            }
            Un::Sign => self.constant(0.0),
        }
    }

    /// d f(a, b) from da and db, with `id` the node f(a, b).
    fn diff_bin(&mut self, f: Bin, id: Id, a: Id, b: Id, da: Id, db: Id) -> Id {
        match f {
            Bin::Add => self.add(da, db),
            Bin::Sub => self.sub(da, db),
            Bin::Mul => {
                let (x, y) = (self.mul(da, b), self.mul(a, db));
                self.add(x, y)
            }
            Bin::Div => {
                // (da − (a/b)·db)/b
                let t = self.mul(id, db);
                let n = self.sub(da, t);
                self.div(n, b)
            }
            Bin::Pow => {
                // a^b (db ln a + b da/a)
                let l = self.un(Un::Ln, a);
                let x = self.mul(db, l);
                let r = self.div(da, a);
                let y = self.mul(b, r);
                let s = self.add(x, y);
                self.mul(id, s)
            }
            Bin::Atan2 => {
                // atan2(a, b): (b da − a db)/(a² + b²)
                let (x, y) = (self.mul(b, da), self.mul(a, db));
                let n = self.sub(x, y);
                let (a2, b2) = (self.mul(a, a), self.mul(b, b));
                let r = self.add(a2, b2);
                self.div(n, r)
            }
        }
    }

    /// The node `id` with every input i for which `map(i)` is some node
    /// replaced by it, rebuilt through the simplifying builder.
    pub fn substitute(&mut self, id: Id, map: &impl Fn(&mut Graph, u32) -> Option<Id>) -> Id {
        let mut memo: HashMap<Id, Id> = HashMap::new();
        self.substitute_memo(id, map, &mut memo)
    }

    /// [`Graph::substitute`] over several nodes, sharing the rebuilt parts.
    pub fn substitute_all(
        &mut self,
        ids: &[Id],
        map: &impl Fn(&mut Graph, u32) -> Option<Id>,
    ) -> Vec<Id> {
        let mut memo: HashMap<Id, Id> = HashMap::new();
        ids.iter()
            .map(|&id| self.substitute_memo(id, map, &mut memo))
            .collect()
    }

    fn substitute_memo(
        &mut self,
        id: Id,
        map: &impl Fn(&mut Graph, u32) -> Option<Id>,
        memo: &mut HashMap<Id, Id>,
    ) -> Id {
        self.walk(id, memo, |g, id, memo| {
            let n = g.nodes[id as usize];
            Ok(match n {
                Node::Const(_) => id,
                Node::Input(i) => map(g, i).unwrap_or(id),
                _ => {
                    let [a, b] = operands(n, memo)?;
                    g.rebuilt(id, a, b)
                }
            })
        })
    }

    /// A memoised rebuild of node `id` walked with an explicit stack:
    /// `step(graph, node, memo)` gives a node's result, or names an operand
    /// whose result it needs first (and then builds nothing, so that the
    /// nodes are built in the order a recursion would build them).
    fn walk(
        &mut self,
        id: Id,
        memo: &mut HashMap<Id, Id>,
        mut step: impl FnMut(&mut Graph, Id, &HashMap<Id, Id>) -> Result<Id, Id>,
    ) -> Id {
        let mut stack = vec![id];
        while let Some(&top) = stack.last() {
            if memo.contains_key(&top) {
                stack.pop();
                continue;
            }
            match step(self, top, memo) {
                Ok(s) => {
                    memo.insert(top, s);
                    stack.pop();
                }
                Err(operand) => stack.push(operand),
            }
        }
        memo[&id]
    }

    /// Node `id` on the operands `a`, `b` (its children, rebuilt), through
    /// the simplifying builder; a constant or an input is itself.
    fn rebuilt(&mut self, id: Id, a: Option<Id>, b: Option<Id>) -> Id {
        let (a, b) = (a.unwrap_or(0), b.unwrap_or(0));
        match self.nodes[id as usize] {
            Node::Const(_) | Node::Input(_) => id,
            Node::Un(f, _) => self.un(f, a),
            Node::Bin(f, _, _) => self.bin(f, a, b),
            Node::PowI(_, k) => self.powi(a, k),
            Node::PowF(_, e) => self.powf(a, e),
            Node::Table(r, _, _) => self.table(r, a, b),
        }
    }

    /// `ids` rebuilt with every sine and cosine of a sum or difference of
    /// a state-dependent u and a state-free w (inputs below `state` are
    /// the state) split by the addition theorems,
    ///
    /// $$ \sin(u \pm w) = \sin u \cos w \pm \cos u \sin w, \qquad
    ///    \cos(u \pm w) = \cos u \cos w \mp \sin u \sin w, $$
    ///
    /// so that sin w and cos w join the parameters' part and sin u, cos u
    /// are shared: `mm.toml`'s sin and cos of θ, θ − φ and θ + φ become
    /// one sin_cos. The split's rounding is a few units in the last place
    /// of 1, the order of the rounding of u ± w itself, which sin(u ± w)
    /// carries.
    pub fn split_angles(&mut self, ids: &[Id], state: u32) -> Vec<Id> {
        let mut memo: HashMap<Id, Id> = HashMap::new();
        let mut reads: HashMap<Id, bool> = HashMap::new();
        ids.iter()
            .map(|&id| self.split_memo(id, state, &mut memo, &mut reads))
            .collect()
    }

    /// Whether node `id` reads an input below `state` (memoised, walked
    /// with an explicit stack).
    fn reads_state(&self, id: Id, state: u32, memo: &mut HashMap<Id, bool>) -> bool {
        let mut stack = vec![id];
        while let Some(&top) = stack.last() {
            if memo.contains_key(&top) {
                stack.pop();
                continue;
            }
            let n = self.nodes[top as usize];
            let r = match n {
                Node::Input(i) => Some(i < state),
                _ => {
                    let mut r = Some(false);
                    for c in n.children().into_iter().flatten() {
                        match memo.get(&c) {
                            Some(true) => {
                                r = Some(true);
                                break;
                            }
                            Some(false) => {}
                            None => {
                                r = None;
                                stack.push(c);
                                break;
                            }
                        }
                    }
                    r
                }
            };
            if let Some(r) = r {
                memo.insert(top, r);
                stack.pop();
            }
        }
        memo[&id]
    }

    fn split_memo(
        &mut self,
        id: Id,
        state: u32,
        memo: &mut HashMap<Id, Id>,
        reads: &mut HashMap<Id, bool>,
    ) -> Id {
        self.walk(id, memo, |g, id, memo| g.split_step(id, state, memo, reads))
    }

    /// One node of [`Graph::split_angles`] from its operands' results, or
    /// the first node whose result it needs.
    fn split_step(
        &mut self,
        id: Id,
        state: u32,
        memo: &HashMap<Id, Id>,
        reads: &mut HashMap<Id, bool>,
    ) -> Result<Id, Id> {
        macro_rules! go {
            ($a:expr) => {{
                let a = $a;
                *memo.get(&a).ok_or(a)?
            }};
        }
        Ok(match self.nodes[id as usize] {
            Node::Const(_) | Node::Input(_) => id,
            Node::Un(f @ (Un::Sin | Un::Cos), a) => {
                let a = go!(a);
                match self.angle_parts(a, state, reads) {
                    // a = u ± w (sigma: +), or a = w − u (flip).
                    Some((u, w, sigma, flip)) => {
                        let su = self.un(Un::Sin, u);
                        let su = go!(su);
                        let cu = self.un(Un::Cos, u);
                        let cu = go!(cu);
                        let (sw, cw) = (self.un(Un::Sin, w), self.un(Un::Cos, w));
                        match (f, flip) {
                            // sin(u ± w), cos(u ± w)
                            (Un::Sin, false) => {
                                let (x, y) = (self.mul(su, cw), self.mul(cu, sw));
                                if sigma {
                                    self.add(x, y)
                                } else {
                                    self.sub(x, y)
                                }
                            }
                            (_, false) => {
                                let (x, y) = (self.mul(cu, cw), self.mul(su, sw));
                                if sigma {
                                    self.sub(x, y)
                                } else {
                                    self.add(x, y)
                                }
                            }
                            // sin(w − u) = sin w cos u − cos w sin u
                            (Un::Sin, true) => {
                                let (x, y) = (self.mul(sw, cu), self.mul(cw, su));
                                self.sub(x, y)
                            }
                            // cos(w − u) = cos w cos u + sin w sin u
                            (_, true) => {
                                let (x, y) = (self.mul(cw, cu), self.mul(sw, su));
                                self.add(x, y)
                            }
                        }
                    }
                    None => self.un(f, a),
                }
            }
            n => {
                let [a, b] = operands(n, memo)?;
                self.rebuilt(id, a, b)
            }
        })
    }

    /// An angle a as u + w (sign true), u − w (false), or w − u (flip),
    /// u reading the state and w not; None otherwise.
    fn angle_parts(
        &self,
        a: Id,
        state: u32,
        reads: &mut HashMap<Id, bool>,
    ) -> Option<(Id, Id, bool, bool)> {
        let Node::Bin(f @ (Bin::Add | Bin::Sub), x, y) = self.nodes[a as usize] else {
            return None;
        };
        match (
            f,
            self.reads_state(x, state, reads),
            self.reads_state(y, state, reads),
        ) {
            (Bin::Add, true, false) => Some((x, y, true, false)),
            (Bin::Add, false, true) => Some((y, x, true, false)),
            (Bin::Sub, true, false) => Some((x, y, false, false)),
            (Bin::Sub, false, true) => Some((y, x, false, true)),
            _ => None,
        }
    }

    /// The value of node `id` with input i = `inputs[i]` (the reference
    /// evaluation, a node at a time, for tests).
    pub fn eval<D: Scalar>(&self, id: Id, inputs: &[D]) -> D {
        let mut values: Vec<D> = Vec::with_capacity(id as usize + 1);
        for n in &self.nodes[..=id as usize] {
            let v = match *n {
                Node::Const(v) => c(v),
                Node::Input(i) => inputs[i as usize],
                Node::Un(f, a) => un(f, values[a as usize]),
                Node::Bin(f, a, b) => bin(f, values[a as usize], values[b as usize]),
                Node::PowI(a, n) => values[a as usize].powi(n),
                Node::PowF(a, e) => values[a as usize].powf(e),
                Node::Table(r, a, w) => self.tables[r.table as usize].at(
                    r.comp as usize,
                    r.da,
                    r.dw,
                    values[a as usize],
                    values[w as usize],
                ),
            };
            values.push(v);
        }
        values[id as usize]
    }
}

/// A node's operands' results in `memo`, or the first operand without one.
fn operands(n: Node, memo: &HashMap<Id, Id>) -> Result<[Option<Id>; 2], Id> {
    let mut out = [None, None];
    for (o, c) in out.iter_mut().zip(n.children()) {
        if let Some(c) = c {
            *o = Some(*memo.get(&c).ok_or(c)?);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;
    use sailstab_testkit::{assert_close, Stream};

    const FORMULAS: [&str; 8] = [
        "x^3 + sin(x)*exp(y) - x^y",
        "cos(x - y)*(1 + 0.5*x)/(2 - sin(y))",
        "atan2(x, 1 + y^2) + atan(x*y) + tan(0.3*x)",
        "sqrt(1 + x^2)*ln(2 + y) + abs(x - y)",
        "asin(0.4*x) - acos(0.3*y) + x^0.5",
        "(x*y - x*y) + 0*sin(x) + 1*x^1 - -y",
        "pow(1 + x, 2 + y) + x^-2",
        "x/(1 + y)/(2 + x)",
    ];

    /// The graph of a formula has the formula's value, and its symbolic
    /// derivative the dual numbers' derivative, at random points.
    #[test]
    fn values_and_derivatives_are_the_formulas() {
        let mut s = Stream::new(7);
        for text in FORMULAS {
            let f = Formula::parse(text, &["x", "y"]).unwrap();
            let mut g = Graph::new();
            let root = g.formula(&f, |g, i| g.input(i as u32));
            let (dx, dy) = (g.diff(root, 0), g.diff(root, 1));
            let dxy = g.diff(dx, 1);
            for _ in 0..20 {
                let (x, y) = (0.1 + 0.8 * s.unit(), 0.1 + 0.8 * s.unit());
                assert_close!(g.eval(root, &[x, y]), f.eval(&[x, y]), 4e-16, 1.0);
                for (k, d) in [(0, dx), (1, dy)] {
                    let seed = |j: usize, v: f64| Dual64::new(v, f64::from(u8::from(j == k)));
                    let dual = f.eval(&[seed(0, x), seed(1, y)]).eps;
                    assert_close!(g.eval(d, &[x, y]), dual, 1e-14, 1.0);
                }
                // The mixed second derivative against a central difference of dx.
                let h = 1e-5;
                let fd = (g.eval(dx, &[x, y + h]) - g.eval(dx, &[x, y - h])) / (2.0 * h);
                assert_close!(g.eval(dxy, &[x, y]), fd, 1e-6, 1.0);
            }
        }
    }

    /// Common subexpressions are one node, and the simplifications hold.
    #[test]
    fn common_parts_are_shared_and_trivial_ones_vanish() {
        let names = ["x", "y"];
        let mut g = Graph::new();
        let slot = |g: &mut Graph, i: usize| g.input(i as u32);
        let a = g.formula(&Formula::parse("cos(x)*y", &names).unwrap(), slot);
        let n = g.nodes().len();
        let b = g.formula(&Formula::parse("y*cos(x)", &names).unwrap(), slot);
        assert_eq!((a, g.nodes().len()), (b, n));
        let z = g.formula(
            &Formula::parse("(x*y - x*y) + 0*sin(x)", &names).unwrap(),
            slot,
        );
        assert_eq!(g.nodes()[z as usize], Node::Const(0.0));
        let x = g.formula(
            &Formula::parse("--(1*x^1 - 0)*1 + 0*y", &names).unwrap(),
            slot,
        );
        assert_eq!(g.nodes()[x as usize], Node::Input(0));
        // y does not depend on x.
        let y = g.input(1);
        let d = g.diff(y, 0);
        assert_eq!(g.nodes()[d as usize], Node::Const(0.0));
    }

    /// Substituting an input rebuilds through the simplifications.
    #[test]
    fn substitution_simplifies() {
        let mut g = Graph::new();
        let f = Formula::parse("x*sin(y) + y^2*cos(x)", &["x", "y"]).unwrap();
        let root = g.formula(&f, |g, i| g.input(i as u32));
        let zero = |g: &mut Graph, i: u32| (i == 1).then(|| g.constant(0.0));
        let s = g.substitute(root, &zero);
        assert_eq!(g.nodes()[s as usize], Node::Const(0.0));
        let two = |g: &mut Graph, i: u32| (i == 1).then(|| g.constant(2.0));
        let s = g.substitute(root, &two);
        let want = f.eval(&[0.3, 2.0]);
        assert_close!(g.eval(s, &[0.3, 99.0]), want, 1e-15);
    }

    /// The addition theorems leave one sine and cosine of the state part
    /// and of the parameter part, with the values to a few units of 1's
    /// last place.
    #[test]
    fn split_angles_share_one_sin_cos() {
        let mut g = Graph::new();
        let names = ["x", "v", "p", "q"];
        let texts = [
            "sin(x - p)",
            "cos(x - p)",
            "sin(x + p)",
            "cos(p + x)",
            "sin(p - x)",
            "cos(p - x)",
            "sin(x + v)*cos(x)",
            "sin(p + q)",
        ];
        let roots: Vec<Id> = texts
            .iter()
            .map(|t| {
                let f = Formula::parse(t, &names).unwrap();
                g.formula(&f, |g, i| g.input(i as u32))
            })
            .collect();
        let split = g.split_angles(&roots, 2);
        // The trigonometric nodes the split roots read.
        let mut seen = vec![false; g.nodes().len()];
        let mut stack = split.clone();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id as usize], true) {
                continue;
            }
            stack.extend(g.nodes()[id as usize].children().into_iter().flatten());
        }
        let trig: Vec<Node> = (0..g.nodes().len())
            .filter(|&i| seen[i])
            .map(|i| g.nodes()[i])
            .filter(|n| matches!(n, Node::Un(Un::Sin | Un::Cos, _)))
            .collect();
        let (x, v, p, q) = (g.input(0), g.input(1), g.input(2), g.input(3));
        let sum_xv = g.add(x, v);
        let pq = g.add(p, q);
        let want = [
            Node::Un(Un::Sin, x),
            Node::Un(Un::Cos, x),
            Node::Un(Un::Sin, p),
            Node::Un(Un::Cos, p),
            // Two state parts, or none: left whole.
            Node::Un(Un::Sin, sum_xv),
            Node::Un(Un::Sin, pq),
        ];
        assert_eq!(trig.len(), want.len(), "{trig:?}");
        for w in want {
            assert!(trig.contains(&w), "{w:?} not in {trig:?}");
        }
        let mut s = Stream::new(5);
        for _ in 0..200 {
            let v: [f64; 4] = std::array::from_fn(|_| 4.0 * s.signed());
            for (&a, &b) in roots.iter().zip(&split) {
                assert_close!(g.eval(b, &v), g.eval(a, &v), 2e-15, 1.0);
            }
        }
    }

    /// A graph takes at most MAX_NODES nodes: the next distinct node is
    /// refused (node 0 given, the graph marked full), while a node it
    /// already holds is still found.
    #[test]
    fn a_graph_past_its_limit_is_marked_full() {
        let mut g = Graph::new();
        let x = g.input(0);
        for i in 1..MAX_NODES {
            g.constant(i as f64);
        }
        assert_eq!(g.nodes().len(), MAX_NODES);
        assert!(!g.is_full());
        assert_eq!(g.constant(7.0), g.constant(7.0));
        assert_eq!(g.input(0), x);
        assert!(!g.is_full());
        assert_eq!(g.constant(-1.5), 0);
        assert!(g.is_full());
        assert_eq!(g.nodes().len(), MAX_NODES);
    }
}
