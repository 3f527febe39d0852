//! The ice as plain data: spheres, the rigid clumps some of them belong to, the parallel bonds
//! between them, and the external loads (hydrodynamics) acting on them. The stepper
//! ([`crate::system::Stepper`]) advances this data; it holds none of it.
//!
//! A *particle* is what the fluid sees and what `particle_states` publishes: a free sphere or a
//! whole clump. Its member spheres are what contacts see. The spheres of a clump are contiguous
//! in [`Spheres`]; their positions and velocities are derived from the clump's rigid-body state
//! every step.

#![allow(clippy::needless_range_loop)] // structure-of-arrays: one index runs over several arrays

use nalgebra::{UnitQuaternion, Vector3};

use crate::bond::{BondProperties, BondState};
use crate::clump::{ClumpSphere, MassProperties};
use crate::vec3::{add, cross};

pub use crate::vec3::Vec3;

/// `clump_of` value of a sphere that belongs to no clump.
pub const FREE: u32 = u32::MAX;

/// The spheres (structure of arrays).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Spheres {
    /// Centres, m.
    pub position_m: Vec<Vec3>,
    /// Velocities, m/s.
    pub velocity_m_s: Vec<Vec3>,
    /// Angular velocities, rad/s.
    pub angular_velocity_rad_s: Vec<Vec3>,
    /// Radii, m.
    pub radius_m: Vec<f64>,
    /// Index of the clump each sphere belongs to, or [`FREE`].
    pub clump_of: Vec<u32>,
    /// Kinematic spheres move at their given velocity whatever the forces (a clamped end, the
    /// far side of the level ice).
    pub kinematic: Vec<bool>,
    /// Particle id of each free sphere (stable while the window moves); members carry their
    /// clump's id.
    pub particle_id: Vec<u64>,
}

impl Spheres {
    /// Adds a free sphere at rest (particle id = its index at the time).
    pub fn push(&mut self, position_m: Vec3, radius_m: f64) {
        let id = self.len() as u64;
        self.push_with_id(position_m, radius_m, id);
    }

    /// Adds a free sphere at rest with a given particle id.
    pub fn push_with_id(&mut self, position_m: Vec3, radius_m: f64, particle_id: u64) {
        self.position_m.push(position_m);
        self.velocity_m_s.push([0.0; 3]);
        self.angular_velocity_rad_s.push([0.0; 3]);
        self.radius_m.push(radius_m);
        self.clump_of.push(FREE);
        self.kinematic.push(false);
        self.particle_id.push(particle_id);
    }

    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.position_m.len()
    }

    /// True with no spheres.
    pub fn is_empty(&self) -> bool {
        self.position_m.is_empty()
    }

    /// Keeps the spheres for which `keep[i]`, in order.
    pub(crate) fn retain_by(&mut self, keep: &[bool]) {
        fn r<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = 0;
            v.retain(|_| {
                k += 1;
                keep[k - 1]
            });
        }
        r(&mut self.position_m, keep);
        r(&mut self.velocity_m_s, keep);
        r(&mut self.angular_velocity_rad_s, keep);
        r(&mut self.radius_m, keep);
        r(&mut self.clump_of, keep);
        r(&mut self.kinematic, keep);
        r(&mut self.particle_id, keep);
    }
}

/// A rigid clump of spheres: its rigid-body state and where its spheres sit in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Clump {
    /// Particle id.
    pub particle_id: u64,
    /// Shape id (index into the scene's shape library; published with the state).
    pub shape_id: u32,
    /// First member sphere in [`Spheres`].
    pub first: u32,
    /// Number of member spheres.
    pub count: u32,
    /// Member centres in the body (principal) frame, m.
    pub offsets_m: Vec<Vec3>,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Principal moments of inertia, kg m².
    pub inertia_kg_m2: Vec3,
    /// Centre of mass, m.
    pub position_m: Vec3,
    /// Velocity of the centre of mass, m/s.
    pub velocity_m_s: Vec3,
    /// Body-to-world orientation.
    pub orientation: UnitQuaternion<f64>,
    /// Angular momentum in the world frame, kg m²/s.
    pub angular_momentum: Vec3,
    /// Radius of the sphere of equal volume, m.
    pub equivalent_radius_m: f64,
    /// Rotation from the body (principal) frame to the shape's construction frame.
    pub body_to_shape: UnitQuaternion<f64>,
    /// Centre of mass in the construction frame, m.
    pub centroid_in_shape_m: Vec3,
}

impl Clump {
    /// Angular velocity in the world frame, ω = R I⁻¹ Rᵀ L, rad/s.
    pub fn angular_velocity_rad_s(&self) -> Vec3 {
        let lb = self.orientation.inverse() * Vector3::from(self.angular_momentum);
        let wb = Vector3::new(
            lb.x / self.inertia_kg_m2[0],
            lb.y / self.inertia_kg_m2[1],
            lb.z / self.inertia_kg_m2[2],
        );
        (self.orientation * wb).into()
    }

    /// Orientation of the shape's construction frame (shape to world): what
    /// `particle_states` publishes, so that a consumer can rebuild the spheres from the shape.
    pub fn shape_orientation(&self) -> UnitQuaternion<f64> {
        self.orientation * self.body_to_shape.inverse()
    }

    /// Rotational kinetic energy ½ L·ω, J.
    pub fn rotational_energy_j(&self) -> f64 {
        let w = self.angular_velocity_rad_s();
        0.5 * (0..3).map(|k| w[k] * self.angular_momentum[k]).sum::<f64>()
    }
}

/// A parallel bond between spheres `i` and `j` (Eq. 3–8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bond {
    /// First sphere.
    pub i: u32,
    /// Second sphere.
    pub j: u32,
    /// Its geometry, stiffness and strength.
    pub properties: BondProperties,
    /// The loads it carries.
    pub state: BondState,
}

/// External loads on the particles for the coming steps (the hydrodynamic forces from the
/// coupler): per free sphere and per clump, force at the centre and torque, N and N·m. Empty
/// vectors mean none.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExternalLoads {
    /// Force on each sphere (used for free spheres only), N.
    pub sphere_force_n: Vec<Vec3>,
    /// Torque on each sphere (free spheres only), N·m.
    pub sphere_torque_nm: Vec<Vec3>,
    /// Force on each clump's centre of mass, N.
    pub clump_force_n: Vec<Vec3>,
    /// Torque on each clump about its centre of mass, N·m.
    pub clump_torque_nm: Vec<Vec3>,
    /// Added mass of each sphere (free spheres only), kg: its translation is integrated with
    /// m + m_a, the force on it scaled by m/(m + m_a) (the reaction −m_a a of the water it
    /// entrains counted as external work).
    pub sphere_added_mass_kg: Vec<f64>,
    /// Added mass of each clump, kg (as for spheres).
    pub clump_added_mass_kg: Vec<f64>,
}

/// The ice: spheres, clumps, bonds and external loads.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Ice {
    /// All spheres (free ones and clump members).
    pub spheres: Spheres,
    /// The clumps.
    pub clumps: Vec<Clump>,
    /// Intact bonds.
    pub bonds: Vec<Bond>,
    /// External loads.
    pub external: ExternalLoads,
}

impl Ice {
    /// Ice of free spheres only.
    pub fn from_spheres(spheres: Spheres) -> Ice {
        Ice {
            spheres,
            ..Default::default()
        }
    }

    /// Adds a clump of `shape` (spheres in its construction frame) with mass properties
    /// `props` (per unit density) and density `density_kg_m3`, its centre of mass at
    /// `position_m`, turned by `orientation` (construction frame to world), at rest.
    #[allow(clippy::too_many_arguments)]
    pub fn add_clump(
        &mut self,
        shape: &[ClumpSphere],
        props: &MassProperties,
        density_kg_m3: f64,
        position_m: Vec3,
        orientation: UnitQuaternion<f64>,
        particle_id: u64,
        shape_id: u32,
    ) {
        // Body frame = principal axes (made right-handed): world = orientation · axes · body.
        let mut axes = props.principal_axes;
        if axes.determinant() < 0.0 {
            let flipped = -axes.column(2);
            axes.set_column(2, &flipped);
        }
        let axes_q = UnitQuaternion::from_matrix(&axes);
        let body_to_world = orientation * axes_q;
        let index = self.clumps.len() as u32;
        let first = self.spheres.len() as u32;
        let mut offsets = Vec::with_capacity(shape.len());
        for s in shape {
            let local = Vector3::from(s.center_m) - props.centroid_m;
            let body = axes_q.inverse() * local;
            offsets.push(body.into());
            let world = Vector3::from(position_m) + body_to_world * body;
            self.spheres
                .push_with_id(world.into(), s.radius_m, particle_id);
            *self.spheres.clump_of.last_mut().expect("just pushed") = index;
        }
        let volume = props.volume_m3;
        self.clumps.push(Clump {
            particle_id,
            shape_id,
            first,
            count: shape.len() as u32,
            offsets_m: offsets,
            mass_kg: density_kg_m3 * volume,
            inertia_kg_m2: (props.principal_m5 * density_kg_m3).into(),
            position_m,
            velocity_m_s: [0.0; 3],
            orientation: body_to_world,
            angular_momentum: [0.0; 3],
            equivalent_radius_m: (3.0 * volume / (4.0 * std::f64::consts::PI)).cbrt(),
            body_to_shape: axes_q,
            centroid_in_shape_m: props.centroid_m.into(),
        });
    }

    /// Sets each clump's member spheres from the clump's state: positions (when `positions`),
    /// velocities v + ω × r and angular velocities ω.
    pub fn place_members(&mut self, positions: bool) {
        let s = &mut self.spheres;
        for c in &self.clumps {
            let w = c.angular_velocity_rad_s();
            for k in 0..c.count as usize {
                let i = c.first as usize + k;
                let arm: Vec3 = (c.orientation * Vector3::from(c.offsets_m[k])).into();
                if positions {
                    s.position_m[i] = add(c.position_m, arm);
                }
                s.velocity_m_s[i] = add(c.velocity_m_s, cross(w, arm));
                s.angular_velocity_rad_s[i] = w;
            }
        }
    }

    /// Number of particles (free spheres and clumps).
    pub fn particle_count(&self) -> usize {
        self.spheres.clump_of.iter().filter(|&&c| c == FREE).count() + self.clumps.len()
    }

    /// Removes the particles (free spheres and whole clumps) for which `remove` is true given
    /// the particle's centre, with their bonds; returns the new index of every old sphere
    /// (`u32::MAX` when removed), for the caller to remap what it keeps per sphere.
    pub fn remove_particles(&mut self, mut remove: impl FnMut(Vec3) -> bool) -> Vec<u32> {
        let n = self.spheres.len();
        let mut keep = vec![true; n];
        let mut keep_clump = vec![true; self.clumps.len()];
        for i in 0..n {
            if self.spheres.clump_of[i] == FREE && remove(self.spheres.position_m[i]) {
                keep[i] = false;
            }
        }
        for (k, c) in self.clumps.iter().enumerate() {
            if remove(c.position_m) {
                keep_clump[k] = false;
                for i in c.first..c.first + c.count {
                    keep[i as usize] = false;
                }
            }
        }
        let mut new_index = vec![u32::MAX; n];
        let mut next = 0u32;
        for i in 0..n {
            if keep[i] {
                new_index[i] = next;
                next += 1;
            }
        }
        let mut new_clump = vec![u32::MAX; self.clumps.len()];
        let mut next_clump = 0u32;
        for k in 0..self.clumps.len() {
            if keep_clump[k] {
                new_clump[k] = next_clump;
                next_clump += 1;
            }
        }
        self.spheres.retain_by(&keep);
        for c in &mut self.spheres.clump_of {
            if *c != FREE {
                *c = new_clump[*c as usize];
            }
        }
        let mut k = 0;
        self.clumps.retain(|_| {
            k += 1;
            keep_clump[k - 1]
        });
        for c in &mut self.clumps {
            c.first = new_index[c.first as usize];
        }
        self.bonds
            .retain(|b| keep[b.i as usize] && keep[b.j as usize]);
        for b in &mut self.bonds {
            b.i = new_index[b.i as usize];
            b.j = new_index[b.j as usize];
        }
        self.external = ExternalLoads::default();
        new_index
    }
}
