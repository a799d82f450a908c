//! Typed parameters between the host and the WGSL shaders.
//!
//! A pass's parameters are a plain struct declared once with [`shader_struct!`]: the Rust struct
//! the host fills in by field name, its WGSL declaration (generated from the same list, so the
//! two cannot disagree) and its words in declaration order, which are the bytes of the storage
//! buffer the shader reads the struct from. A struct is of one word type: `u32` (counts,
//! switches: a `bool` is the `u32` 0 or 1) or `real` (`f64` on the host, written to the device
//! in the precision of the run, see `crate::gpu::Precision`). Every member of such a struct has
//! the alignment of its word, so the WGSL layout has no padding and equals the words in order.

/// A value that can be a member of a shader struct of words `W`.
pub trait ShaderValue<W>: Sized {
    /// Its words.
    const WORDS: usize;
    /// Its WGSL type.
    fn wgsl_type() -> String;
    /// The WGSL expression of its value from its words in order, `next` giving the expression
    /// of each word in turn (a word itself, an array's or a struct's constructor).
    fn wgsl_constructor(next: &mut dyn FnMut() -> String) -> String {
        next()
    }
    /// Appends its words, in order.
    fn push_words(&self, out: &mut Vec<W>);
    /// Reads it from the next of `words` (zero where they run out).
    fn read_words(words: &mut std::slice::Iter<'_, W>) -> Self;
    /// Appends the WGSL declarations it needs (of the structs it is or holds), each once.
    fn declare(_out: &mut Vec<String>) {}
}

impl ShaderValue<u32> for u32 {
    const WORDS: usize = 1;
    fn wgsl_type() -> String {
        "u32".into()
    }
    fn push_words(&self, out: &mut Vec<u32>) {
        out.push(*self);
    }
    fn read_words(words: &mut std::slice::Iter<'_, u32>) -> Self {
        words.next().copied().unwrap_or(0)
    }
}

impl ShaderValue<u32> for bool {
    const WORDS: usize = 1;
    fn wgsl_type() -> String {
        "u32".into()
    }
    fn push_words(&self, out: &mut Vec<u32>) {
        out.push(u32::from(*self));
    }
    fn read_words(words: &mut std::slice::Iter<'_, u32>) -> Self {
        words.next().is_some_and(|&w| w != 0)
    }
}

impl ShaderValue<f64> for f64 {
    const WORDS: usize = 1;
    fn wgsl_type() -> String {
        "real".into()
    }
    fn push_words(&self, out: &mut Vec<f64>) {
        out.push(*self);
    }
    fn read_words(words: &mut std::slice::Iter<'_, f64>) -> Self {
        words.next().copied().unwrap_or(0.0)
    }
}

impl<W, T: ShaderValue<W>, const N: usize> ShaderValue<W> for [T; N] {
    const WORDS: usize = N * T::WORDS;
    fn wgsl_type() -> String {
        format!("array<{}, {N}>", T::wgsl_type())
    }
    fn wgsl_constructor(next: &mut dyn FnMut() -> String) -> String {
        let items: Vec<String> = (0..N).map(|_| T::wgsl_constructor(next)).collect();
        format!("{}({})", Self::wgsl_type(), items.join(", "))
    }
    fn push_words(&self, out: &mut Vec<W>) {
        for v in self {
            v.push_words(out);
        }
    }
    fn read_words(words: &mut std::slice::Iter<'_, W>) -> Self {
        std::array::from_fn(|_| T::read_words(words))
    }
    fn declare(out: &mut Vec<String>) {
        T::declare(out);
    }
}

/// A struct declared by [`shader_struct!`].
pub trait ShaderStruct<W>: ShaderValue<W> {
    /// Its words in declaration order: the content of its storage buffer.
    fn words(&self) -> Vec<W> {
        let mut out = Vec::new();
        self.push_words(&mut out);
        out
    }

    /// The struct whose words are `words` (zero where they run out).
    fn from_words(words: &[W]) -> Self {
        Self::read_words(&mut words.iter())
    }

    /// Its WGSL declaration, after those of the structs it holds.
    fn wgsl() -> String {
        let mut out = Vec::new();
        Self::declare(&mut out);
        out.join("\n")
    }
}

/// Declares a shader struct: `shader_struct! { /// doc  pub struct Name: u32 { /// doc  field:
/// Type, ... } }`, the word type `u32` or `f64` (WGSL `real`), each field's type a word, a
/// `bool` (in a `u32` struct), an array of them or another shader struct of the same words.
#[macro_export]
macro_rules! shader_struct {
    ($(#[doc = $doc:literal])* pub struct $name:ident: $word:ty {
        $($(#[doc = $fdoc:literal])* $field:ident: $ty:ty,)*
    }) => {
        $(#[doc = $doc])*
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        #[repr(C)]
        pub struct $name {
            $($(#[doc = $fdoc])* pub $field: $ty,)*
        }

        impl $crate::shader_types::ShaderValue<$word> for $name {
            const WORDS: usize =
                0 $(+ <$ty as $crate::shader_types::ShaderValue<$word>>::WORDS)*;
            fn wgsl_type() -> String {
                stringify!($name).into()
            }
            fn wgsl_constructor(next: &mut dyn FnMut() -> String) -> String {
                let fields: Vec<String> = vec![$(
                    <$ty as $crate::shader_types::ShaderValue<$word>>::wgsl_constructor(next),
                )*];
                format!("{}({})", stringify!($name), fields.join(", "))
            }
            fn push_words(&self, out: &mut Vec<$word>) {
                $($crate::shader_types::ShaderValue::<$word>::push_words(&self.$field, out);)*
            }
            fn read_words(words: &mut std::slice::Iter<'_, $word>) -> Self {
                $name {
                    $($field: <$ty as $crate::shader_types::ShaderValue<$word>>::read_words(words),)*
                }
            }
            fn declare(out: &mut Vec<String>) {
                $(<$ty as $crate::shader_types::ShaderValue<$word>>::declare(out);)*
                let mut text = format!("struct {} {{\n", stringify!($name));
                $(text += &format!(
                    "    {}: {},\n",
                    stringify!($field),
                    <$ty as $crate::shader_types::ShaderValue<$word>>::wgsl_type()
                );)*
                text += "}\n";
                if !out.contains(&text) {
                    out.push(text);
                }
            }
        }

        impl $crate::shader_types::ShaderStruct<$word> for $name {}
    };
}

/// The WGSL function `fn name(m: u32) -> T` that reads row `m` of the table `array` (a
/// `array<real>` or `array<u32>` binding of `stride` words per row): the struct `T` from the
/// words `m * stride`, `m * stride + 1`, ... in declaration order (`T` declared by
/// [`shader_struct!`], at most `stride` words).
pub fn loader<W, T: ShaderStruct<W>>(name: &str, array: &str, stride: usize) -> String {
    assert!(
        T::WORDS <= stride,
        "{} has {} words, more than a row's {stride}",
        T::wgsl_type(),
        T::WORDS
    );
    let mut k = 0;
    let mut next = || {
        let word = match k {
            0 => format!("{array}[o]"),
            _ => format!("{array}[o + {k}u]"),
        };
        k += 1;
        word
    };
    let value = T::wgsl_constructor(&mut next);
    format!(
        "fn {name}(m: u32) -> {ty} {{\n    let o = m * {stride}u;\n    return {value};\n}}\n",
        ty = T::wgsl_type()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    shader_struct! {
        /// A test struct.
        pub struct Inner: u32 {
            /// A count.
            n: u32,
            /// Three numbers.
            dims: [u32; 3],
        }
    }

    shader_struct! {
        /// A test struct holding another.
        pub struct Outer: u32 {
            /// The inner one.
            inner: Inner,
            /// A switch.
            on: bool,
        }
    }

    /// The words follow the declaration, nested structs in place, and the WGSL declares the
    /// nested struct first and once.
    #[test]
    fn words_and_declarations_follow_the_fields() {
        let o = Outer {
            inner: Inner {
                n: 7,
                dims: [1, 2, 3],
            },
            on: true,
        };
        assert_eq!(o.words(), vec![7, 1, 2, 3, 1]);
        assert_eq!(Outer::from_words(&o.words()), o);
        let wgsl = Outer::wgsl();
        assert_eq!(
            wgsl,
            "struct Inner {\n    n: u32,\n    dims: array<u32, 3>,\n}\n\n\
             struct Outer {\n    inner: Inner,\n    on: u32,\n}\n"
        );
    }

    /// A struct's words count its nested members, and its loader builds it from consecutive
    /// words of a row in the same order.
    #[test]
    fn loader_reads_the_words_in_order() {
        assert_eq!(<Inner as ShaderValue<u32>>::WORDS, 4);
        assert_eq!(<Outer as ShaderValue<u32>>::WORDS, 5);
        assert_eq!(
            loader::<u32, Outer>("outer_row", "table", 8),
            "fn outer_row(m: u32) -> Outer {\n    let o = m * 8u;\n    return Outer(Inner(table[o], \
             array<u32, 3>(table[o + 1u], table[o + 2u], table[o + 3u])), table[o + 4u]);\n}\n"
        );
    }
}
