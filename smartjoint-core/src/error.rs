//! Construction errors: every one names the offending field.

use core::fmt;

/// Why a parameter set, plant or reference was rejected at construction.
///
/// Each variant carries the name of the field at fault (as written in the
/// struct that holds it), so a configuration file loader can point at it.
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ConfigError {
    /// The field is NaN or ±∞.
    NonFinite(&'static str),
    /// The field must be strictly positive.
    NotPositive(&'static str),
    /// The field must be zero or positive.
    Negative(&'static str),
    /// The field lies outside the range given in `expected`.
    OutOfRange {
        /// Field name.
        field: &'static str,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// `lower` must be strictly less than `upper`.
    Order {
        /// Field that must be the smaller.
        lower: &'static str,
        /// Field that must be the larger.
        upper: &'static str,
    },
    /// A matrix built from the field (C Γ for the control law) is not invertible.
    Singular(&'static str),
    /// A constant derived from valid-looking fields is not a finite, normal
    /// number (e.g. a subnormal product of extreme values).
    Derived {
        /// The derived quantity.
        quantity: &'static str,
        /// The fields it comes from.
        from: &'static str,
    },
    /// More items than the fixed capacity allows.
    TooMany {
        /// Field name.
        field: &'static str,
        /// Capacity.
        capacity: usize,
    },
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite(field) => write!(f, "`{field}` must be finite"),
            Self::NotPositive(field) => write!(f, "`{field}` must be > 0"),
            Self::Negative(field) => write!(f, "`{field}` must be >= 0"),
            Self::OutOfRange { field, expected } => {
                write!(f, "`{field}` is out of range: expected {expected}")
            }
            Self::Order { lower, upper } => write!(f, "`{lower}` must be < `{upper}`"),
            Self::Singular(field) => write!(f, "`{field}` gives a singular input matrix C·Γ"),
            Self::Derived { quantity, from } => {
                write!(
                    f,
                    "the derived {quantity} is not a finite, normal number (from {from})"
                )
            }
            Self::TooMany { field, capacity } => {
                write!(f, "`{field}` holds more than {capacity} items")
            }
        }
    }
}

impl core::error::Error for ConfigError {}

impl ConfigError {
    /// The name of the field at fault.
    pub fn field(&self) -> &'static str {
        match *self {
            Self::NonFinite(f) | Self::NotPositive(f) | Self::Negative(f) | Self::Singular(f) => f,
            Self::OutOfRange { field, .. } | Self::TooMany { field, .. } => field,
            Self::Derived { quantity, .. } => quantity,
            Self::Order { upper, .. } => upper,
        }
    }
}

/// Validation helpers shared by every parameter struct.
pub(crate) mod check {
    use super::ConfigError;
    use nalgebra::RealField;

    /// Finite, any sign.
    pub fn finite<T: RealField + Copy>(v: T, field: &'static str) -> Result<T, ConfigError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(ConfigError::NonFinite(field))
        }
    }

    /// Every entry of a matrix finite.
    pub fn all_finite<'a, T: RealField + Copy>(
        mut values: impl Iterator<Item = &'a T>,
        field: &'static str,
    ) -> Result<(), ConfigError> {
        if values.all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(ConfigError::NonFinite(field))
        }
    }

    /// Finite, non-zero and not subnormal in f32 (so in f64 too): a derived
    /// constant a division or a decay can rely on.
    pub fn normal<T: RealField + Copy>(
        v: T,
        quantity: &'static str,
        from: &'static str,
    ) -> Result<T, ConfigError> {
        if v.is_finite() && v.abs() >= crate::c(f64::from(f32::MIN_POSITIVE)) {
            Ok(v)
        } else {
            Err(ConfigError::Derived { quantity, from })
        }
    }

    /// Finite and > 0.
    pub fn positive<T: RealField + Copy>(v: T, field: &'static str) -> Result<T, ConfigError> {
        if finite(v, field)? > T::zero() {
            Ok(v)
        } else {
            Err(ConfigError::NotPositive(field))
        }
    }

    /// Finite and >= 0.
    pub fn non_negative<T: RealField + Copy>(v: T, field: &'static str) -> Result<T, ConfigError> {
        if finite(v, field)? >= T::zero() {
            Ok(v)
        } else {
            Err(ConfigError::Negative(field))
        }
    }

    /// Finite and inside `[lo, hi]` (or the open bounds when `open`).
    pub fn within<T: RealField + Copy>(
        v: T,
        lo: T,
        hi: T,
        open: bool,
        field: &'static str,
        expected: &'static str,
    ) -> Result<T, ConfigError> {
        let v = finite(v, field)?;
        let ok = if open {
            v > lo && v < hi
        } else {
            v >= lo && v <= hi
        };
        if ok {
            Ok(v)
        } else {
            Err(ConfigError::OutOfRange { field, expected })
        }
    }

    /// `lower < upper`, both finite.
    pub fn order<T: RealField + Copy>(
        lower: T,
        upper: T,
        lower_name: &'static str,
        upper_name: &'static str,
    ) -> Result<(), ConfigError> {
        finite(lower, lower_name)?;
        finite(upper, upper_name)?;
        if lower < upper {
            Ok(())
        } else {
            Err(ConfigError::Order {
                lower: lower_name,
                upper: upper_name,
            })
        }
    }
}
