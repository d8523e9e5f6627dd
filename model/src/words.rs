//! Plain-data serialisation as a flat list of `f64` "words": the dynamic state of a
//! simulation (integrator, modes, inputs), for FMU states that must survive a trip through
//! bytes into another process. No pointers, no layout tricks; every value read back is
//! checked (finite where it must be, booleans 0 or 1, counts integral), so garbage is refused.

use crate::ode::{Options, Stats, Vector};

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

impl<const N: usize> Words for Vector<N> {
    fn put(&self, out: &mut Vec<f64>) {
        out.extend(self.iter());
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        let mut v = Vector::<N>::zeros();
        for x in v.iter_mut() {
            *x = r.finite()?;
        }
        Some(v)
    }
}

impl Words for Options {
    fn put(&self, out: &mut Vec<f64>) {
        out.extend([self.rtol, self.h_max, self.h_min_relative]);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        let rtol = r.finite().filter(|x| (1e-14..=1e-2).contains(x))?;
        let h_max = r.raw().filter(|x| *x > 0.0)?;
        let h_min_relative = r.finite().filter(|x| *x > 0.0)?;
        Some(Self {
            rtol,
            h_max,
            h_min_relative,
        })
    }
}

impl Words for Stats {
    fn put(&self, out: &mut Vec<f64>) {
        for n in [
            self.steps,
            self.rejected,
            self.rhs_evaluations,
            self.jacobians,
            self.events,
        ] {
            out.push(n as f64);
        }
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        Some(Self {
            steps: r.count()?,
            rejected: r.count()?,
            rhs_evaluations: r.count()?,
            jacobians: r.count()?,
            events: r.count()?,
        })
    }
}

impl Words for crate::params::Tank {
    fn put(&self, out: &mut Vec<f64>) {
        out.push(match self {
            crate::params::Tank::Fore => 0.0,
            crate::params::Tank::Aft => 1.0,
        });
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        Some(if r.bool()? {
            crate::params::Tank::Aft
        } else {
            crate::params::Tank::Fore
        })
    }
}

impl Words for crate::actuator::PumpModes {
    fn put(&self, out: &mut Vec<f64>) {
        (self.rotor == crate::actuator::Rotor::Held).put(out);
        self.armed.put(out);
        self.stalled.put(out);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        let held = r.bool()?;
        Some(Self {
            rotor: if held {
                crate::actuator::Rotor::Held
            } else {
                crate::actuator::Rotor::Free
            },
            armed: r.bool()?,
            stalled: r.bool()?,
        })
    }
}

impl Words for crate::actuator::TankModes {
    fn put(&self, out: &mut Vec<f64>) {
        [self.empty, self.over_pressure, self.ambient_above].put(out);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        let [empty, over_pressure, ambient_above] = <[bool; 3]>::take(r)?;
        Some(Self {
            empty,
            over_pressure,
            ambient_above,
        })
    }
}

impl Words for crate::actuator::Modes {
    fn put(&self, out: &mut Vec<f64>) {
        self.pump.put(out);
        self.tank.put(out);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        Some(Self {
            pump: Words::take(r)?,
            tank: Words::take(r)?,
        })
    }
}

impl Words for crate::actuator::Input {
    fn put(&self, out: &mut Vec<f64>) {
        out.extend([self.voltage, self.vent_ratio]);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        let voltage = r.finite().filter(|v| *v >= 0.0)?;
        let vent_ratio = r.finite().filter(|k| (0.0..1.0).contains(k))?;
        Some(Self {
            voltage,
            vent_ratio,
        })
    }
}

/// Modes of a system without discrete state.
impl Words for () {
    fn put(&self, _out: &mut Vec<f64>) {}
    fn take(_r: &mut Reader<'_>) -> Option<Self> {
        Some(())
    }
}

impl<S, const N: usize, const M: usize> crate::sim::Stepper<S, N, M>
where
    S: crate::sim::Steppable<N, M>,
    S::Modes: Words,
    S::Inputs: Words,
{
    /// The dynamic state as words: both integrators, the system's modes and inputs, the
    /// last step's context. The system's constants are not included (the owner rebuilds
    /// them from its parameters) and neither are recorded events.
    pub fn put_words(&self, out: &mut Vec<f64>) {
        let (integ, last) = self.integrators();
        integ.put(out);
        last.put(out);
        self.system.modes().put(out);
        self.system.inputs().put(out);
        match self.step_context() {
            Some((m, i)) => {
                true.put(out);
                m.put(out);
                i.put(out);
            }
            None => false.put(out),
        }
    }

    /// Restore what [`Self::put_words`] wrote into this stepper (same system constants).
    /// `None`, leaving it unchanged, when the words are not a valid encoding.
    pub fn take_words(&mut self, r: &mut Reader<'_>) -> Option<()> {
        let integ = crate::ode::Rodas::<N>::take(r)?;
        let last = crate::ode::Rodas::<N>::take(r)?;
        let modes = S::Modes::take(r)?;
        let inputs = S::Inputs::take(r)?;
        let ctx = if r.bool()? {
            Some((S::Modes::take(r)?, S::Inputs::take(r)?))
        } else {
            None
        };
        self.restore_parts(integ, last, modes, inputs, ctx);
        Some(())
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
        Options::default().put(&mut out);
        let mut r = Reader::new(&out);
        assert_eq!(<[bool; 2]>::take(&mut r), Some([true, false]));
        assert_eq!(Options::take(&mut r), Some(Options::default()));
        assert!(r.done());
    }
}
