//! Plot rendering (being written).
