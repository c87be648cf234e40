//! A [`Program`]'s body as x86-64 machine code, for its f64 evaluations:
//! the interpreter's batches written out as straight-line SSE2 (one load,
//! one operation, one store per operation, the register file in memory
//! behind `rbx`), so no operation is dispatched or decoded at run time.
//! The operations outside the batched kinds (sin and cos, powers, table
//! reads, the other functions) are calls back into [`Program::single`],
//! the interpreter's own code for them.
//!
//! Each arithmetic operation is the instruction the interpreter's f64
//! arithmetic compiles to (`mulsd`, `addsd`, `subsd`, `divsd`; a negation
//! flips the sign bit), in the same order on the same operands, so the
//! two agree bit for bit; tests hold them so on every shipped design.
//! Only on x86-64 Linux (`mmap` for executable memory); elsewhere the
//! interpreter runs.

use super::program::Program;

/// Executable code for one program's body.
pub struct Native {
    code: memmap2::Mmap,
}

impl std::fmt::Debug for Native {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Native({} bytes)", self.code.len())
    }
}

/// The entry point: the register file and the program (for the calls
/// back).
type Entry = unsafe extern "C" fn(regs: *mut f64, program: *const Program);

/// The call back for a batch of other operations: `singles[start..end]`
/// of `program` on the register file.
///
/// # Safety
/// `regs` points to at least `program.registers()` values and `program`
/// to the program whose code calls it, as [`Native::run`] passes them.
unsafe extern "C" fn singles(regs: *mut f64, program: *const Program, start: usize, end: usize) {
    // SAFETY: as the caller promises (Native::run's arguments, unchanged).
    let (r, p) = unsafe {
        let p = &*program;
        (std::slice::from_raw_parts_mut(regs, p.registers()), p)
    };
    for k in start..end {
        p.single(r, k);
    }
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
    /// singles[start..end].
    Singles(usize, usize),
}

/// The machine code of a body, built instruction by instruction.
struct Asm(Vec<u8>);

impl Asm {
    fn bytes(&mut self, b: &[u8]) {
        self.0.extend_from_slice(b);
    }

    /// [rbx + 8 r] as a 32-bit displacement.
    fn disp(&mut self, r: u32) {
        let d = i32::try_from(8 * u64::from(r)).unwrap_or(i32::MAX);
        self.0.extend_from_slice(&d.to_le_bytes());
    }

    /// movsd xmm0, [rbx + 8 r]
    fn load(&mut self, r: u32) {
        self.bytes(&[0xF2, 0x0F, 0x10, 0x83]);
        self.disp(r);
    }

    /// OPsd xmm0, [rbx + 8 r]
    fn arith(&mut self, opcode: u8, r: u32) {
        self.bytes(&[0xF2, 0x0F, opcode, 0x83]);
        self.disp(r);
    }

    /// movsd [rbx + 8 r], xmm0
    fn store(&mut self, r: u32) {
        self.bytes(&[0xF2, 0x0F, 0x11, 0x83]);
        self.disp(r);
    }

    fn imm64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
}

impl Native {
    /// The code for `ops` on a register file of `registers` values; None
    /// where executable memory cannot be had or a register lies beyond a
    /// 32-bit displacement.
    pub(super) fn compile(ops: &[Op], registers: usize) -> Option<Native> {
        if registers.checked_mul(8)? > i32::MAX as usize {
            return None;
        }
        let mut a = Asm(Vec::new());
        // push rbx; push r12; sub rsp, 8 (the stack 16-aligned for calls);
        // mov rbx, rdi; mov r12, rsi.
        a.bytes(&[0x53, 0x41, 0x54, 0x48, 0x83, 0xEC, 0x08]);
        a.bytes(&[0x48, 0x89, 0xFB, 0x49, 0x89, 0xF4]);
        for op in ops {
            match *op {
                Op::Arith(code, d, x, y) => {
                    a.load(x);
                    a.arith(code, y);
                    a.store(d);
                }
                Op::Square(d, x) => {
                    a.load(x);
                    // mulsd xmm0, xmm0
                    a.bytes(&[0xF2, 0x0F, 0x59, 0xC0]);
                    a.store(d);
                }
                Op::Neg(d, x) => {
                    // mov rax, [rbx + 8x]; btc rax, 63; mov [rbx + 8d], rax
                    a.bytes(&[0x48, 0x8B, 0x83]);
                    a.disp(x);
                    a.bytes(&[0x48, 0x0F, 0xBA, 0xF8, 0x3F]);
                    a.bytes(&[0x48, 0x89, 0x83]);
                    a.disp(d);
                }
                Op::Singles(start, end) => {
                    // mov rdi, rbx; mov rsi, r12; mov rdx, start;
                    // mov rcx, end; mov rax, singles; call rax
                    a.bytes(&[0x48, 0x89, 0xDF, 0x4C, 0x89, 0xE6]);
                    a.bytes(&[0x48, 0xBA]);
                    a.imm64(start as u64);
                    a.bytes(&[0x48, 0xB9]);
                    a.imm64(end as u64);
                    a.bytes(&[0x48, 0xB8]);
                    let callback: unsafe extern "C" fn(*mut f64, *const Program, usize, usize) =
                        singles;
                    a.imm64(callback as usize as u64);
                    a.bytes(&[0xFF, 0xD0]);
                }
            }
        }
        // add rsp, 8; pop r12; pop rbx; ret
        a.bytes(&[0x48, 0x83, 0xC4, 0x08, 0x41, 0x5C, 0x5B, 0xC3]);
        let mut map = memmap2::MmapMut::map_anon(a.0.len()).ok()?;
        map.copy_from_slice(&a.0);
        let code = map.make_exec().ok()?;
        Some(Native { code })
    }

    /// Runs the body on `regs` (the state and the frame loaded, at least
    /// `program.registers()` values) for `program`, the program it was
    /// compiled from.
    pub(super) fn run(&self, regs: &mut [f64], program: &Program) {
        assert!(
            regs.len() >= program.registers(),
            "a register file too small"
        );
        // SAFETY: the code is the body `compile` wrote for this program:
        // it reads and writes only registers below `program.registers()`
        // (its operands and results are the program's), keeps the stack
        // aligned and the callee-saved registers it uses, and calls back
        // only `singles` with these same two pointers.
        unsafe {
            let entry: Entry = std::mem::transmute::<*const u8, Entry>(self.code.as_ptr());
            entry(regs.as_mut_ptr(), program);
        }
    }
}
