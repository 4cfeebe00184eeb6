//! Units: SI inside the engine, oilfield ("field") units at the edges.
//!
//! The factors are exact definitions (NIST SP 811), as fixed in physics.md, so a
//! round trip through field units loses nothing but the last bit.

/// Standard gravity, m/s² (exact, CGPM 1901).
pub const G: f64 = 9.806_65;
/// One inch in metres (exact).
pub const INCH: f64 = 0.0254;
/// One foot in metres (exact).
pub const FOOT: f64 = 0.3048;
/// One pound-force in newtons (exact: 0.45359237 kg × g).
pub const POUND_FORCE: f64 = 4.448_221_615_260_5;
/// One psi in pascals (lbf / in²).
pub const PSI: f64 = 6_894.757_293_168;
/// One avoirdupois pound in kilograms (exact).
pub const POUND: f64 = 0.453_592_37;
/// One pound per US gallon in kg/m³.
pub const PPG: f64 = 119.826_427;

/// The unit system of a request and of its reply.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UnitSystem {
    /// SI: m, N, Pa, N/m, m², kg/m³, kg/m, kg, m/s, m/s².
    #[default]
    Si,
    /// Oilfield: ft, in, lbf, psi, lbf/in, in², ppg, lb/ft³, lb/ft, lb, ft/s, ft/s².
    Field,
}

/// The kinds of quantity that cross the API, each with its SI and field unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Lengths along the string and distances (m | ft).
    Length,
    /// Pipe diameters (m | in).
    Diameter,
    /// Vibration displacement amplitude (m | in).
    Displacement,
    /// Force (N | lbf).
    Force,
    /// Pressure and elastic modulus (Pa | psi).
    Pressure,
    /// Spring stiffness (N/m | lbf/in).
    Stiffness,
    /// Area (m² | in²).
    Area,
    /// Mud density (kg/m³ | ppg).
    MudDensity,
    /// Steel density (kg/m³ | lb/ft³).
    SteelDensity,
    /// Mass per unit length (kg/m | lb/ft).
    LinearMass,
    /// Lumped mass (kg | lb).
    Mass,
    /// Velocity (m/s | ft/s).
    Velocity,
    /// Acceleration (m/s² | ft/s²).
    Acceleration,
    /// Viscous damping per unit length (N·s/m² | lbf·s/ft²).
    ViscousDamping,
    /// Quantities with the same unit in both systems (Hz, degrees, ratios).
    Dimensionless,
    /// Force per unit length (N/m | lbf/ft), e.g. normal contact force.
    ForcePerLength,
}

impl Quantity {
    /// SI value of one field unit of this quantity.
    pub const fn field_factor(self) -> f64 {
        match self {
            Quantity::Length => FOOT,
            Quantity::Diameter | Quantity::Displacement => INCH,
            Quantity::Force => POUND_FORCE,
            Quantity::Pressure => PSI,
            Quantity::Stiffness => POUND_FORCE / INCH,
            Quantity::Area => INCH * INCH,
            Quantity::MudDensity => PPG,
            Quantity::SteelDensity => POUND / (FOOT * FOOT * FOOT),
            Quantity::LinearMass => POUND / FOOT,
            Quantity::Mass => POUND,
            Quantity::Velocity => FOOT,
            Quantity::Acceleration => FOOT,
            Quantity::ViscousDamping => POUND_FORCE / (FOOT * FOOT),
            Quantity::Dimensionless => 1.0,
            Quantity::ForcePerLength => POUND_FORCE / FOOT,
        }
    }

    /// The unit's symbol in the given system (for CSV headers and docs).
    pub const fn symbol(self, system: UnitSystem) -> &'static str {
        match (system, self) {
            (UnitSystem::Si, Quantity::Length | Quantity::Diameter | Quantity::Displacement) => "m",
            (UnitSystem::Si, Quantity::Force) => "N",
            (UnitSystem::Si, Quantity::Pressure) => "Pa",
            (UnitSystem::Si, Quantity::Stiffness) => "N/m",
            (UnitSystem::Si, Quantity::Area) => "m2",
            (UnitSystem::Si, Quantity::MudDensity | Quantity::SteelDensity) => "kg/m3",
            (UnitSystem::Si, Quantity::LinearMass) => "kg/m",
            (UnitSystem::Si, Quantity::Mass) => "kg",
            (UnitSystem::Si, Quantity::Velocity) => "m/s",
            (UnitSystem::Si, Quantity::Acceleration) => "m/s2",
            (UnitSystem::Si, Quantity::ViscousDamping) => "N.s/m2",
            (UnitSystem::Si, Quantity::ForcePerLength) => "N/m",
            (UnitSystem::Field, Quantity::Length) => "ft",
            (UnitSystem::Field, Quantity::Diameter | Quantity::Displacement) => "in",
            (UnitSystem::Field, Quantity::Force) => "lbf",
            (UnitSystem::Field, Quantity::Pressure) => "psi",
            (UnitSystem::Field, Quantity::Stiffness) => "lbf/in",
            (UnitSystem::Field, Quantity::Area) => "in2",
            (UnitSystem::Field, Quantity::MudDensity) => "ppg",
            (UnitSystem::Field, Quantity::SteelDensity) => "lb/ft3",
            (UnitSystem::Field, Quantity::LinearMass) => "lb/ft",
            (UnitSystem::Field, Quantity::Mass) => "lb",
            (UnitSystem::Field, Quantity::Velocity) => "ft/s",
            (UnitSystem::Field, Quantity::Acceleration) => "ft/s2",
            (UnitSystem::Field, Quantity::ViscousDamping) => "lbf.s/ft2",
            (UnitSystem::Field, Quantity::ForcePerLength) => "lbf/ft",
            (_, Quantity::Dimensionless) => "1",
        }
    }
}

impl UnitSystem {
    /// Convert a value given in this system to SI.
    pub fn to_si(self, q: Quantity, value: f64) -> f64 {
        match self {
            UnitSystem::Si => value,
            UnitSystem::Field => value * q.field_factor(),
        }
    }

    /// Convert an SI value to this system.
    pub fn from_si(self, q: Quantity, value: f64) -> f64 {
        match self {
            UnitSystem::Si => value,
            UnitSystem::Field => value / q.field_factor(),
        }
    }

    /// The SI value `value` of a `q` for a message: in this system, with the unit's
    /// symbol (none for dimensionless quantities), to 12 significant digits (so that a
    /// round trip through SI does not show as 0.30000000000000004).
    pub fn show(self, q: Quantity, value: f64) -> String {
        let x = self.from_si(q, value);
        let x = format!("{x:.11e}").parse::<f64>().unwrap_or(x);
        match q {
            Quantity::Dimensionless => format!("{x}"),
            _ => format!("{x} {}", q.symbol(self)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn field_factors_are_the_exact_definitions() {
        assert_relative_eq!(POUND_FORCE, POUND * G, max_relative = 1e-15);
        assert_relative_eq!(PSI, POUND_FORCE / (INCH * INCH), max_relative = 1e-12);
        // 1 US gallon = 231 in³ exactly.
        assert_relative_eq!(PPG, POUND / (231.0 * INCH.powi(3)), max_relative = 1e-8);
        assert_relative_eq!(FOOT, 12.0 * INCH, max_relative = 1e-15);
    }

    #[test]
    fn table_3_lengths_convert_like_the_paper_prints_them() {
        // Table 3: 2400 ft of drill pipe is 731.52 m; 13212.30 ft in all is 4027.11 m.
        let f = UnitSystem::Field;
        assert_relative_eq!(f.to_si(Quantity::Length, 2400.0), 731.52, epsilon = 1e-9);
        assert_relative_eq!(
            f.to_si(Quantity::Length, 13212.30),
            4027.109,
            epsilon = 1e-3
        );
        // 850 psi is the 5.86 MPa of Table 4.
        assert_relative_eq!(
            f.to_si(Quantity::Pressure, 850.0),
            5.86e6,
            max_relative = 2e-3
        );
    }

    #[test]
    fn round_trip_is_identity_for_every_quantity() {
        use Quantity::*;
        for q in [
            Length,
            Diameter,
            Displacement,
            Force,
            Pressure,
            Stiffness,
            Area,
            MudDensity,
            SteelDensity,
            LinearMass,
            Mass,
            Velocity,
            Acceleration,
            ViscousDamping,
            Dimensionless,
            ForcePerLength,
        ] {
            let v = 1234.5678;
            let back = UnitSystem::Field.from_si(q, UnitSystem::Field.to_si(q, v));
            assert_relative_eq!(back, v, max_relative = 1e-14);
            assert_relative_eq!(UnitSystem::Si.to_si(q, v), v);
        }
    }
}
