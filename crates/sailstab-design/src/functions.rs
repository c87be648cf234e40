//! The formula language's functions, in one table ([`FUNCTIONS`]): the
//! parser ([`crate::expr`]) takes their names and numbers of arguments
//! from it, the graph ([`crate::graph`]) their operations, and a test
//! holds `docs/designs.md`'s list to it. Each operation's value over any
//! scalar ([`un`], [`bin`]) is written once, here, for both.

use sailstab_model::sail::{c, Scalar};

/// A function of one argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Un {
    Neg,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sqrt,
    Exp,
    Ln,
    Abs,
    /// −1 where the argument is negative, else 1 (the derivative of |x|,
    /// as the formulas' `abs` takes it); its own derivative is 0.
    Sign,
}

/// A function of two arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Bin {
    Add,
    Sub,
    Mul,
    Div,
    /// x^y.
    Pow,
    /// atan2(y, x).
    Atan2,
}

/// A function a formula may call: of one argument or of two.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    Unary(Un),
    Binary(Bin),
}

impl Function {
    /// The number of arguments it takes.
    pub fn arity(self) -> usize {
        match self {
            Function::Unary(_) => 1,
            Function::Binary(_) => 2,
        }
    }
}

/// The functions a formula may call, by name, in the order the docs list
/// them.
pub const FUNCTIONS: [(&str, Function); 12] = [
    ("sin", Function::Unary(Un::Sin)),
    ("cos", Function::Unary(Un::Cos)),
    ("tan", Function::Unary(Un::Tan)),
    ("asin", Function::Unary(Un::Asin)),
    ("acos", Function::Unary(Un::Acos)),
    ("atan", Function::Unary(Un::Atan)),
    ("atan2", Function::Binary(Bin::Atan2)),
    ("sqrt", Function::Unary(Un::Sqrt)),
    ("exp", Function::Unary(Un::Exp)),
    ("ln", Function::Unary(Un::Ln)),
    ("abs", Function::Unary(Un::Abs)),
    ("pow", Function::Binary(Bin::Pow)),
];

/// The function called `name`, if a formula may call it.
pub fn function(name: &str) -> Option<Function> {
    FUNCTIONS.iter().find(|(n, _)| *n == name).map(|&(_, f)| f)
}

/// f(x) over any scalar, as a formula's evaluation computes it.
#[inline]
pub fn un<D: Scalar>(f: Un, x: D) -> D {
    match f {
        Un::Neg => -x,
        Un::Sin => x.sin(),
        Un::Cos => x.cos(),
        Un::Tan => x.tan(),
        Un::Asin => x.asin(),
        Un::Acos => x.acos(),
        Un::Atan => x.atan(),
        Un::Sqrt => x.sqrt(),
        Un::Exp => x.exp(),
        Un::Ln => x.ln(),
        Un::Abs => {
            if x.re() < 0.0 {
                -x
            } else {
                x
            }
        }
        Un::Sign => c(if x.re() < 0.0 { -1.0 } else { 1.0 }),
    }
}

/// f(a, b) over any scalar, as a formula's evaluation computes it.
#[inline]
pub fn bin<D: Scalar>(f: Bin, a: D, b: D) -> D {
    match f {
        Bin::Add => a + b,
        Bin::Sub => a - b,
        Bin::Mul => a * b,
        Bin::Div => a / b,
        Bin::Pow => a.powd(b),
        Bin::Atan2 => a.atan2(b),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/designs.md lists the functions a formula may call: exactly
    /// the table's, in its order.
    #[test]
    fn the_docs_list_the_tables_functions() {
        let docs = include_str!("../../../docs/designs.md").replace('\n', " ");
        let start = docs.find("and the functions `").expect("the docs' list") + 19;
        let end = start + docs[start..].find('`').expect("the list's end");
        let listed: Vec<&str> = docs[start..end].split_whitespace().collect();
        let names: Vec<&str> = FUNCTIONS.iter().map(|(n, _)| *n).collect();
        assert_eq!(listed, names);
    }

    /// Every name in the table calls its own operation, with its arity.
    #[test]
    fn names_find_their_functions() {
        for (name, f) in FUNCTIONS {
            assert_eq!(function(name), Some(f));
        }
        assert_eq!(function("atan2").map(Function::arity), Some(2));
        assert_eq!(function("sinh"), None);
    }
}
