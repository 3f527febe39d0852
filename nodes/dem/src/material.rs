//! Elastic materials and effective contact values (Johnson 1985, Hertz contact; as used by
//! Chung & Ooi 2011).

/// An isotropic elastic material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Young's modulus E, Pa.
    pub young_pa: f64,
    /// Poisson's ratio ν.
    pub poisson: f64,
    /// Density ρ, kg/m³.
    pub density_kg_m3: f64,
}

impl Material {
    /// Shear modulus G = E / (2(1 + ν)), Pa.
    pub fn shear_pa(&self) -> f64 {
        self.young_pa / (2.0 * (1.0 + self.poisson))
    }

    /// Mass of a sphere of radius `r_m`, kg.
    pub fn sphere_mass_kg(&self, r_m: f64) -> f64 {
        self.density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * r_m.powi(3)
    }
}

/// Effective values of a contact between two bodies (a rigid wall: infinite radius and mass,
/// infinite modulus).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Effective {
    /// E*: 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂, Pa.
    pub young_pa: f64,
    /// G*: 1/G* = 2(2 − ν₁)(1 + ν₁)/E₁ + 2(2 − ν₂)(1 + ν₂)/E₂, Pa.
    pub shear_pa: f64,
    /// R*: 1/R* = 1/R₁ + 1/R₂, m.
    pub radius_m: f64,
    /// m*: m₁m₂/(m₁ + m₂), kg.
    pub mass_kg: f64,
}

impl Effective {
    /// Two spheres.
    pub fn spheres(a: &Material, ra: f64, ma: f64, b: &Material, rb: f64, mb: f64) -> Effective {
        Effective {
            young_pa: 1.0
                / ((1.0 - a.poisson.powi(2)) / a.young_pa + (1.0 - b.poisson.powi(2)) / b.young_pa),
            shear_pa: 1.0
                / (2.0 * (2.0 - a.poisson) * (1.0 + a.poisson) / a.young_pa
                    + 2.0 * (2.0 - b.poisson) * (1.0 + b.poisson) / b.young_pa),
            radius_m: 1.0 / (1.0 / ra + 1.0 / rb),
            mass_kg: ma * mb / (ma + mb),
        }
    }

    /// Two spheres of one material whose E* and G* are those of `moduli` (from
    /// [`Effective::spheres`] of that material once): the same bits as `spheres`, without
    /// recomputing the moduli for every contact.
    pub fn spheres_of(moduli: &Effective, ra: f64, ma: f64, rb: f64, mb: f64) -> Effective {
        Effective {
            young_pa: moduli.young_pa,
            shear_pa: moduli.shear_pa,
            radius_m: 1.0 / (1.0 / ra + 1.0 / rb),
            mass_kg: ma * mb / (ma + mb),
        }
    }

    /// A sphere against a wall of another material (a flat: infinite radius and mass).
    pub fn sphere_wall(a: &Material, ra: f64, ma: f64, wall: &Material) -> Effective {
        Effective {
            young_pa: 1.0
                / ((1.0 - a.poisson.powi(2)) / a.young_pa
                    + (1.0 - wall.poisson.powi(2)) / wall.young_pa),
            shear_pa: 1.0
                / (2.0 * (2.0 - a.poisson) * (1.0 + a.poisson) / a.young_pa
                    + 2.0 * (2.0 - wall.poisson) * (1.0 + wall.poisson) / wall.young_pa),
            radius_m: ra,
            mass_kg: ma,
        }
    }
}
