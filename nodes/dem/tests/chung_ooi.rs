//! Chung & Ooi (2011) benchmark tests 1–3 (parameters as published there): the
//! normal contact law integrated through whole impacts, against Hertz theory.

use brash_dem::material::{Effective, Material};
use brash_dem::normal::{NormalLaw, Tension};
use brash_dem::timestep::{hertz_contact_time_s, hertz_peak_overlap_m};

const GLASS: Material = Material {
    young_pa: 48e9,
    poisson: 0.20,
    density_kg_m3: 2800.0,
};
const LIMESTONE: Material = Material {
    young_pa: 20e9,
    poisson: 0.25,
    density_kg_m3: 2500.0,
};
const ALUMINIUM: Material = Material {
    young_pa: 70e9,
    poisson: 0.30,
    density_kg_m3: 2699.0,
};
const MAGNESIUM: Material = Material {
    young_pa: 40e9,
    poisson: 0.35,
    density_kg_m3: 1800.0,
};
const ALUMINA: Material = Material {
    young_pa: 380e9,
    poisson: 0.23,
    density_kg_m3: 4000.0,
};
const CAST_IRON: Material = Material {
    young_pa: 100e9,
    poisson: 0.25,
    density_kg_m3: 7000.0,
};
const RIGID: Material = Material {
    young_pa: f64::INFINITY,
    poisson: 0.0,
    density_kg_m3: f64::INFINITY,
};

/// What one integrated impact gave.
struct Impact {
    peak_force_n: f64,
    peak_overlap_m: f64,
    duration_s: f64,
    rebound_ratio: f64,
}

/// Integrates the relative normal motion of an impact at `v` with velocity Verlet, `steps` steps
/// per Hertz contact time.
fn impact(law: &NormalLaw, v: f64, steps: f64) -> Impact {
    let m = law.effective.mass_kg;
    let dt = hertz_contact_time_s(&law.effective, v) / steps;
    let (mut x, mut u) = (0.0f64, v); // overlap and its rate
    let mut a = 0.0;
    let (mut t, mut t_in) = (0.0, None);
    let (mut peak_f, mut peak_x) = (0.0f64, 0.0f64);
    loop {
        let u_half = u + 0.5 * a * dt;
        x += u_half * dt;
        t += dt;
        let f = law.force(x, u_half);
        if x > 0.0 && t_in.is_none() {
            t_in = Some(t - dt);
        }
        a = -f / m;
        u = u_half + 0.5 * a * dt;
        peak_f = peak_f.max(f);
        peak_x = peak_x.max(x);
        // Apart: no overlap, or no force while moving apart (the clamped law lets go early).
        if (x <= 0.0 || f == 0.0) && u < 0.0 && t_in.is_some() {
            break;
        }
    }
    Impact {
        peak_force_n: peak_f,
        peak_overlap_m: peak_x,
        duration_s: t - t_in.unwrap(),
        rebound_ratio: -u / v,
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

fn check_elastic(name: &str, eff: Effective, v: f64) {
    let law = NormalLaw::new(eff, 1.0, Tension::Allowed);
    let got = impact(&law, v, 4000.0);
    let d_max = hertz_peak_overlap_m(&eff, v);
    let f_max = 4.0 / 3.0 * eff.young_pa * eff.radius_m.sqrt() * d_max.powf(1.5);
    let t_c = hertz_contact_time_s(&eff, v);
    assert!(
        rel(got.peak_overlap_m, d_max) < 0.01,
        "{name}: overlap {} vs {d_max}",
        got.peak_overlap_m
    );
    assert!(
        rel(got.peak_force_n, f_max) < 0.01,
        "{name}: force {} vs {f_max}",
        got.peak_force_n
    );
    assert!(
        rel(got.duration_s, t_c) < 0.01,
        "{name}: duration {} vs {t_c}",
        got.duration_s
    );
    assert!(
        rel(got.rebound_ratio, 1.0) < 1e-6,
        "{name}: an elastic impact loses energy: {}",
        got.rebound_ratio
    );
}

#[test]
fn test1_sphere_sphere_head_on_elastic() {
    // R = 0.010 m, ±10 m/s each: a relative speed of 20 m/s.
    for (name, m) in [("glass", GLASS), ("limestone", LIMESTONE)] {
        let r = 0.010;
        let mass = m.sphere_mass_kg(r);
        check_elastic(name, Effective::spheres(&m, r, mass, &m, r, mass), 20.0);
    }
}

#[test]
fn test2_sphere_rigid_wall_elastic() {
    for (name, m) in [("aluminium", ALUMINIUM), ("magnesium", MAGNESIUM)] {
        let r = 0.10;
        check_elastic(
            name,
            Effective::sphere_wall(&m, r, m.sphere_mass_kg(r), &RIGID),
            0.2,
        );
    }
}

#[test]
fn test3_rebound_equals_the_target_restitution_with_and_without_the_clamp() {
    // R = 2.5 mm at 3.9 m/s against a wall of the same material; e = 0.1 … 0.9.
    for (name, m) in [("alumina", ALUMINA), ("cast iron", CAST_IRON)] {
        let r = 2.5e-3;
        let eff = Effective::sphere_wall(&m, r, m.sphere_mass_kg(r), &m);
        for e in [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9] {
            for tension in [Tension::Allowed, Tension::Clamped] {
                let got = impact(&NormalLaw::new(eff, e, tension), 3.9, 4000.0);
                assert!(
                    rel(got.rebound_ratio, e) < 0.01,
                    "{name}, e = {e}, {tension:?}: rebound {}",
                    got.rebound_ratio
                );
            }
        }
    }
}

#[test]
fn the_clamp_without_recalibration_rebounds_too_high() {
    // Thornton, Cummins & Cleary (2013): why the recalibration is needed.
    let m = ALUMINA;
    let r = 2.5e-3;
    let eff = Effective::sphere_wall(&m, r, m.sphere_mass_kg(r), &m);
    let textbook = NormalLaw {
        beta: brash_dem::normal::beta_of(0.1),
        ..NormalLaw::new(eff, 0.1, Tension::Clamped)
    };
    let got = impact(&textbook, 3.9, 4000.0);
    assert!(got.rebound_ratio > 0.2, "{}", got.rebound_ratio);
}

#[test]
fn an_unsafe_time_step_is_refused_with_the_bound() {
    use brash_dem::timestep::{check_time_step, rayleigh_time_s, stable_time_step_s};
    // The DEM benchmark's ice: R = 0.25 m, ρ = 910, E = 5e7 Pa, ν = 0.3.
    let ice = Material {
        young_pa: 5e7,
        poisson: 0.3,
        density_kg_m3: 910.0,
    };
    let r = 0.25;
    let mass = ice.sphere_mass_kg(r);
    let eff = Effective::spheres(&ice, r, mass, &ice, r, mass);
    let tr = rayleigh_time_s(&ice, r);
    let expected =
        std::f64::consts::PI * r * (910.0 / (5e7 / 2.6f64)).sqrt() / (0.1631 * 0.3 + 0.8766);
    assert!(rel(tr, expected) < 1e-12);
    let bound = stable_time_step_s(&ice, r, &eff, 3.1, 0.2, 20.0);
    assert!(check_time_step(bound.0 * 0.99, bound.clone()).is_ok());
    let e = check_time_step(1e-2, bound.clone())
        .unwrap_err()
        .to_string();
    assert!(e.contains(&format!("{:e}", bound.0)), "{e}");
}

const MU: f64 = 0.092;
const E_OBLIQUE: f64 = 0.98;
const R_OBLIQUE: f64 = 2.5e-3;

/// A sphere of radius 2.5 mm hitting the rigid wall z = 0 with tangential speed `vt0`, normal
/// speed `vn0` and spin `w0` about +y; returns (tangential speed, spin, slid at any time) after
/// the rebound.
fn wall_impact(m: &Material, vt0: f64, vn0: f64, w0: f64) -> (f64, f64, bool) {
    use brash_dem::tangential::{TangentialHistory, TangentialLaw};
    let r = R_OBLIQUE;
    let mass = m.sphere_mass_kg(r);
    let inertia = 0.4 * mass * r * r;
    let eff = Effective::sphere_wall(m, r, mass, &RIGID);
    let normal_law = NormalLaw::new(eff, E_OBLIQUE, Tension::Clamped);
    let tangential = TangentialLaw {
        effective: eff,
        friction: MU,
        beta: normal_law.beta,
    };
    // Centre height z (overlap δ = r − z), velocity (vx, vz), spin ω about y.
    let (mut z, mut vx, mut vz, mut w) = (r, vt0, -vn0, w0);
    let dt = hertz_contact_time_s(&eff, vn0) / 4000.0;
    let mut hist = TangentialHistory::default();
    let (mut ax, mut az, mut alpha) = (0.0, 0.0, 0.0);
    let mut touched = false;
    let mut slid = false;
    for _ in 0..1_000_000 {
        // Velocity Verlet (half kick, drift, forces, half kick).
        vx += 0.5 * ax * dt;
        vz += 0.5 * az * dt;
        w += 0.5 * alpha * dt;
        z += vz * dt;
        let delta = r - z;
        let (mut fx, mut fz, mut ty) = (0.0, 0.0, 0.0);
        if delta > 0.0 {
            touched = true;
            let fn_ = normal_law.force(delta, -vz);
            fz = fn_;
            // Contact point at −r ẑ: its velocity v + ω × (−r ẑ) = (vx − ω r, ·, ·) for ω along y.
            let slip = [vx - w * r, 0.0, 0.0];
            let step =
                tangential.force_with_energy(&mut hist, [0.0, 0.0, 1.0], delta, fn_, slip, dt);
            // (Energy goes to friction only while the contact slides.)
            slid |= step.friction_j > 0.0;
            fx = step.force_n[0];
            // Torque of F_t at −r ẑ about the centre: (−r ẑ) × (fx x̂) = −r fx ŷ.
            ty = -r * fx;
        } else if touched {
            break;
        }
        ax = fx / mass;
        az = fz / mass;
        alpha = ty / inertia;
        vx += 0.5 * ax * dt;
        vz += 0.5 * az * dt;
        w += 0.5 * alpha * dt;
    }
    (vx, w, slid)
}

/// The oblique impact of test 4 at |v| = 3.9 m/s, θ from the normal.
fn oblique(m: &Material, theta_deg: f64) -> (f64, f64, bool) {
    let th = theta_deg.to_radians();
    let (vt, w, slid) = wall_impact(m, 3.9 * th.sin(), 3.9 * th.cos(), 0.0);
    (vt / (3.9 * th.sin()), w, slid)
}

#[test]
fn test4_oblique_impact_follows_the_rigid_body_law_while_sliding() {
    let (mu, e, r) = (MU, E_OBLIQUE, R_OBLIQUE);
    let aluminium_alloy = Material {
        young_pa: 70e9,
        poisson: 0.33,
        density_kg_m3: 2700.0,
    };
    for m in [ALUMINA, aluminium_alloy] {
        for theta in [40.0f64, 50.0, 60.0, 70.0, 80.0] {
            let th = theta.to_radians();
            // Sliding throughout: tanθ ≥ (1 + mR²/I) μ(1+e) = 3.5 μ(1+e).
            assert!(brash_dem::tangential::slides_throughout(
                th.tan(),
                1.0,
                mu,
                e,
                1.0,
                1.0 + 2.5
            ));
            let (ratio, spin, slid) = oblique(&m, theta);
            assert!(slid);
            let expected_ratio = 1.0 - mu * (1.0 + e) / th.tan();
            let expected_spin = 2.5 * mu * (1.0 + e) * 3.9 * th.cos() / r;
            assert!(
                rel(ratio, expected_ratio) < 0.02,
                "θ = {theta}: v_t'/v_t {ratio} vs {expected_ratio}"
            );
            // Friction opposes the slip (+x), so the torque spins the sphere up about +y, towards
            // rolling; the spin is the rigid-body law's.
            assert!(
                spin > 0.0 && rel(spin, expected_spin) < 0.02,
                "θ = {theta}: ω' {spin} vs {expected_spin}"
            );
        }
    }
}

#[test]
fn test5_growing_tangential_speed_slides_beyond_the_rigid_body_threshold() {
    // Fixed normal speed 5 m/s, tangential speed growing; for a sphere on a wall the contact slides
    // throughout iff v_t ≥ μ(1+e) v_n (1 + mR²/I) = 3.5 μ(1+e) v_n. Above it the tangential
    // impulse is μ(1+e) m v_n: v_t' = v_t − μ(1+e) v_n.
    let vn = 5.0;
    let threshold = 3.5 * MU * (1.0 + E_OBLIQUE) * vn;
    for factor in [1.2, 2.0, 5.0, 10.0] {
        let vt = factor * threshold;
        assert!(brash_dem::tangential::slides_throughout(
            vt, vn, MU, E_OBLIQUE, 1.0, 3.5
        ));
        let (vt_after, _, _) = wall_impact(&ALUMINA, vt, vn, 0.0);
        let expected = vt - MU * (1.0 + E_OBLIQUE) * vn;
        assert!(
            rel(vt_after, expected) < 0.02,
            "v_t = {vt}: {vt_after} vs {expected}"
        );
    }
    // Below the threshold the rule says it does not slide throughout: the rebound keeps more
    // tangential speed than the sliding law would give (friction acts only part of the time).
    let vt = 0.5 * threshold;
    assert!(!brash_dem::tangential::slides_throughout(
        vt, vn, MU, E_OBLIQUE, 1.0, 3.5
    ));
    let (vt_after, _, _) = wall_impact(&ALUMINA, vt, vn, 0.0);
    assert!(vt_after > vt - MU * (1.0 + E_OBLIQUE) * vn);
}

#[test]
fn test6_a_spinning_sphere_dropped_on_a_wall_is_kicked_sideways_by_sliding_friction() {
    // No tangential speed, spin ω₀ about y: the contact point slips at −ω₀R. Sliding throughout
    // (ω₀R ≥ 3.5 μ(1+e) v_n): friction pushes the sphere along +x with impulse μ(1+e) m v_n,
    // so v_t' = μ(1+e) v_n and ω' = ω₀ − (5/2) μ(1+e) v_n / R.
    let vn = 0.2;
    for w0 in [400.0f64, 1000.0, 3000.0] {
        let slip = w0 * R_OBLIQUE;
        assert!(brash_dem::tangential::slides_throughout(
            slip, vn, MU, E_OBLIQUE, 1.0, 3.5
        ));
        let (vt, w, slid) = wall_impact(&CAST_IRON, 0.0, vn, w0);
        assert!(slid);
        let impulse_speed = MU * (1.0 + E_OBLIQUE) * vn;
        assert!(
            rel(vt, impulse_speed) < 0.02,
            "ω₀ = {w0}: v_t' = {vt} vs {impulse_speed}"
        );
        let w_expected = w0 - 2.5 * impulse_speed / R_OBLIQUE;
        assert!(
            rel(w, w_expected) < 0.02,
            "ω₀ = {w0}: ω' = {w} vs {w_expected}"
        );
    }
}

#[test]
fn test7_two_spinning_spheres_in_a_head_on_impact() {
    // Two equal spheres approach along x at ±v/2 spinning about z with ω₀ each: the contact
    // points slip at 2ω₀R along y. Sliding throughout iff 2ω₀R ≥ μ(1+e) v m*(2/m + 2R²/I)
    // = 3.5 μ(1+e) v; then the tangential impulse is μ(1+e) m* v: each sphere leaves with
    // tangential speed μ(1+e)v/2 (opposite senses) and spin ω₀ − 1.25 μ(1+e) v / R.
    use brash_dem::tangential::{TangentialHistory, TangentialLaw};
    let m = ALUMINIUM;
    let (r, v, e, mu) = (0.010, 0.2, 0.98, MU);
    let mass = m.sphere_mass_kg(r);
    let inertia = 0.4 * mass * r * r;
    let eff = Effective::spheres(&m, r, mass, &m, r, mass);
    let normal_law = NormalLaw::new(eff, e, Tension::Clamped);
    let tangential = TangentialLaw {
        effective: eff,
        friction: mu,
        beta: normal_law.beta,
    };
    for w0 in [20.0f64, 60.0, 200.0] {
        assert!(brash_dem::tangential::slides_throughout(
            2.0 * w0 * r,
            v,
            mu,
            e,
            mass / 2.0,
            2.0 / mass + 2.0 * r * r / inertia
        ));
        // Body 1 at −x moving +x; body 2 mirrors it, so only body 1 is integrated with the pair's
        // relative motion: gap closes at v, slip = 2ω R (ω the common spin, y-velocity u of body 1
        // and −u of body 2 add 2u to the slip).
        let dt = hertz_contact_time_s(&eff, v) / 4000.0;
        let (mut delta, mut un, mut u, mut w) = (0.0f64, v, 0.0f64, w0);
        let mut hist = TangentialHistory::default();
        let (mut an, mut at, mut alpha) = (0.0, 0.0, 0.0);
        let mut touched = false;
        for _ in 0..1_000_000 {
            un += 0.5 * an * dt;
            u += 0.5 * at * dt;
            w += 0.5 * alpha * dt;
            delta += un * dt;
            let (mut fn_, mut ft) = (0.0, 0.0);
            if delta > 0.0 {
                touched = true;
                fn_ = normal_law.force(delta, un);
                // Slip of body 1's contact point relative to body 2's, along y.
                let slip = [0.0, 2.0 * u + 2.0 * w * r, 0.0];
                ft = tangential.force(&mut hist, [1.0, 0.0, 0.0], delta, fn_, slip, dt)[1];
            } else if touched {
                break;
            }
            // Relative normal acceleration (reduced mass), body 1's tangential acceleration and
            // spin: torque of F_t (along y) at +R x̂: R x̂ × ft ŷ = R ft ẑ.
            an = -fn_ / (mass / 2.0);
            at = ft / mass;
            alpha = r * ft / inertia;
            un += 0.5 * an * dt;
            u += 0.5 * at * dt;
            w += 0.5 * alpha * dt;
        }
        let impulse = mu * (1.0 + e) * (mass / 2.0) * v;
        assert!(
            rel(u.abs(), impulse / mass) < 0.02,
            "ω₀ = {w0}: |u| = {} vs {}",
            u.abs(),
            impulse / mass
        );
        let w_expected = w0 - impulse * r / inertia;
        assert!(
            rel(w, w_expected) < 0.02,
            "ω₀ = {w0}: ω' = {w} vs {w_expected}"
        );
        assert!(rel(-un / v, e) < 0.01, "normal rebound {}", -un / v);
    }
}
