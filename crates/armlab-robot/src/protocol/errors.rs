//! The ERR byte of a joint's reply.

/// The error bits of a joint module (the ERR byte of its reply).
///
/// The bit names follow CPR's 2020 ROS driver. Later CPR sources read 0x01, 0x02, 0x40 and 0x80
/// as temperature, e-stop, driver error and overcurrent instead: see [`ErrorBits::alt_names`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
pub struct ErrorBits(pub u8);

impl ErrorBits {
    /// 0x01 brown-out (later: temperature).
    pub const BROWN_OUT: u8 = 0x01;
    /// 0x02 velocity lag (later: e-stop).
    pub const VELOCITY_LAG: u8 = 0x02;
    /// 0x04 motor not enabled (normal after a reset).
    pub const MOTOR_NOT_ENABLED: u8 = 0x04;
    /// 0x08 communication watchdog: no command for about 50 ms.
    pub const WATCHDOG: u8 = 0x08;
    /// 0x10 position lag: the setpoint is further than the motor can follow.
    pub const POSITION_LAG: u8 = 0x10;
    /// 0x20 encoder.
    pub const ENCODER: u8 = 0x20;
    /// 0x40 overcurrent (later: driver error).
    pub const OVERCURRENT: u8 = 0x40;
    /// 0x80 CAN (later: overcurrent).
    pub const CAN: u8 = 0x80;

    const NAMES: [&'static str; 8] = [
        "brown-out",
        "velocity lag",
        "motor not enabled",
        "communication watchdog",
        "position lag",
        "encoder",
        "overcurrent",
        "CAN",
    ];
    const ALT_NAMES: [&'static str; 8] = [
        "temperature",
        "e-stop",
        "motor not enabled",
        "communication watchdog",
        "position lag",
        "encoder",
        "driver error",
        "overcurrent",
    ];

    /// No bit set.
    pub fn is_clear(self) -> bool {
        self.0 == 0
    }

    /// Whether every bit of `mask` is set.
    pub fn contains(self, mask: u8) -> bool {
        self.0 & mask == mask
    }

    /// The bits other than "motor not enabled", which is a state, not a fault.
    pub fn faults(self) -> ErrorBits {
        ErrorBits(self.0 & !Self::MOTOR_NOT_ENABLED)
    }

    /// The set bits by name (2020 driver reading), lowest bit first.
    pub fn names(self) -> Vec<&'static str> {
        (0..8)
            .filter(|b| self.0 & (1 << b) != 0)
            .map(|b| Self::NAMES[b])
            .collect()
    }

    /// The set bits by name in the later sources' reading.
    pub fn alt_names(self) -> Vec<&'static str> {
        (0..8)
            .filter(|b| self.0 & (1 << b) != 0)
            .map(|b| Self::ALT_NAMES[b])
            .collect()
    }
}

impl std::fmt::Display for ErrorBits {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.0 == 0 {
            write!(f, "none")
        } else {
            write!(f, "{}", self.names().join(", "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_from_the_table() {
        // 0x14 = 0x10 position lag + 0x04 motor not enabled.
        assert_eq!(
            ErrorBits(0x14).names(),
            vec!["motor not enabled", "position lag"]
        );
        assert_eq!(
            ErrorBits(0x81).alt_names(),
            vec!["temperature", "overcurrent"]
        );
        assert_eq!(ErrorBits(0x0C).faults(), ErrorBits(0x08));
        assert_eq!(ErrorBits(0).to_string(), "none");
        assert!(ErrorBits(0x18).contains(ErrorBits::WATCHDOG));
        assert!(!ErrorBits(0x10).contains(ErrorBits::WATCHDOG));
    }
}
