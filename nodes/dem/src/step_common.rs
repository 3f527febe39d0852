//! What every pass of the DEM step shares, apart from the stepper: the scene's settings (materials,
//! friction, gravity, walls, the time step) and the kernels of one contact or one body — a
//! sphere against a rigid surface, rolling resistance, the implicit added mass (Eq. 16). The
//! stepper ([`crate::system`]) and its passes (`first_half`, `force_pass`)
//! import these; nothing here imports them back.

use crate::hertz_mindlin::ContactLaw;
use crate::material::{Effective, Material};
use crate::particles::Vec3;
use crate::tangential::TangentialHistory;
use crate::vec3::{add, cross, dot, scale, sub};

/// A rigid plane wall: points with (x − point)·normal ≥ 0 are inside the domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// A point of the plane, m.
    pub point_m: Vec3,
    /// Unit normal pointing into the domain.
    pub normal: Vec3,
}

/// What the spheres are made of and what acts on them.
#[derive(Debug, Clone)]
pub struct SceneSettings {
    /// Sphere material.
    pub material: Material,
    /// Wall material.
    pub wall: Material,
    /// Coefficient of restitution.
    pub restitution: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// Rolling resistance coefficient μ_r (0: none): a torque μ_r R* F_n against the relative
    /// rotation of the contact (constant directional torque, Ai et al. 2011, type A), never
    /// more than stops that rotation within the step.
    pub rolling_friction: f64,
    /// Gravity, m/s².
    pub gravity_m_s2: Vec3,
    /// Walls.
    pub walls: Vec<Wall>,
    /// Time step, s.
    pub dt_s: f64,
}

/// The motion of one sphere that a contact reads.
pub struct SphereMotion {
    /// Radius, m.
    pub radius_m: f64,
    /// Velocity, m/s.
    pub velocity_m_s: Vec3,
    /// Angular velocity, rad/s.
    pub angular_velocity_rad_s: Vec3,
}

/// What a contact with a rigid surface does to sphere i in a step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RigidContact {
    pub force_n: Vec3,
    pub torque_nm: Vec3,
    pub elastic_j: f64,
    pub damping_j: f64,
    pub friction_j: f64,
}

/// Contact of sphere `i` with a rigid surface (a wall or the hull) of material `surface`:
/// `normal` points from the surface to the sphere centre, `delta` is the overlap and
/// `surface_velocity` the velocity of the surface. Updates the tangential `history`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn rigid_contact(
    s: &SphereMotion,
    mass: f64,
    law: &ContactLaw,
    normal: Vec3,
    delta: f64,
    surface_velocity: Vec3,
    history: &mut TangentialHistory,
    settings: &SceneSettings,
) -> RigidContact {
    let r = s.radius_m;
    let into = scale(normal, -1.0); // from the sphere centre towards the surface
    let vc = sub(
        add(
            s.velocity_m_s,
            cross(s.angular_velocity_rad_s, scale(into, r)),
        ),
        surface_velocity,
    );
    // (A flat: R* = r, m* = m.)
    let c = crate::hertz_mindlin::contact(law, r, mass, delta, into, vc, history);
    let inertia = 0.4 * mass * r * r;
    let (rolling, rolling_j) = rolling_torque(
        settings,
        r,
        c.normal_force_n,
        s.angular_velocity_rad_s,
        inertia,
    );
    RigidContact {
        force_n: add(scale(normal, c.normal_force_n), c.tangential_force_n),
        torque_nm: add(cross(scale(into, r), c.tangential_force_n), rolling),
        elastic_j: c.elastic_j,
        damping_j: c.damping_j,
        friction_j: c.friction_j + rolling_j,
    }
}

/// The Hertz–Mindlin law of the ice spheres against a rigid `surface` (E* and G* of the
/// pair; R* and m* are the sphere's).
pub(crate) fn surface_law(settings: &SceneSettings, surface: &Material, beta: f64) -> ContactLaw {
    let e = Effective::sphere_wall(&settings.material, 1.0, 1.0, surface);
    ContactLaw::new(
        e.young_pa,
        e.shear_pa,
        beta,
        settings.friction,
        settings.dt_s,
    )
}

/// Rolling resistance on body i of a contact with normal force `fn_` and relative angular
/// velocity `w_rel` (i minus j): the torque and the energy it takes out in the step.
pub(crate) fn rolling_torque(
    settings: &SceneSettings,
    r_star: f64,
    fn_: f64,
    w_rel: Vec3,
    inertia_i: f64,
) -> (Vec3, f64) {
    if settings.rolling_friction <= 0.0 || fn_ <= 0.0 {
        return ([0.0; 3], 0.0);
    }
    let w = dot(w_rel, w_rel).sqrt();
    if w == 0.0 {
        return ([0.0; 3], 0.0);
    }
    let m = (settings.rolling_friction * r_star * fn_).min(inertia_i * w / settings.dt_s);
    (scale(w_rel, -m / w), m * w * settings.dt_s)
}

/// Scales the total force `f` on a body of mass `mass_kg` carrying `added_kg` of entrained
/// water to the force that gives the body the acceleration f/(m + m_a) (Eq. 16 integrated
/// implicitly: stable for any m_a/m). Returns the work of the difference — the reaction
/// −m_a a of the entrained water — over the step, J (external work: it goes into the water's
/// kinetic energy).
pub(crate) fn with_added_mass(
    f: &mut Vec3,
    mass_kg: f64,
    added_kg: f64,
    velocity: Vec3,
    dt: f64,
) -> f64 {
    if added_kg <= 0.0 {
        return 0.0;
    }
    let scaled = scale(*f, mass_kg / (mass_kg + added_kg));
    let work = dot(sub(scaled, *f), velocity) * dt;
    *f = scaled;
    work
}

/// Sums of a pass over one step (energies in J): the force pass's, and the own loads' of a first
/// half (walls and external loads; no pairs or kinematic work there).
#[derive(Debug, Clone, Copy, Default)]
pub struct ForceSums {
    /// Elastic energy stored in the normal contacts.
    pub elastic_j: f64,
    /// Dissipated by the normal and tangential dashpots (and the sticking springs' work).
    pub damping_j: f64,
    /// Dissipated by sliding friction and rolling resistance.
    pub friction_j: f64,
    /// Work of the external loads and of the added mass's reaction.
    pub external_j: f64,
    /// Work of kinematic spheres on the others.
    pub kinematic_j: f64,
    /// Largest overlap over radius.
    pub max_overlap: f64,
    /// Largest load component on a kinematic sphere (its contacts and bonds), per axis, N.
    pub max_kinematic_load_n: Vec3,
    /// Sphere pairs in contact.
    pub touching_pairs: usize,
    /// Largest squared displacement of a sphere from the pair list's reference after its
    /// drift, m² (infinite without a reference; 0 over no spheres).
    pub moved2_m2: f64,
    /// Largest squared speed of a sphere whose displacement is bounded instead of measured
    /// (see `first_half::FirstHalf::moved2_m2`), m²/s².
    pub fastest_speed2_m2_s2: Option<f64>,
    /// Translational kinetic energy of the free spheres (when the energies are due).
    pub kinetic_j: f64,
    /// Rotational kinetic energy of the free spheres (when due).
    pub rotational_j: f64,
    /// Gravitational potential energy of the free spheres (when due).
    pub potential_j: f64,
}

impl ForceSums {
    /// Adds `o` to these.
    pub fn add(&mut self, o: &ForceSums) {
        self.elastic_j += o.elastic_j;
        self.damping_j += o.damping_j;
        self.friction_j += o.friction_j;
        self.external_j += o.external_j;
        self.kinematic_j += o.kinematic_j;
        self.max_overlap = self.max_overlap.max(o.max_overlap);
        for k in 0..3 {
            self.max_kinematic_load_n[k] =
                self.max_kinematic_load_n[k].max(o.max_kinematic_load_n[k]);
        }
        self.touching_pairs += o.touching_pairs;
        self.moved2_m2 = self.moved2_m2.max(o.moved2_m2);
        self.fastest_speed2_m2_s2 = match (self.fastest_speed2_m2_s2, o.fastest_speed2_m2_s2) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        self.kinetic_j += o.kinetic_j;
        self.rotational_j += o.rotational_j;
        self.potential_j += o.potential_j;
    }
}
