//! The panel method and the wave model against the published answers (the sphere in uniform
//! flow, Lamb 1932; Kelvin's wedge; Michell 1898's thin-ship wave resistance of a Wigley hull).

use std::f64::consts::PI;

use brash_fluid::body::sphere;
use brash_fluid::flow::{PanelBody, PotentialFlow};
use brash_fluid::waves::{KelvinWaves, PointSource};

/// Uniform flow U past a sphere: surface speed (3/2) U sin θ, Cp = 1 − (9/4) sin²θ (θ from the
/// stream axis, which is the mesh's polar axis). Tolerances: the speed within 1 % where it is
/// largest (|sin θ| > 0.9), Cp within 0.01 (1 % of the dynamic pressure) everywhere, on the
/// finest of three meshes; the error falls with refinement (about as h²).
#[test]
fn uniform_flow_past_a_sphere_has_the_analytic_surface_speed_and_pressure() {
    let u = 2.0;
    let mut errors = Vec::new();
    println!("| panels | max speed error (|sin θ| > 0.9) | max |ΔCp| |");
    println!("|---|---|---|");
    for (rings, sectors) in [(12, 24), (24, 48), (36, 72)] {
        let body = sphere(1.0, [0.0; 3], rings, sectors);
        let n = body.panels.len();
        let flow = PotentialFlow::solve(body, [0.0, 0.0, u]).unwrap();
        let (mut speed_error, mut cp_error) = (0.0f64, 0.0f64);
        for i in 0..n {
            let c = flow.body().panels[i].centroid_m;
            let r = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
            let sin = (1.0 - (c[2] / r).powi(2)).max(0.0).sqrt();
            let v = flow.surface_velocity(i);
            let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if sin > 0.9 {
                speed_error = speed_error.max((speed / (1.5 * u * sin) - 1.0).abs());
            }
            let cp = 1.0 - (speed / u).powi(2);
            cp_error = cp_error.max((cp - (1.0 - 2.25 * sin * sin)).abs());
            // The no-flux condition holds at the collocation point.
            let n_i = flow.body().panels[i].normal;
            assert!((v[0] * n_i[0] + v[1] * n_i[1] + v[2] * n_i[2]).abs() < 1e-9 * u);
        }
        println!("| {n} | {speed_error:.4} | {cp_error:.4} |");
        errors.push((speed_error, cp_error));
    }
    let (speed, cp) = errors[2];
    assert!(speed < 0.01, "surface speed off by {speed}");
    assert!(cp < 0.01, "Cp off by {cp}");
    assert!(
        errors
            .windows(2)
            .all(|w| w[1].0 < w[0].0 && w[1].1 < w[0].1)
    );
}

/// A double body (the lower half of a sphere centred on z = 0 with its images) is the whole
/// sphere: the images make z = 0 a wall.
#[test]
fn the_double_body_of_a_half_sphere_is_the_whole_sphere() {
    let whole = sphere(1.0, [0.0; 3], 16, 32);
    let lower: Vec<_> = whole
        .panels
        .iter()
        .filter(|p| p.centroid_m[2] < 0.0)
        .cloned()
        .collect();
    let half = PanelBody {
        panels: lower,
        mirror_z: true,
    };
    let a = PotentialFlow::solve(whole, [1.0, 0.3, 0.0]).unwrap();
    let b = PotentialFlow::solve(half, [1.0, 0.3, 0.0]).unwrap();
    for p in [[1.5, 0.2, -0.3], [0.0, -2.0, -0.01], [-1.2, 1.2, 0.0]] {
        let (va, vb) = (a.velocity(p), b.velocity(p));
        for k in 0..3 {
            assert!((va[k] - vb[k]).abs() < 1e-9, "{p:?}: {va:?} vs {vb:?}");
        }
    }
    // No flow through the plane of symmetry.
    assert!(b.velocity([2.0, 0.5, 0.0])[2].abs() < 1e-12);
}

/// The angle of the line through the largest elevation across a cut at distance `x_behind_m`
/// downstream of a source, degrees.
fn cusp_angle_deg(waves: &KelvinWaves, x_behind_m: f64, dy: f64) -> f64 {
    let (lo, hi) = (15f64.to_radians().tan(), 24f64.to_radians().tan());
    let n = ((hi - lo) * x_behind_m / dy) as usize;
    let (mut best, mut at) = (0.0, 0.0);
    for k in 0..=n {
        let y = (lo + (hi - lo) * k as f64 / n as f64) * x_behind_m;
        let z = waves.at([-x_behind_m, y, 0.0]).elevation_m.abs();
        if z > best {
            best = z;
            at = y;
        }
    }
    (at / x_behind_m).atan().to_degrees()
}

/// Kelvin's wedge: the cusps of the pattern of a moving source lie on a half-angle of
/// arcsin(1/3) = 19.47°. At finite distance the largest wave sits inside the caustic by an
/// angle falling as (distance)^(−2/3) (the Airy scaling of a cusp); the angle extrapolated from
/// 100, 200 and 400 wavelengths downstream must be within 0.5° of 19.47°.
#[test]
fn the_wave_pattern_of_a_moving_source_has_the_kelvin_wedge_angle() {
    let (u, g) = (3.0, 9.81);
    let lambda0 = 2.0 * PI * u * u / g;
    let source = PointSource {
        position_m: [0.0, 0.0, -0.1 * lambda0],
        flux_m3_s: 1.0,
        length_m: 0.0,
    };
    let mut angles = Vec::new();
    for wavelengths in [100.0, 200.0, 400.0] {
        let x = wavelengths * lambda0;
        let waves = KelvinWaves::new(
            vec![source],
            u,
            g,
            lambda0 / 3.0,
            x / 24f64.to_radians().cos(),
        );
        angles.push((x, cusp_angle_deg(&waves, x, lambda0 / 16.0)));
    }
    // Least squares α = α∞ + b x^(−2/3).
    let (mut sxx, mut sx, mut sy, mut sxy) = (0.0, 0.0, 0.0, 0.0);
    for &(x, a) in &angles {
        let s = x.powf(-2.0 / 3.0);
        sxx += s * s;
        sx += s;
        sy += a;
        sxy += s * a;
    }
    let n = angles.len() as f64;
    let b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    let alpha = (sy - b * sx) / n;
    println!("cusp angle at 100, 200, 400 λ0: {angles:?}; extrapolated {alpha:.3}°");
    let kelvin = (1.0f64 / 3.0).asin().to_degrees();
    assert!((alpha - kelvin).abs() < 0.5, "{alpha} vs {kelvin}");
    // Each finite-distance angle is inside the wedge and approaches it.
    assert!(angles.windows(2).all(|w| w[1].1 >= w[0].1 - 0.05));
}

/// The wave field's amplitude and sign: the wave resistance of the sources from the Lagally
/// force of the computed wave velocity, R = ρ Σ m_j u_w(x_j), equals Michell's integral
/// R = (4ρg²/(πU²)) ∫₁^∞ λ²/√(λ²−1) |Σ (m_j/2U) e^{k₀λ²z_j + i k₀λx_j}|² dλ of the same
/// sources (the thin-ship sources m = 2U Y_x dx dz of a Wigley hull, L:B:T = 1 : 0.1 : 0.0625,
/// Fr = 0.3), within 1 %.
#[test]
fn the_wave_resistance_of_a_wigley_hull_is_michells() {
    let (l, b, t, g, rho) = (100.0f64, 10.0, 6.25, 9.81, 1025.0);
    let u = 0.3 * (g * l).sqrt();
    let (nx, nz) = (40, 6);
    let (dx, dz) = (l / nx as f64, t / nz as f64);
    let mut sources = Vec::new();
    for i in 0..nx {
        let x = -0.5 * l + (i as f64 + 0.5) * dx;
        for k in 0..nz {
            let z = -(k as f64 + 0.5) * dz;
            let y_x = 0.5 * b * (-8.0 * x / (l * l)) * (1.0 - (z / t).powi(2));
            sources.push(PointSource {
                position_m: [x, 0.0, z],
                flux_m3_s: 2.0 * u * y_x * dx * dz,
                length_m: dx,
            });
        }
    }
    let waves = KelvinWaves::new(sources.clone(), u, g, 0.5, l);
    let table = waves.table(&sources.iter().map(|s| s.position_m[0]).collect::<Vec<_>>());
    let lagally: f64 = sources
        .iter()
        .map(|s| rho * s.flux_m3_s * waves.at_station(&table, s.position_m).velocity_m_s[0])
        .sum();
    // Michell, λ = cosh τ (so dλ/√(λ²−1) = dτ), midpoint rule, out to λ where the deepest
    // decay has killed the integrand.
    let k0 = g / (u * u);
    let tau_max = (12.6f64 / k0).sqrt().acosh();
    let steps = 200_000;
    let mut michell = 0.0;
    for s in 0..steps {
        let tau = (s as f64 + 0.5) * tau_max / steps as f64;
        let lambda = tau.cosh();
        let (mut re, mut im) = (0.0, 0.0);
        for src in &sources {
            let a = src.flux_m3_s / (2.0 * u) * (k0 * lambda * lambda * src.position_m[2]).exp();
            let phase = k0 * lambda * src.position_m[0];
            re += a * phase.cos();
            im += a * phase.sin();
        }
        michell += lambda * lambda * (re * re + im * im) * tau_max / steps as f64;
    }
    michell *= 4.0 * rho * g * g / (PI * u * u);
    println!(
        "Wigley hull, Fr 0.3: Lagally {lagally:.5e} N, Michell {michell:.5e} N ({} θ nodes)",
        waves.quadrature_nodes()
    );
    assert!(lagally > 0.0, "the waves must resist the ship: {lagally}");
    assert!(
        (lagally / michell - 1.0).abs() < 0.01,
        "{lagally} vs {michell}"
    );
}
