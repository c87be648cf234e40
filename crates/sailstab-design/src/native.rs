//! A [`Program`]'s body as x86-64 machine code, for its f64 evaluations:
//! the interpreter's batches written out as straight-line SSE2, so no
//! operation is dispatched or decoded at run time. The operations outside
//! the batched kinds (sin and cos, powers, table reads, the other
//! functions) are calls back into [`Program::single`], the interpreter's
//! own code for them.
//!
//! The body reads the state and the parameters' frame where the caller
//! keeps them (behind `r13` and `r14`) and writes its outputs where the
//! caller wants them (behind `r15`); its temporaries live in a register
//! file in memory behind `rbx` (with a copy of each state or frame value
//! the calls back read), and are kept in the processor's xmm registers
//! between operations. Fifteen of them
//! (xmm0–xmm14) cache register-file values; xmm15 holds the sign mask for
//! negations. Since the body is straight-line, every value's next reader
//! is known when the code is written (one backward pass): a value is
//! stored to memory only when it is still to be read after it leaves its
//! xmm register (evicted, the one read furthest ahead first; or before a
//! call back, which reads and writes the file in memory and clobbers
//! every xmm register; or an output at the end). A temporary read only by
//! the next few operations never touches memory.
//!
//! Each arithmetic operation is the instruction the interpreter's f64
//! arithmetic compiles to (`mulsd`, `addsd`, `subsd`, `divsd`; a negation
//! flips the sign bit), in the same order on the same operands, so the
//! two agree bit for bit; tests hold them so on every shipped design and
//! on generated programs of every operation.
//!
//! The code is written for the System V calling convention (`extern
//! "sysv64"`, which Rust also provides on Windows), so it is the same on
//! every x86-64 system with executable memory (memmap2); elsewhere the
//! interpreter runs. Before a byte is written, [`validate`] checks every
//! invariant the code's safety rests on, and refuses the program
//! ([`Refused`]) where one fails: then, too, the interpreter runs, and
//! [`super::program::Program::route`] says why. A panic in a call back is
//! caught at the boundary and resumed once the machine code has returned,
//! as the interpreter's own panic would be: it never aborts the process.
//! With `SAILSTAB_PERF_MAP` set (to anything but 0), each body is named in
//! `/tmp/perf-PID.map`, where `perf report` finds it.

use super::program::Program;
use std::io::Write;

/// Executable code for one program's body.
pub struct Native {
    code: memmap2::Mmap,
}

impl std::fmt::Debug for Native {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Native({} bytes)", self.code.len())
    }
}

/// The entry point: the register file, the program (for the calls back),
/// the state, the frame and the outputs.
type Entry = unsafe extern "sysv64" fn(
    regs: *mut f64,
    program: *const Program,
    state: *const f64,
    frame: *const f64,
    out: *mut f64,
);

/// Where the body's registers live: below `state` the state (behind r13),
/// then `frame` frame values (behind r14), then the register file (rbx).
#[derive(Clone, Copy)]
pub(super) struct Layout {
    pub state: u32,
    pub frame: u32,
}

impl Layout {
    /// The base register (x86 number) and displacement of register `r`.
    fn place(&self, r: u32) -> (u8, u32) {
        if r < self.state {
            (13, r)
        } else if r < self.state + self.frame {
            (14, r - self.state)
        } else {
            (3, r)
        }
    }

    fn pinned(&self, r: u32) -> bool {
        r < self.state + self.frame
    }
}

/// The call back's type.
type CallBack = unsafe extern "sysv64" fn(*mut f64, *const Program, usize, usize);

thread_local! {
    /// A panic caught in a call back on this thread, to resume once the
    /// machine code has returned.
    static PANIC: std::cell::Cell<Option<Box<dyn std::any::Any + Send>>> =
        const { std::cell::Cell::new(None) };
}

/// The call back for a batch of other operations: `singles[start..end]`
/// of `program` on the register file. A panic stops at this boundary
/// (unwinding through machine code would abort): the batch's remaining
/// operations are skipped, and [`Native::run`] resumes the panic.
///
/// # Safety
/// `regs` points to at least `program.registers()` values and `program`
/// to the program whose code calls it, as [`Native::run`] passes them.
unsafe extern "sysv64" fn singles(
    regs: *mut f64,
    program: *const Program,
    start: usize,
    end: usize,
) {
    // SAFETY: as the caller promises (Native::run's arguments, unchanged).
    let (r, p) = unsafe {
        let p = &*program;
        (std::slice::from_raw_parts_mut(regs, p.registers()), p)
    };
    let run = std::panic::AssertUnwindSafe(|| {
        for k in start..end {
            p.single(r, k);
        }
    });
    if let Err(payload) = std::panic::catch_unwind(run) {
        PANIC.with(|slot| {
            // The first panic of a run is the one resumed.
            let first = slot.take().unwrap_or(payload);
            slot.set(Some(first));
        });
    }
}

/// Why a program's body was not compiled to machine code: an invariant
/// the code's safety relies on does not hold (a bug in the scheduler,
/// never the user's input), or the system gives no executable memory.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Refused {
    #[error("operation {op} names register {reg}, not below the program's {registers}")]
    Register {
        op: usize,
        reg: u32,
        registers: usize,
    },
    #[error("operation {op} writes register {reg}, a pinned state or frame value")]
    Pinned { op: usize, reg: u32 },
    #[error("operation {op} calls back singles {start}..{end}, outside the program's {singles}")]
    Singles {
        op: usize,
        start: usize,
        end: usize,
        singles: usize,
    },
    #[error(
        "operation {op}: single {single} uses register {reg}, which the call back does not declare"
    )]
    Undeclared { op: usize, single: usize, reg: u32 },
    #[error("output {index} is register {reg}, not below the program's {registers}")]
    Output {
        index: usize,
        reg: u32,
        registers: usize,
    },
    #[error("the layout ({state} state, {frame} frame values) is not the program's ({state_inputs}, {frame_len}) or exceeds its {registers} registers")]
    Layout {
        state: u32,
        frame: u32,
        state_inputs: usize,
        frame_len: usize,
        registers: usize,
    },
    #[error(
        "{count} outputs and {registers} registers do not fit the program's ({outputs} outputs)"
    )]
    Outputs {
        count: usize,
        outputs: usize,
        registers: usize,
    },
    #[error("a displacement of {bytes} bytes does not fit in 32 bits")]
    Displacement { bytes: u64 },
    #[error("no executable memory: {0}")]
    Memory(String),
}

/// Checks every invariant [`Native::run`]'s safety relies on, for `ops`
/// compiled from `program` with `layout` and `outputs`:
///
/// - the layout is the program's (its state and frame sizes, which
///   [`Native::run`] checks against the arrays it is given), and fits its
///   registers;
/// - every register an operation reads or writes is below the program's
///   [`Program::registers`] (the register file's length), and no
///   operation writes a pinned (state or frame) register, which the code
///   reads from the caller's arrays;
/// - every call back's range of singles lies in the program's, and each
///   single's registers are declared in its reads and writes (so that the
///   cache stores them before the call and reloads them after);
/// - the outputs are the program's in number, each below the registers;
/// - every displacement (8 × a register or an output index) fits in a
///   signed 32-bit field.
pub(super) fn validate(
    ops: &[Op],
    program: &Program,
    layout: Layout,
    outputs: &[u32],
) -> Result<(), Refused> {
    let registers = program.registers();
    let pinned = u64::from(layout.state) + u64::from(layout.frame);
    if layout.state as usize != program.state_inputs()
        || layout.frame as usize != program.frame_len()
        || pinned > registers as u64
    {
        return Err(Refused::Layout {
            state: layout.state,
            frame: layout.frame,
            state_inputs: program.state_inputs(),
            frame_len: program.frame_len(),
            registers,
        });
    }
    if outputs.len() != program.outputs() {
        return Err(Refused::Outputs {
            count: outputs.len(),
            outputs: program.outputs(),
            registers,
        });
    }
    let bytes = 8 * registers.max(outputs.len()) as u64;
    if bytes > i32::MAX as u64 {
        return Err(Refused::Displacement { bytes });
    }
    let in_file = |op: usize, reg: u32| {
        if (reg as usize) < registers {
            Ok(())
        } else {
            Err(Refused::Register { op, reg, registers })
        }
    };
    for (i, op) in ops.iter().enumerate() {
        for r in op.reads() {
            in_file(i, r)?;
        }
        for w in op.writes() {
            in_file(i, w)?;
            if layout.pinned(w) {
                return Err(Refused::Pinned { op: i, reg: w });
            }
        }
        if let Op::Singles {
            start,
            end,
            reads,
            writes,
        } = op
        {
            if start > end || *end > program.singles_len() {
                return Err(Refused::Singles {
                    op: i,
                    start: *start,
                    end: *end,
                    singles: program.singles_len(),
                });
            }
            for k in *start..*end {
                let (r, w) = program.single_registers(k);
                for (reg, declared) in r
                    .iter()
                    .map(|x| (x, reads))
                    .chain(w.iter().map(|x| (x, writes)))
                {
                    if !declared.contains(reg) {
                        return Err(Refused::Undeclared {
                            op: i,
                            single: k,
                            reg: *reg,
                        });
                    }
                }
            }
        }
    }
    for (index, &reg) in outputs.iter().enumerate() {
        if reg as usize >= registers {
            return Err(Refused::Output {
                index,
                reg,
                registers,
            });
        }
    }
    Ok(())
}

/// The kinds of instruction the body needs.
pub(super) enum Op {
    /// d = x ∘ y for the SSE2 opcode (0x59 mul, 0x58 add, 0x5C sub, 0x5E
    /// div).
    Arith(u8, u32, u32, u32),
    /// d = x · x.
    Square(u32, u32),
    /// d = −x.
    Neg(u32, u32),
    /// singles[start..end], which read the registers `reads` and write
    /// `writes`.
    Singles {
        start: usize,
        end: usize,
        reads: Vec<u32>,
        writes: Vec<u32>,
    },
}

/// An operation's reads and writes, as the backward pass needs them.
impl Op {
    fn reads(&self) -> Vec<u32> {
        match self {
            Op::Arith(_, _, x, y) => vec![*x, *y],
            Op::Square(_, x) | Op::Neg(_, x) => vec![*x],
            Op::Singles { reads, .. } => reads.clone(),
        }
    }

    fn writes(&self) -> Vec<u32> {
        match self {
            Op::Arith(_, d, ..) | Op::Square(d, _) | Op::Neg(d, _) => vec![*d],
            Op::Singles { writes, .. } => writes.clone(),
        }
    }
}

/// No later reader.
const NEVER: usize = usize::MAX;

/// For each operation, the next reader of its result and of each operand
/// after it (an index into the operations; `ops.len()` for an output,
/// [`NEVER`] for a value no one reads again).
struct NextUse {
    result: Vec<usize>,
    operands: Vec<[usize; 2]>,
}

fn next_uses(ops: &[Op], registers: usize, outputs: &[u32]) -> NextUse {
    let mut next = vec![NEVER; registers];
    for &o in outputs {
        next[o as usize] = ops.len();
    }
    let mut result = vec![NEVER; ops.len()];
    let mut operands = vec![[NEVER; 2]; ops.len()];
    for (i, op) in ops.iter().enumerate().rev() {
        // The write happens after the reads: seen backwards, first.
        for w in op.writes() {
            result[i] = next[w as usize];
            next[w as usize] = NEVER;
        }
        let reads = op.reads();
        for (k, &r) in reads.iter().enumerate().take(2) {
            operands[i][k] = next[r as usize];
        }
        for r in reads {
            next[r as usize] = i;
        }
    }
    NextUse { result, operands }
}

/// The machine code of a body, built instruction by instruction.
struct Asm {
    code: Vec<u8>,
    layout: Layout,
    /// A displacement that did not fit (refused, never saturated).
    overflow: Option<u64>,
}

/// The xmm registers that cache values (xmm15 is the sign mask).
const CACHED: usize = 15;
const MASK: u8 = 15;

impl Asm {
    fn bytes(&mut self, b: &[u8]) {
        self.code.extend_from_slice(b);
    }

    /// The REX prefix for xmm registers `r` (ModRM.reg) and `b`
    /// (ModRM.rm), where either is above 7.
    fn rex(&mut self, r: u8, b: u8) {
        let v = 0x40 | ((r >> 3) << 2) | (b >> 3);
        if v != 0x40 {
            self.code.push(v);
        }
    }

    /// [rbx + 8 r] as a 32-bit displacement.
    fn disp(&mut self, r: u32) {
        let bytes = 8 * u64::from(r);
        let d = i32::try_from(bytes).unwrap_or_else(|_| {
            self.overflow.get_or_insert(bytes);
            0
        });
        self.code.extend_from_slice(&d.to_le_bytes());
    }

    /// `[prefix] 0F opcode xmm, [base + 8 slot]` (base rbx, r13, r14 or
    /// r15: none needs a SIB byte with a 32-bit displacement).
    fn at(&mut self, prefix: Option<u8>, opcode: u8, xmm: u8, base: u8, slot: u32) {
        self.code.extend(prefix);
        self.rex(xmm, base);
        self.bytes(&[0x0F, opcode, 0x80 | ((xmm & 7) << 3) | (base & 7)]);
        self.disp(slot);
    }

    /// `[prefix] 0F opcode xmm, [where register r lives]`
    fn mem(&mut self, prefix: Option<u8>, opcode: u8, xmm: u8, r: u32) {
        let (base, slot) = self.layout.place(r);
        self.at(prefix, opcode, xmm, base, slot);
    }

    /// `[prefix] 0F opcode dst, src`
    fn reg(&mut self, prefix: Option<u8>, opcode: u8, dst: u8, src: u8) {
        self.code.extend(prefix);
        self.rex(dst, src);
        self.bytes(&[0x0F, opcode, 0xC0 | ((dst & 7) << 3) | (src & 7)]);
    }

    /// movsd xmm, [rbx + 8 r]
    fn load(&mut self, xmm: u8, r: u32) {
        self.mem(Some(0xF2), 0x10, xmm, r);
    }

    /// movsd [rbx + 8 r], xmm (only temporaries are stored, and copies
    /// of pinned values into the file)
    fn store(&mut self, xmm: u8, r: u32) {
        self.at(Some(0xF2), 0x11, xmm, 3, r);
    }

    /// movaps dst, src
    fn copy(&mut self, dst: u8, src: u8) {
        self.reg(None, 0x28, dst, src);
    }

    /// mov rax, 1 << 63; movq xmm15, rax
    fn sign_mask(&mut self) {
        self.bytes(&[0x48, 0xB8]);
        self.imm64(1 << 63);
        self.bytes(&[0x66, 0x4C, 0x0F, 0x6E, 0xF8]);
    }

    fn imm64(&mut self, v: u64) {
        self.code.extend_from_slice(&v.to_le_bytes());
    }
}

/// A cached value: the register-file slot it belongs to, its next reader,
/// and whether memory lacks it.
#[derive(Clone, Copy)]
struct Slot {
    reg: u32,
    next: usize,
    dirty: bool,
}

/// The xmm registers' contents while the code is written.
struct Cache {
    slots: [Option<Slot>; CACHED],
}

impl Cache {
    fn find(&self, reg: u32) -> Option<u8> {
        (0..CACHED)
            .find(|&i| self.slots[i].is_some_and(|s| s.reg == reg))
            .map(|i| i as u8)
    }

    /// A free xmm register: an empty one, else the one whose value is read
    /// furthest ahead (stored first where it is still to be read). The
    /// current operation's operands, read now, are never taken.
    fn take(&mut self, a: &mut Asm) -> u8 {
        if let Some(i) = (0..CACHED).find(|&i| self.slots[i].is_none()) {
            return i as u8;
        }
        let i = (0..CACHED)
            .max_by_key(|&i| self.slots[i].map_or(0, |s| s.next))
            .unwrap_or(0);
        self.evict(a, i as u8);
        i as u8
    }

    /// Empties xmm `i`, storing its value where it is still to be read.
    fn evict(&mut self, a: &mut Asm, i: u8) {
        if let Some(s) = self.slots[i as usize].take() {
            if s.dirty && s.next != NEVER {
                a.store(i, s.reg);
            }
        }
    }

    /// The xmm register holding `reg`'s value, loading it if needed.
    fn get(&mut self, a: &mut Asm, reg: u32, now: usize) -> u8 {
        if let Some(i) = self.find(reg) {
            return i;
        }
        let i = self.take(a);
        a.load(i, reg);
        self.slots[i as usize] = Some(Slot {
            reg,
            next: now,
            dirty: false,
        });
        i
    }

    /// After reading `reg` at an operation: its next reader, and the
    /// register freed where there is none.
    fn read(&mut self, reg: u32, next: usize) {
        if let Some(i) = self.find(reg) {
            if next == NEVER {
                self.slots[i as usize] = None;
            } else if let Some(s) = &mut self.slots[i as usize] {
                s.next = next;
            }
        }
    }

    /// The new value of `reg` in xmm `i` (any older copy of `reg` dropped:
    /// it is overwritten).
    fn write(&mut self, i: u8, reg: u32, next: usize) {
        for (k, s) in self.slots.iter_mut().enumerate() {
            if k != i as usize && s.is_some_and(|s| s.reg == reg) {
                *s = None;
            }
        }
        self.slots[i as usize] = (next != NEVER).then_some(Slot {
            reg,
            next,
            dirty: true,
        });
    }

    /// For an operation on `x` at `now` whose result overwrites its first
    /// operand's xmm register: x's register, and the one the result goes
    /// to (a copy of x where x is still to be read after, at `next`).
    fn target(&mut self, a: &mut Asm, x: u32, now: usize, next: usize) -> (u8, u8) {
        let xs = self.get(a, x, now);
        if next == NEVER {
            return (xs, xs);
        }
        let t = self.take(a);
        a.copy(t, xs);
        (xs, t)
    }

    /// After the operation of [`Cache::target`]: x's next reader where
    /// it was copied; else its register now holds the result.
    fn done(&mut self, xs: u8, t: u8, x: u32, next: usize) {
        if t != xs {
            self.read(x, next);
        } else {
            self.slots[xs as usize] = None;
        }
    }

    /// Stores every value still to be read and empties the cache.
    fn flush(&mut self, a: &mut Asm) {
        for i in 0..CACHED {
            self.evict(a, i as u8);
        }
    }
}

impl Native {
    /// The code for `ops`, the body of `program`, on its register file
    /// laid out as `layout` says, writing `outputs` (registers) to the
    /// output array; refused where [`validate`] finds an invariant broken
    /// or executable memory cannot be had.
    pub(super) fn compile(
        ops: &[Op],
        program: &Program,
        layout: Layout,
        outputs: &[u32],
    ) -> Result<Native, Refused> {
        validate(ops, program, layout, outputs)?;
        let registers = program.registers();
        let uses = next_uses(ops, registers, outputs);
        let mut a = Asm {
            code: Vec::new(),
            layout,
            overflow: None,
        };
        // push rbx, r12, r13, r14, r15 (the stack 16-aligned for calls);
        // mov rbx, rdi; mov r12, rsi; mov r13, rdx; mov r14, rcx;
        // mov r15, r8.
        a.bytes(&[0x53, 0x41, 0x54, 0x41, 0x55, 0x41, 0x56, 0x41, 0x57]);
        a.bytes(&[0x48, 0x89, 0xFB, 0x49, 0x89, 0xF4, 0x49, 0x89, 0xD5]);
        a.bytes(&[0x49, 0x89, 0xCE, 0x4D, 0x89, 0xC7]);
        // The state and frame values the calls back read, into the file.
        let mut copied: Vec<u32> = ops
            .iter()
            .filter(|op| matches!(op, Op::Singles { .. }))
            .flat_map(|op| op.reads())
            .filter(|&r| layout.pinned(r))
            .collect();
        copied.sort_unstable();
        copied.dedup();
        for r in copied {
            a.load(0, r);
            a.store(0, r);
        }
        a.sign_mask();
        let mut cache = Cache {
            slots: [None; CACHED],
        };
        for (i, op) in ops.iter().enumerate() {
            let [xn, yn] = uses.operands[i];
            let dn = uses.result[i];
            match op {
                &Op::Arith(code, d, x, y) => {
                    let (xs, t) = cache.target(&mut a, x, i, xn);
                    match cache.find(y) {
                        Some(ys) => a.reg(Some(0xF2), code, t, ys),
                        None => a.mem(Some(0xF2), code, t, y),
                    }
                    cache.done(xs, t, x, xn);
                    if y != x {
                        cache.read(y, yn);
                    }
                    cache.write(t, d, dn);
                }
                &Op::Square(d, x) | &Op::Neg(d, x) => {
                    let (xs, t) = cache.target(&mut a, x, i, xn);
                    if matches!(op, Op::Square(..)) {
                        // mulsd t, t
                        a.reg(Some(0xF2), 0x59, t, t);
                    } else {
                        // xorps t, xmm15
                        a.reg(None, 0x57, t, MASK);
                    }
                    cache.done(xs, t, x, xn);
                    cache.write(t, d, dn);
                }
                Op::Singles { start, end, .. } => {
                    cache.flush(&mut a);
                    // mov rdi, rbx; mov rsi, r12; mov rdx, start;
                    // mov rcx, end; mov rax, singles; call rax
                    a.bytes(&[0x48, 0x89, 0xDF, 0x4C, 0x89, 0xE6]);
                    a.bytes(&[0x48, 0xBA]);
                    a.imm64(*start as u64);
                    a.bytes(&[0x48, 0xB9]);
                    a.imm64(*end as u64);
                    a.bytes(&[0x48, 0xB8]);
                    let callback: CallBack = singles;
                    a.imm64(callback as usize as u64);
                    a.bytes(&[0xFF, 0xD0]);
                    a.sign_mask();
                }
            }
        }
        // The outputs, from their xmm registers or where they live.
        for (i, &r) in outputs.iter().enumerate() {
            let x = match cache.find(r) {
                Some(x) => x,
                None => {
                    a.load(MASK, r);
                    MASK
                }
            };
            a.at(Some(0xF2), 0x11, x, 15, i as u32);
        }
        // pop r15, r14, r13, r12, rbx; ret
        a.bytes(&[0x41, 0x5F, 0x41, 0x5E, 0x41, 0x5D, 0x41, 0x5C, 0x5B, 0xC3]);
        if let Some(bytes) = a.overflow {
            return Err(Refused::Displacement { bytes });
        }
        let memory = |e: std::io::Error| Refused::Memory(e.to_string());
        let mut map = memmap2::MmapMut::map_anon(a.code.len()).map_err(memory)?;
        map.copy_from_slice(&a.code);
        let code = map.make_exec().map_err(memory)?;
        perf_map(&code, ops.len());
        Ok(Native { code })
    }
    /// Runs the body for `program`, the program it was compiled from, on
    /// the register file `regs` (at least `program.registers()` values),
    /// reading `state` and `frame` and writing the outputs to `out`.
    pub(super) fn run(
        &self,
        regs: &mut [f64],
        program: &Program,
        state: &[f64],
        frame: &[f64],
        out: &mut [f64],
    ) {
        assert!(
            regs.len() >= program.registers()
                && state.len() >= program.state_inputs()
                && frame.len() >= program.frame_len()
                && out.len() >= program.outputs(),
            "arrays too small for the program"
        );
        // SAFETY: the code is the body `compile` wrote for this program:
        // it reads the state below `program.state_inputs()`, the frame
        // below `program.frame_len()`, reads and writes the file only
        // below `program.registers()` and writes `program.outputs()`
        // outputs (all checked above); it keeps the stack aligned and the
        // callee-saved registers it uses, and calls back only `singles`
        // with the file and the program.
        unsafe {
            let entry: Entry = std::mem::transmute::<*const u8, Entry>(self.code.as_ptr());
            entry(
                regs.as_mut_ptr(),
                program,
                state.as_ptr(),
                frame.as_ptr(),
                out.as_mut_ptr(),
            );
        }
        if let Some(payload) = PANIC.with(|slot| slot.take()) {
            std::panic::resume_unwind(payload);
        }
    }
}

/// Names the code in `/tmp/perf-PID.map` (perf's convention for
/// generated code: `START SIZE NAME`, hexadecimal) where
/// `SAILSTAB_PERF_MAP` is set to anything but `0`; an unwritable map is
/// ignored, as perf ignores a missing one.
fn perf_map(code: &[u8], ops: usize) {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    static BODIES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let on = *ON.get_or_init(|| std::env::var_os("SAILSTAB_PERF_MAP").is_some_and(|v| v != "0"));
    if !on {
        return;
    }
    let n = BODIES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = format!("/tmp/perf-{}.map", std::process::id());
    let line = perf_map_line(code, &format!("sailstab-design-body-{n}-{ops}-ops"));
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
    {
        let _ = f.write_all(line.as_bytes());
    }
}

/// One line of a perf map for `code` named `name`.
fn perf_map_line(code: &[u8], name: &str) -> String {
    format!("{:x} {:x} {name}\n", code.as_ptr() as usize, code.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::{Bin, Graph, Id, Read, Un};
    use crate::table::Table;
    use std::sync::Arc;

    /// A small response table (one axis), for programs with table reads.
    fn table() -> Arc<Table> {
        let text =
            "angle,fx,fy\n-0.5,0.1,0.9\n-0.2,0.05,0.97\n0,0,1\n0.2,-0.05,0.97\n0.5,-0.1,0.9\n";
        Arc::new(Table::parse(text, "test").unwrap())
    }

    /// A program of every kind the body has: arithmetic batches, sine
    /// and cosine of one argument (one call back writing two registers),
    /// a power, an arctangent and a table read of component `comp`.
    fn program(comp: u8) -> Program {
        let mut g = Graph::with_tables(vec![table()]);
        let (x, v, a) = (g.input(0), g.input(1), g.input(2));
        let xa = g.mul(x, a);
        let s = g.un(Un::Sin, xa);
        let c = g.un(Un::Cos, xa);
        let q = g.bin(Bin::Div, s, v);
        let p = g.powf(q, 1.5);
        let t = g.bin(Bin::Atan2, p, c);
        let zero = g.constant(0.0);
        let read = Read {
            table: 0,
            comp,
            da: 0,
            dw: 0,
        };
        let f = g.table(read, x, zero);
        let sum = g.add(t, f);
        let n = g.neg(sum);
        let outputs: Vec<Id> = vec![n, s, c, g.mul(n, n)];
        Program::new(&g, 2, &outputs)
    }

    /// The operations `program` compiles to, and its first batch of
    /// calls back (its index).
    fn ops_of(p: &Program) -> (Vec<Op>, usize) {
        let ops = p.native_ops();
        let k = ops
            .iter()
            .position(|op| matches!(op, Op::Singles { reads, .. } if !reads.is_empty()))
            .expect("a call back");
        (ops, k)
    }

    /// The program as the scheduler writes it passes; each invariant
    /// broken on purpose (as a scheduler bug would break it) is refused,
    /// naming what broke, by the validation pass and by `compile`, which
    /// therefore never writes such code.
    #[test]
    fn a_corrupted_program_is_refused() {
        let p = program(1);
        assert!(p.is_native(), "{:?}", p.route());
        let (ops, k) = ops_of(&p);
        let (layout, outputs) = (p.layout(), p.output_registers().to_vec());
        assert_eq!(validate(&ops, &p, layout, &outputs), Ok(()));
        let registers = p.registers() as u32;
        let arith = ops
            .iter()
            .position(|op| matches!(op, Op::Arith(..)))
            .unwrap();
        let refused = |ops: &[Op], layout: Layout, outputs: &[u32]| {
            let v = validate(ops, &p, layout, outputs).unwrap_err();
            let c = Native::compile(ops, &p, layout, outputs).unwrap_err();
            assert_eq!(v, c);
            v
        };
        let with = |i: usize, op: Op| {
            let mut o = p.native_ops();
            o[i] = op;
            o
        };
        let Op::Arith(code, d, x, y) = ops[arith] else {
            unreachable!()
        };
        // A register past the file, read or written.
        let e = refused(
            &with(arith, Op::Arith(code, registers, x, y)),
            layout,
            &outputs,
        );
        assert!(
            matches!(e, Refused::Register { reg, .. } if reg == registers),
            "{e}"
        );
        let e = refused(&with(arith, Op::Neg(d, registers + 7)), layout, &outputs);
        assert!(
            matches!(e, Refused::Register { reg, .. } if reg == registers + 7),
            "{e}"
        );
        // A write to a pinned register: the state's first, the frame's.
        let e = refused(&with(arith, Op::Arith(code, 0, x, y)), layout, &outputs);
        assert!(matches!(e, Refused::Pinned { reg: 0, .. }), "{e}");
        let frame = layout.state;
        let e = refused(&with(arith, Op::Square(frame, x)), layout, &outputs);
        assert!(
            matches!(e, Refused::Pinned { reg, .. } if reg == frame),
            "{e}"
        );
        // Calls back past the program's singles, or backwards.
        let Op::Singles {
            start,
            end,
            reads,
            writes,
        } = &ops[k]
        else {
            unreachable!()
        };
        let n = p.singles_len();
        for (s, e) in [(*start, n + 1), (n + 2, n + 3), (*end, *start)] {
            let op = Op::Singles {
                start: s,
                end: e,
                reads: reads.clone(),
                writes: writes.clone(),
            };
            if s == e {
                continue;
            }
            let err = refused(&with(k, op), layout, &outputs);
            assert!(matches!(err, Refused::Singles { .. }), "{err}");
        }
        // A call back whose reads or writes leave out a register its
        // singles use (the cache would not store or reload it).
        for (r, w) in [
            (reads[1..].to_vec(), writes.clone()),
            (reads.clone(), writes[1..].to_vec()),
        ] {
            let op = Op::Singles {
                start: *start,
                end: *end,
                reads: r,
                writes: w,
            };
            let err = refused(&with(k, op), layout, &outputs);
            assert!(matches!(err, Refused::Undeclared { .. }), "{err}");
        }
        // Outputs: too many, too few, or past the file.
        let mut more = outputs.clone();
        more.push(outputs[0]);
        let e = refused(&ops, layout, &more);
        assert!(matches!(e, Refused::Outputs { .. }), "{e}");
        let e = refused(&ops, layout, &outputs[1..]);
        assert!(matches!(e, Refused::Outputs { .. }), "{e}");
        let mut past = outputs.clone();
        past[2] = registers;
        let e = refused(&ops, layout, &past);
        assert!(matches!(e, Refused::Output { index: 2, .. }), "{e}");
        // A layout that is not the program's.
        for wrong in [
            Layout {
                state: layout.state + 1,
                frame: layout.frame,
            },
            Layout {
                state: layout.state,
                frame: layout.frame + 1,
            },
        ] {
            let e = refused(&ops, wrong, &outputs);
            assert!(matches!(e, Refused::Layout { .. }), "{e}");
        }
    }

    /// A panic in a call back (a table read of a component the table does
    /// not have, as only a bug could ask) reaches the caller as the same
    /// panic, through the machine code, without aborting; the thread runs
    /// programs normally afterwards, the panic not resumed twice.
    #[test]
    fn a_panic_in_a_call_back_is_resumed_after_the_code_returns() {
        let bad = program(9);
        assert!(bad.is_native(), "{:?}", bad.route());
        let frame = bad.frame(&[0.4]);
        let run = || {
            let mut out = vec![0.0; bad.outputs()];
            bad.run(&frame, &[0.1, 0.7], &mut out);
        };
        let payload = std::panic::catch_unwind(run).unwrap_err();
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        assert!(message.contains("index out of bounds"), "{message}");
        let good = program(1);
        let frame = good.frame(&[0.4]);
        let (mut a, mut b) = (vec![0.0f64; good.outputs()], vec![0.0; good.outputs()]);
        good.run(&frame, &[0.1, 0.7], &mut a);
        good.interpret(&frame, &[0.1, 0.7], &mut b);
        assert_eq!(a, b);
        assert!(a.iter().all(|v| v.is_finite()), "{a:?}");
    }

    /// A perf map line is perf's `START SIZE NAME`, in hexadecimal, of the
    /// code's own address and length.
    #[test]
    fn a_perf_map_line_names_the_code() {
        let code = [0xC3u8; 300];
        let line = perf_map_line(&code, "sailstab-design-body-0-12-ops");
        let fields: Vec<&str> = line.trim_end().split(' ').collect();
        assert_eq!(fields.len(), 3, "{line}");
        assert_eq!(
            usize::from_str_radix(fields[0], 16).unwrap(),
            code.as_ptr() as usize
        );
        assert_eq!(usize::from_str_radix(fields[1], 16).unwrap(), 300);
        assert_eq!(fields[2], "sailstab-design-body-0-12-ops");
        assert!(line.ends_with('\n'));
    }
}
