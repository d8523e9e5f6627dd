//! Plain-data serialisation as a flat list of `f64` "words": the dynamic state of a
//! simulation (integrator, modes, inputs), for FMU states that must survive a trip through
//! bytes into another process. No pointers, no layout tricks; every value read back is
//! checked (finite where it must be, booleans 0 or 1, counts integral), so garbage is refused.

/// Something that writes itself as words and reads itself back.
pub trait Words: Sized {
    /// Append the words.
    fn put(&self, out: &mut Vec<f64>);
    /// Read it back; `None` when the words are not a valid encoding.
    fn take(r: &mut Reader<'_>) -> Option<Self>;
}

/// Reads words in order.
#[derive(Debug)]
pub struct Reader<'a> {
    words: &'a [f64],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// A reader over `words`.
    pub fn new(words: &'a [f64]) -> Self {
        Self { words, pos: 0 }
    }

    /// The next word, any value.
    pub fn raw(&mut self) -> Option<f64> {
        let w = *self.words.get(self.pos)?;
        self.pos += 1;
        Some(w)
    }

    /// The next word, which must be finite.
    pub fn finite(&mut self) -> Option<f64> {
        self.raw().filter(|w| w.is_finite())
    }

    /// The next word as a count (integral, 0 ≤ n < 2^53).
    pub fn count(&mut self) -> Option<u64> {
        let w = self.finite()?;
        (w >= 0.0 && w.fract() == 0.0 && w < 9.007_199_254_740_992e15).then_some(w as u64)
    }

    /// The next word as a boolean (exactly 0 or 1).
    pub fn bool(&mut self) -> Option<bool> {
        match self.raw()? {
            0.0 => Some(false),
            1.0 => Some(true),
            _ => None,
        }
    }

    /// Whether every word was read.
    pub fn done(&self) -> bool {
        self.pos == self.words.len()
    }
}

impl Words for f64 {
    fn put(&self, out: &mut Vec<f64>) {
        out.push(*self);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        r.raw()
    }
}

impl Words for bool {
    fn put(&self, out: &mut Vec<f64>) {
        out.push(if *self { 1.0 } else { 0.0 });
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        r.bool()
    }
}

impl<T: Words + Copy + Default, const K: usize> Words for [T; K] {
    fn put(&self, out: &mut Vec<f64>) {
        for x in self {
            x.put(out);
        }
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        let mut a = [T::default(); K];
        for x in &mut a {
            *x = T::take(r)?;
        }
        Some(a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readers_refuse_what_is_not_an_encoding() {
        let mut r = Reader::new(&[0.5, 2.0, f64::NAN, 3.5]);
        assert_eq!(r.bool(), None, "0.5 is not a boolean");
        assert_eq!(r.count(), Some(2));
        assert_eq!(r.finite(), None);
        assert_eq!(r.count(), None, "3.5 is not a count");
        assert!(r.done());
        assert_eq!(r.raw(), None, "reading past the end");
        let mut out = Vec::new();
        [true, false].put(&mut out);
        2.5.put(&mut out);
        let mut r = Reader::new(&out);
        assert_eq!(<[bool; 2]>::take(&mut r), Some([true, false]));
        assert_eq!(f64::take(&mut r), Some(2.5));
        assert!(r.done());
    }
}
