//! The steady potential flow around a body by the Hess–Smith source panel method: a source
//! density on every panel, chosen so that the normal velocity vanishes at every panel centroid,
//! solved once (dense LU with partial pivoting, faer). With `mirror_z` the body is a double
//! body: every panel has an image in z = 0, so the plane z = 0 is a wall — the free surface at
//! low Froude number (its waves are added separately, [`crate::waves`]).

use faer::Mat;
use faer::linalg::solvers::Solve;
use rayon::prelude::*;

use crate::panel::{SourcePanel, dot};

/// A body surface of source panels.
#[derive(Debug, Clone)]
pub struct PanelBody {
    /// The panels, outward normals.
    pub panels: Vec<SourcePanel>,
    /// Double body: each panel also has its image in z = 0.
    pub mirror_z: bool,
}

/// What a panel solution cannot be.
#[derive(Debug, Clone, thiserror::Error)]
pub enum FlowError {
    /// A body without panels.
    #[error("the body has no panels")]
    Empty,
    /// A panel of a double body above z = 0.
    #[error(
        "panel {panel}: its centroid is above z = 0 (z = {z_m} m); a double body has only the part below the surface"
    )]
    AboveSurface {
        /// Panel index.
        panel: usize,
        /// Centroid height, m.
        z_m: f64,
    },
    /// The solve gave non-finite strengths.
    #[error(
        "the panel equations are singular (non-finite source strengths): check for repeated or inward-facing panels"
    )]
    Singular,
}

/// The image of a panel in z = 0.
fn image(p: &SourcePanel) -> SourcePanel {
    let mut corners = p.corners_m();
    corners.reverse();
    for c in &mut corners {
        c[2] = -c[2];
    }
    SourcePanel::from_polygon(&corners).expect("an image of a valid panel is valid")
}

/// A solved potential flow: the body, the onset stream and the panels' source densities.
#[derive(Debug, Clone)]
pub struct PotentialFlow {
    body: PanelBody,
    images: Vec<SourcePanel>,
    /// Velocity of the water far from the body, in the body's frame, m/s.
    pub stream_m_s: [f64; 3],
    /// Source density of each panel, m/s.
    pub strength_m_s: Vec<f64>,
}

impl PotentialFlow {
    /// Solves for the source densities: Σ_j σ_j n_i·V_ij = −n_i·U at every centroid i, with
    /// V_ii·n_i = ½ (the panel's own face).
    pub fn solve(body: PanelBody, stream_m_s: [f64; 3]) -> Result<PotentialFlow, FlowError> {
        let n = body.panels.len();
        if n == 0 {
            return Err(FlowError::Empty);
        }
        if body.mirror_z
            && let Some((panel, p)) = body
                .panels
                .iter()
                .enumerate()
                .find(|(_, p)| p.centroid_m[2] > 1e-9)
        {
            return Err(FlowError::AboveSurface {
                panel,
                z_m: p.centroid_m[2],
            });
        }
        let images: Vec<SourcePanel> = if body.mirror_z {
            body.panels.iter().map(image).collect()
        } else {
            Vec::new()
        };
        // Rows in parallel (each entry depends on nothing else: the same bits for any number
        // of threads).
        let rows: Vec<Vec<f64>> = (0..n)
            .into_par_iter()
            .map(|i| {
                let pi = &body.panels[i];
                (0..n)
                    .map(|j| {
                        let mut v = if i == j {
                            pi.self_velocity()
                        } else {
                            body.panels[j].velocity(pi.centroid_m)
                        };
                        if let Some(img) = images.get(j) {
                            let w = img.velocity(pi.centroid_m);
                            v = [v[0] + w[0], v[1] + w[1], v[2] + w[2]];
                        }
                        dot(v, pi.normal)
                    })
                    .collect()
            })
            .collect();
        let a = Mat::from_fn(n, n, |i, j| rows[i][j]);
        let mut rhs = Mat::from_fn(n, 1, |i, _| -dot(stream_m_s, body.panels[i].normal));
        a.partial_piv_lu().solve_in_place(rhs.as_mut());
        let strength: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
        if strength.iter().any(|s| !s.is_finite()) {
            return Err(FlowError::Singular);
        }
        Ok(PotentialFlow {
            body,
            images,
            stream_m_s,
            strength_m_s: strength,
        })
    }

    /// The body.
    pub fn body(&self) -> &PanelBody {
        &self.body
    }

    /// The panels and their images (if any), each with its density.
    fn sources(&self) -> impl Iterator<Item = (&SourcePanel, f64)> {
        self.body
            .panels
            .iter()
            .zip(&self.strength_m_s)
            .map(|(p, &s)| (p, s))
            .chain(
                self.images
                    .iter()
                    .zip(&self.strength_m_s)
                    .map(|(p, &s)| (p, s)),
            )
    }

    /// The point sources the panels make up: centroid, volume flux σA (m³/s) and the panel's
    /// extent along x (m), real panels only (for the wave-making of a double body,
    /// [`crate::waves`]).
    pub fn point_sources(&self) -> Vec<([f64; 3], f64, f64)> {
        self.body
            .panels
            .iter()
            .zip(&self.strength_m_s)
            .map(|(p, &s)| {
                let xs = p.corners_m().iter().map(|c| c[0]).collect::<Vec<_>>();
                let extent = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                    - xs.iter().cloned().fold(f64::INFINITY, f64::min);
                (p.centroid_m, s * p.area_m2, extent)
            })
            .collect()
    }

    /// Water velocity at `p_m` (body frame): the stream plus the panels', m/s.
    pub fn velocity(&self, p_m: [f64; 3]) -> [f64; 3] {
        let mut v = self.stream_m_s;
        for (panel, s) in self.sources() {
            let w = panel.velocity(p_m);
            for k in 0..3 {
                v[k] += s * w[k];
            }
        }
        v
    }

    /// Velocity and velocity gradient ∂u_i/∂x_j at `p_m`.
    pub fn velocity_and_gradient(&self, p_m: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        let mut v = self.stream_m_s;
        let mut g = [[0.0; 3]; 3];
        for (panel, s) in self.sources() {
            let (w, dw) = panel.velocity_and_gradient(p_m);
            for i in 0..3 {
                v[i] += s * w[i];
                for j in 0..3 {
                    g[i][j] += s * dw[i][j];
                }
            }
        }
        (v, g)
    }

    /// Velocity on the body at panel `i`'s centroid (its own face, outside), m/s.
    pub fn surface_velocity(&self, i: usize) -> [f64; 3] {
        let c = self.body.panels[i].centroid_m;
        let mut v = self.stream_m_s;
        for (j, (panel, s)) in self.sources().enumerate() {
            let w = if j == i {
                panel.self_velocity()
            } else {
                panel.velocity(c)
            };
            for k in 0..3 {
                v[k] += s * w[k];
            }
        }
        v
    }
}
