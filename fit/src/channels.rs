//! The three logged signals the fit compares — depth, pitch and pump current — as one type, so
//! that a value per signal (a noise level, an RMSE, a series) says which signal it is.

use serde::Serialize;

/// One value per logged signal.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Channels<T> {
    /// Depth of the CB [m].
    pub depth: T,
    /// Pitch [rad].
    pub pitch: T,
    /// Pump current, total [A].
    pub current: T,
}

/// A logged signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Signal {
    /// Depth of the CB.
    Depth,
    /// Pitch.
    Pitch,
    /// Pump current.
    Current,
}

impl Signal {
    /// The three, in the fit's order (the order of the stacked residuals).
    pub const ALL: [Signal; 3] = [Signal::Depth, Signal::Pitch, Signal::Current];

    /// Its name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Signal::Depth => "depth",
            Signal::Pitch => "pitch",
            Signal::Current => "pump current",
        }
    }

    /// Its SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Signal::Depth => "m",
            Signal::Pitch => "rad",
            Signal::Current => "A",
        }
    }
}

impl<T> Channels<T> {
    /// From the three values.
    pub fn new(depth: T, pitch: T, current: T) -> Self {
        Self {
            depth,
            pitch,
            current,
        }
    }

    /// The same value for each signal.
    pub fn splat(v: T) -> Self
    where
        T: Clone,
    {
        Self::new(v.clone(), v.clone(), v)
    }

    /// Each value mapped.
    pub fn map<U>(self, mut f: impl FnMut(T) -> U) -> Channels<U> {
        Channels::new(f(self.depth), f(self.pitch), f(self.current))
    }

    /// Each value mapped with its signal.
    pub fn map_signal<U>(self, mut f: impl FnMut(Signal, T) -> U) -> Channels<U> {
        Channels::new(
            f(Signal::Depth, self.depth),
            f(Signal::Pitch, self.pitch),
            f(Signal::Current, self.current),
        )
    }

    /// References to the values.
    pub fn as_ref(&self) -> Channels<&T> {
        Channels::new(&self.depth, &self.pitch, &self.current)
    }

    /// Signal by signal with `other`.
    pub fn zip<U>(self, other: Channels<U>) -> Channels<(T, U)> {
        Channels::new(
            (self.depth, other.depth),
            (self.pitch, other.pitch),
            (self.current, other.current),
        )
    }

    /// The value of `signal`.
    pub fn get(&self, signal: Signal) -> &T {
        match signal {
            Signal::Depth => &self.depth,
            Signal::Pitch => &self.pitch,
            Signal::Current => &self.current,
        }
    }

    /// The values in the fit's order, depth, pitch, current.
    pub fn iter(&self) -> impl Iterator<Item = &T> {
        [&self.depth, &self.pitch, &self.current].into_iter()
    }

    /// The values with their signals, in the fit's order.
    pub fn signals(&self) -> impl Iterator<Item = (Signal, &T)> {
        Signal::ALL.into_iter().zip(self.iter())
    }
}

impl<T> From<[T; 3]> for Channels<T> {
    /// From `[depth, pitch, current]`.
    fn from([depth, pitch, current]: [T; 3]) -> Self {
        Self::new(depth, pitch, current)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_signals_keep_their_places() {
        let c = Channels::from([1.0, 2.0, 3.0]);
        assert_eq!(*c.get(Signal::Pitch), 2.0);
        let d = c.zip(Channels::splat(10.0)).map(|(a, b)| a * b);
        assert_eq!(d, Channels::new(10.0, 20.0, 30.0));
        let names: Vec<&str> = c.signals().map(|(s, _)| s.name()).collect();
        assert_eq!(names, ["depth", "pitch", "pump current"]);
        assert_eq!(
            c.map_signal(|s, v| format!("{v}{}", s.unit())).current,
            "3A"
        );
    }
}
