//! Foxglove 3D views of brash channels, as `foxglove.SceneUpdate` (the ice pieces, the hull, the
//! bow panels' loads, the hot spots) and `foxglove.FrameTransform` (the hull pose).
//!
//! The types mirror the Foxglove schemas field for field, and the channels are recorded with
//! Foxglove's own published JSON Schemas (`foxglove-schemas/`, from the `@foxglove/schemas`
//! package, MIT; a test validates every view against them), so Foxglove's 3D panel shows them
//! without plugins. Frames: `world` (fixed) and `hull` (moves with the ship).
//!
//! Scales, stated in each entity's metadata: a load arrow is 5 % of the hull's length per decade
//! of kN (log scale: 1 kN to 1 MN all visible); a loaded panel is coloured from yellow (1 kPa)
//! to red (10 MPa) by its mean pressure, log scale; a hot spot from blue (−235 MPa) through
//! white to red (+235 MPa, mild steel's yield) by its stress, with its value as a label.

use std::collections::BTreeMap;

use brash_schemas::MessageHeader;
use brash_schemas::messages::{
    HotSpotSite, HotSpotStress, HullPose, HullTriangle, PanelIceLoad, ParticleState, plate_counts,
};
use schemas_json::*;

/// Frame of the world.
pub const WORLD_FRAME: &str = "world";
/// Frame of the hull.
pub const HULL_FRAME: &str = "hull";

/// A view kind: the Foxglove topic, schema name and JSON Schema it is recorded with.
#[derive(Debug, Clone, Copy)]
pub struct ViewKind {
    /// MCAP topic.
    pub topic: &'static str,
    /// Foxglove schema name.
    pub schema_name: &'static str,
}

/// The view of particle states.
pub const ICE_VIEW: ViewKind = ViewKind {
    topic: "/view/ice",
    schema_name: "foxglove.SceneUpdate",
};
/// The view of the hull mesh.
pub const HULL_MESH_VIEW: ViewKind = ViewKind {
    topic: "/view/hull_mesh",
    schema_name: "foxglove.SceneUpdate",
};
/// The view of the hull pose.
pub const HULL_POSE_VIEW: ViewKind = ViewKind {
    topic: "/tf",
    schema_name: "foxglove.FrameTransform",
};
/// The view of the bow panels' ice loads.
pub const PANEL_LOAD_VIEW: ViewKind = ViewKind {
    topic: "/view/ice_load_panels",
    schema_name: "foxglove.SceneUpdate",
};
/// The view of the hot-spot stresses.
pub const HOT_SPOT_VIEW: ViewKind = ViewKind {
    topic: "/view/hot_spot_stress",
    schema_name: "foxglove.SceneUpdate",
};

/// Foxglove's published JSON Schema of `foxglove.SceneUpdate` (`@foxglove/schemas` 2.1.0).
pub const SCENE_UPDATE_SCHEMA: &str = include_str!("../foxglove-schemas/foxglove.SceneUpdate.json");
/// Foxglove's published JSON Schema of `foxglove.FrameTransform` (`@foxglove/schemas` 2.1.0).
pub const FRAME_TRANSFORM_SCHEMA: &str =
    include_str!("../foxglove-schemas/foxglove.FrameTransform.json");

/// JSON Schema of `foxglove.SceneUpdate`: Foxglove's own.
pub fn scene_update_schema() -> String {
    SCENE_UPDATE_SCHEMA.to_string()
}

/// JSON Schema of `foxglove.FrameTransform`: Foxglove's own.
pub fn frame_transform_schema() -> String {
    FRAME_TRANSFORM_SCHEMA.to_string()
}

/// What the views of one channel need to know from others: the hull (for the panels' places)
/// and the hot spots' sites, each recorded once at the start of a run.
#[derive(Debug, Clone, Default)]
pub struct ViewMemory {
    /// The hull's triangles, hull frame.
    pub hull: Vec<HullTriangle>,
    /// Centroid of each panel's triangles, hull frame, m.
    pub panel_centroids: BTreeMap<u32, [f64; 3]>,
    /// Where the hot spots are.
    pub sites: Vec<HotSpotSite>,
    /// Ice thickness, m (the run's scene), for plates drawn as boxes.
    pub ice_thickness_m: Option<f64>,
    /// Hull length, m (the run's scene; 10 m without one): the scale of arrows and markers.
    pub hull_length_m: f64,
}

impl ViewMemory {
    /// Memory for a run with (or without) a scene.
    pub fn new(ice_thickness_m: Option<f64>, hull_length_m: Option<f64>) -> ViewMemory {
        ViewMemory {
            ice_thickness_m,
            hull_length_m: hull_length_m.unwrap_or(10.0),
            ..Default::default()
        }
    }

    /// Takes in hull triangles (the hull may come in several messages).
    pub fn add_hull(&mut self, triangles: &[HullTriangle]) {
        self.hull.extend_from_slice(triangles);
        let mut sums: BTreeMap<u32, ([f64; 3], f64)> = BTreeMap::new();
        for t in &self.hull {
            let e = sums.entry(t.panel_id).or_default();
            for v in t.vertices_m {
                for (sum, x) in e.0.iter_mut().zip(v) {
                    *sum += x;
                }
                e.1 += 1.0;
            }
        }
        self.panel_centroids = sums
            .into_iter()
            .map(|(id, (s, n))| (id, [s[0] / n, s[1] / n, s[2] / n]))
            .collect();
    }
}

fn time_of(header: &MessageHeader) -> Time {
    let ns = crate::sim_time_ns(header.sim_time_s);
    Time {
        sec: (ns / 1_000_000_000) as u32,
        nsec: (ns % 1_000_000_000) as u32,
    }
}

fn quaternion(wxyz: [f64; 4]) -> Quaternion {
    Quaternion {
        x: wxyz[1],
        y: wxyz[2],
        z: wxyz[3],
        w: wxyz[0],
    }
}

fn vector(v: [f64; 3]) -> Vector3 {
    Vector3 {
        x: v[0],
        y: v[1],
        z: v[2],
    }
}

/// The ice pieces: plates as boxes of their extent and thickness (when the ice thickness is
/// known), other pieces as spheres of their equivalent radius; at most `max_objects` of them
/// (evenly spaced through the message when there are more).
pub fn ice_scene(
    header: &MessageHeader,
    states: &[ParticleState],
    max_objects: usize,
    ice_thickness_m: Option<f64>,
) -> Vec<u8> {
    let stride = states.len().div_ceil(max_objects.max(1)).max(1);
    let ice = Color {
        r: 0.85,
        g: 0.93,
        b: 1.0,
        a: 1.0,
    };
    let mut entity = SceneEntity::new(time_of(header), WORLD_FRAME, "ice");
    for s in states.iter().step_by(stride) {
        let pose = Pose {
            position: vector(s.position_m),
            orientation: quaternion(s.orientation_wxyz),
        };
        match (plate_counts(s.shape_id), ice_thickness_m) {
            (Some((nx, ny)), Some(h)) => {
                // nx × ny spheres of radius h/2, one radius apart: (n + 1)·r along each side.
                let r = 0.5 * h;
                entity.cubes.push(CubePrimitive {
                    pose,
                    size: Vector3 {
                        x: (nx + 1) as f64 * r,
                        y: (ny + 1) as f64 * r,
                        z: h,
                    },
                    color: ice,
                });
            }
            _ => {
                let d = 2.0 * s.equivalent_radius_m;
                entity.spheres.push(SpherePrimitive {
                    pose,
                    size: Vector3 { x: d, y: d, z: d },
                    color: ice,
                });
            }
        }
    }
    to_json(entity)
}

fn to_json(entity: SceneEntity) -> Vec<u8> {
    serde_json::to_vec(&SceneUpdate {
        deletions: vec![],
        entities: vec![entity],
    })
    .expect("serializes")
}

/// The rotation taking +x onto the direction of `d` (nonzero).
fn rotation_from_x(d: [f64; 3]) -> Quaternion {
    let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let u = [d[0] / n, d[1] / n, d[2] / n];
    if u[0] < -1.0 + 1e-12 {
        return Quaternion {
            x: 0.0,
            y: 0.0,
            z: 1.0,
            w: 0.0,
        };
    }
    // q = (1 + x·u, x × u), normalised.
    let (w, x, y, z) = (1.0 + u[0], 0.0, -u[2], u[1]);
    let m = (w * w + x * x + y * y + z * z).sqrt();
    Quaternion {
        x: x / m,
        y: y / m,
        z: z / m,
        w: w / m,
    }
}

/// Yellow (0) to red (1).
fn heat(t: f64) -> Color {
    let t = t.clamp(0.0, 1.0);
    Color {
        r: 1.0,
        g: 0.9 * (1.0 - t),
        b: 0.1 * (1.0 - t),
        a: 0.9,
    }
}

/// Blue (−1) through white (0) to red (+1).
fn diverging(t: f64) -> Color {
    let t = t.clamp(-1.0, 1.0);
    let (r, g, b) = if t >= 0.0 {
        (1.0, 1.0 - t, 1.0 - t)
    } else {
        (1.0 + t, 1.0 + t, 1.0)
    };
    Color { r, g, b, a: 1.0 }
}

fn note(key: &str, value: &str) -> KeyValuePair {
    KeyValuePair {
        key: key.into(),
        value: value.into(),
    }
}

/// The bow panels' loads: an arrow onto each loaded panel along its force, 5 % of the hull's
/// length per decade of kN, and the panel's triangles coloured by its mean pressure. `None`
/// until the hull is known (its panels are where the arrows go).
pub fn panel_load_scene(
    header: &MessageHeader,
    loads: &[PanelIceLoad],
    memory: &ViewMemory,
) -> Option<Vec<u8>> {
    if memory.panel_centroids.is_empty() {
        return None;
    }
    let mut entity = SceneEntity::new(time_of(header), HULL_FRAME, "bow_loads");
    entity.metadata = vec![
        note(
            "arrow length",
            "5 % of the hull length per decade of kN: L/20 · log10(1 + |F| / 1 kN)",
        ),
        note(
            "panel colour",
            "mean pressure, yellow 1 kPa to red 10 MPa, log scale",
        ),
    ];
    let per_decade = 0.05 * memory.hull_length_m;
    for l in loads {
        let f = l.force_n;
        let magnitude = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        let Some(&c) = memory.panel_centroids.get(&l.panel_id) else {
            continue;
        };
        if !(magnitude > 0.0 && magnitude.is_finite()) {
            continue;
        }
        let length = per_decade * (1.0 + magnitude / 1e3).log10();
        let head = (0.25 * length).min(0.02 * memory.hull_length_m);
        let u = [f[0] / magnitude, f[1] / magnitude, f[2] / magnitude];
        // The tip on the panel: the ice pushes the hull.
        let tail = [
            c[0] - u[0] * (length + head),
            c[1] - u[1] * (length + head),
            c[2] - u[2] * (length + head),
        ];
        entity.arrows.push(ArrowPrimitive {
            pose: Pose {
                position: vector(tail),
                orientation: rotation_from_x(f),
            },
            shaft_length: length,
            shaft_diameter: 0.004 * memory.hull_length_m,
            head_length: head,
            head_diameter: 0.012 * memory.hull_length_m,
            color: Color {
                r: 0.1,
                g: 0.35,
                b: 0.9,
                a: 1.0,
            },
        });
        if l.pressure_pa > 0.0 && l.pressure_pa.is_finite() {
            let points: Vec<Vector3> = memory
                .hull
                .iter()
                .filter(|t| t.panel_id == l.panel_id)
                .flat_map(|t| t.vertices_m.iter().map(|&v| vector(v)))
                .collect();
            entity.triangles.push(TriangleListPrimitive {
                pose: Pose::identity(),
                points,
                color: heat((l.pressure_pa / 1e3).log10() / 4.0),
                colors: vec![],
                indices: vec![],
            });
        }
    }
    Some(to_json(entity))
}

/// The hot spots: a marker at each weld toe coloured by its stress (blue −235 MPa, white 0,
/// red +235 MPa) and labelled with it. `None` until the sites are known.
pub fn hot_spot_scene(
    header: &MessageHeader,
    stresses: &[HotSpotStress],
    memory: &ViewMemory,
) -> Option<Vec<u8>> {
    if memory.sites.is_empty() {
        return None;
    }
    let mut entity = SceneEntity::new(time_of(header), HULL_FRAME, "hot_spots");
    entity.metadata = vec![note(
        "marker colour",
        "hot-spot stress, blue -235 MPa, white 0, red +235 MPa",
    )];
    let d = 0.02 * memory.hull_length_m;
    for st in stresses {
        let Some(site) = memory
            .sites
            .iter()
            .find(|s| s.hot_spot_id == st.hot_spot_id)
        else {
            continue;
        };
        let pose = Pose {
            position: vector(site.position_m),
            orientation: Pose::identity().orientation,
        };
        entity.spheres.push(SpherePrimitive {
            pose,
            size: Vector3 { x: d, y: d, z: d },
            color: diverging(st.stress_pa / 235e6),
        });
        let mut above = site.position_m;
        above[2] += 1.5 * d;
        entity.texts.push(TextPrimitive {
            pose: Pose {
                position: vector(above),
                orientation: Pose::identity().orientation,
            },
            billboard: true,
            font_size: 14.0,
            scale_invariant: true,
            color: Color {
                r: 1.0,
                g: 1.0,
                b: 1.0,
                a: 1.0,
            },
            text: format!("HS{} {:.1} MPa", st.hot_spot_id, st.stress_pa * 1e-6),
        });
    }
    Some(to_json(entity))
}

/// The hull mesh (this message's part of it, entity `hull/PART`) as one triangle list in the
/// hull frame.
pub fn hull_scene(header: &MessageHeader, triangles: &[HullTriangle], part: u64) -> Vec<u8> {
    let points = triangles
        .iter()
        .flat_map(|t| t.vertices_m.iter().map(|&v| vector(v)))
        .collect();
    let triangle_list = TriangleListPrimitive {
        pose: Pose::identity(),
        points,
        color: Color {
            r: 0.55,
            g: 0.12,
            b: 0.1,
            a: 1.0,
        },
        colors: vec![],
        indices: vec![],
    };
    let entity = SceneEntity {
        triangles: vec![triangle_list],
        ..SceneEntity::new(time_of(header), HULL_FRAME, &format!("hull/{part}"))
    };
    serde_json::to_vec(&SceneUpdate {
        deletions: vec![],
        entities: vec![entity],
    })
    .expect("serializes")
}

/// The hull pose as the transform world → hull.
pub fn hull_transform(header: &MessageHeader, pose: &HullPose) -> Vec<u8> {
    serde_json::to_vec(&FrameTransform {
        timestamp: time_of(header),
        parent_frame_id: WORLD_FRAME.into(),
        child_frame_id: HULL_FRAME.into(),
        translation: vector(pose.position_m),
        rotation: quaternion(pose.orientation_wxyz),
    })
    .expect("serializes")
}

/// Serde mirrors of the Foxglove schemas used.
#[allow(missing_docs)]
pub mod schemas_json {
    use schemars::JsonSchema;
    use serde::{Deserialize, Serialize};

    #[derive(Debug, Clone, Copy, Serialize, Deserialize, JsonSchema)]
    pub struct Time {
        pub sec: u32,
        pub nsec: u32,
    }
    #[derive(Debug, Clone, Copy, Serialize, Deserialize, JsonSchema)]
    pub struct Vector3 {
        pub x: f64,
        pub y: f64,
        pub z: f64,
    }
    #[derive(Debug, Clone, Copy, Serialize, Deserialize, JsonSchema)]
    pub struct Quaternion {
        pub x: f64,
        pub y: f64,
        pub z: f64,
        pub w: f64,
    }
    #[derive(Debug, Clone, Copy, Serialize, Deserialize, JsonSchema)]
    pub struct Pose {
        pub position: Vector3,
        pub orientation: Quaternion,
    }
    impl Pose {
        pub fn identity() -> Pose {
            Pose {
                position: Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                },
                orientation: Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                },
            }
        }
    }
    #[derive(Debug, Clone, Copy, Serialize, Deserialize, JsonSchema)]
    pub struct Color {
        pub r: f64,
        pub g: f64,
        pub b: f64,
        pub a: f64,
    }
    #[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
    pub struct SpherePrimitive {
        pub pose: Pose,
        pub size: Vector3,
        pub color: Color,
    }
    #[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
    pub struct CubePrimitive {
        pub pose: Pose,
        pub size: Vector3,
        pub color: Color,
    }
    #[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
    pub struct ArrowPrimitive {
        pub pose: Pose,
        pub shaft_length: f64,
        pub shaft_diameter: f64,
        pub head_length: f64,
        pub head_diameter: f64,
        pub color: Color,
    }
    #[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
    pub struct TextPrimitive {
        pub pose: Pose,
        pub billboard: bool,
        pub font_size: f64,
        pub scale_invariant: bool,
        pub color: Color,
        pub text: String,
    }
    #[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
    pub struct TriangleListPrimitive {
        pub pose: Pose,
        pub points: Vec<Vector3>,
        pub color: Color,
        pub colors: Vec<Color>,
        pub indices: Vec<u32>,
    }
    #[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
    pub struct KeyValuePair {
        pub key: String,
        pub value: String,
    }
    #[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
    pub struct SceneEntityDeletion {
        pub timestamp: Time,
        #[serde(rename = "type")]
        pub kind: u32,
        pub id: String,
    }
    /// Entity; `cylinders`, `lines` and `models` are always empty here.
    #[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
    pub struct SceneEntity {
        pub timestamp: Time,
        pub frame_id: String,
        pub id: String,
        pub lifetime: Time,
        pub frame_locked: bool,
        pub metadata: Vec<KeyValuePair>,
        pub arrows: Vec<ArrowPrimitive>,
        pub cubes: Vec<CubePrimitive>,
        pub spheres: Vec<SpherePrimitive>,
        pub cylinders: Vec<serde_json::Value>,
        pub lines: Vec<serde_json::Value>,
        pub triangles: Vec<TriangleListPrimitive>,
        pub texts: Vec<TextPrimitive>,
        pub models: Vec<serde_json::Value>,
    }
    impl SceneEntity {
        pub fn new(timestamp: Time, frame_id: &str, id: &str) -> SceneEntity {
            SceneEntity {
                timestamp,
                frame_id: frame_id.into(),
                id: id.into(),
                lifetime: Time { sec: 0, nsec: 0 },
                frame_locked: frame_id != super::WORLD_FRAME,
                metadata: vec![],
                arrows: vec![],
                cubes: vec![],
                spheres: vec![],
                cylinders: vec![],
                lines: vec![],
                triangles: vec![],
                texts: vec![],
                models: vec![],
            }
        }
    }
    #[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
    pub struct SceneUpdate {
        pub deletions: Vec<SceneEntityDeletion>,
        pub entities: Vec<SceneEntity>,
    }
    #[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
    pub struct FrameTransform {
        pub timestamp: Time,
        pub parent_frame_id: String,
        pub child_frame_id: String,
        pub translation: Vector3,
        pub rotation: Quaternion,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Validates `message` against Foxglove's published JSON Schema `schema`, naming what fails.
    pub(crate) fn assert_valid(schema: &str, message: &[u8]) {
        let schema: serde_json::Value = serde_json::from_str(schema).unwrap();
        let message: serde_json::Value = serde_json::from_slice(message).unwrap();
        let validator = jsonschema::validator_for(&schema).unwrap();
        let errors: Vec<String> = validator
            .iter_errors(&message)
            .map(|e| format!("{} at {}", e, e.instance_path()))
            .collect();
        assert!(errors.is_empty(), "{errors:#?}");
    }

    fn memory() -> ViewMemory {
        let mut m = ViewMemory::new(Some(0.4), Some(12.0));
        m.add_hull(&[
            HullTriangle {
                panel_id: 3,
                reserved: 0,
                vertices_m: [[4.0, 1.0, 0.5], [4.5, 1.0, 0.5], [4.5, 1.0, 1.0]],
            },
            HullTriangle {
                panel_id: 3,
                reserved: 0,
                vertices_m: [[4.0, 1.0, 0.5], [4.5, 1.0, 1.0], [4.0, 1.0, 1.0]],
            },
        ]);
        m.sites = vec![HotSpotSite {
            hot_spot_id: 2,
            reserved: 0,
            position_m: [3.0, 1.2, 0.8],
            direction: [0.0, 0.0, 1.0],
        }];
        m
    }

    #[test]
    fn every_view_is_valid_against_foxgloves_own_schemas() {
        let header = MessageHeader {
            sim_time_s: 0.25,
            step: 5,
            ..Default::default()
        };
        let m = memory();
        let plate = ParticleState {
            shape_id: brash_schemas::messages::plate_shape_id(3, 2),
            equivalent_radius_m: 0.5,
            orientation_wxyz: [1.0, 0.0, 0.0, 0.0],
            ..Default::default()
        };
        let sphere = ParticleState {
            shape_id: brash_schemas::messages::SPHERE_SHAPE,
            ..plate
        };
        let ice = ice_scene(&header, &[plate, sphere], 10, m.ice_thickness_m);
        assert_valid(SCENE_UPDATE_SCHEMA, &ice);
        let v: serde_json::Value = serde_json::from_slice(&ice).unwrap();
        // The plate as a box of (n + 1)·r by (m + 1)·r by the thickness; the sphere as a sphere.
        assert_eq!(
            v["entities"][0]["cubes"][0]["size"],
            serde_json::json!({"x": 0.8, "y": 0.6000000000000001, "z": 0.4})
        );
        assert_eq!(v["entities"][0]["spheres"].as_array().unwrap().len(), 1);

        assert_valid(SCENE_UPDATE_SCHEMA, &hull_scene(&header, &m.hull, 0));
        assert_valid(
            FRAME_TRANSFORM_SCHEMA,
            &hull_transform(
                &header,
                &HullPose {
                    orientation_wxyz: [1.0, 0.0, 0.0, 0.0],
                    ..Default::default()
                },
            ),
        );
        let load = PanelIceLoad {
            panel_id: 3,
            force_n: [-2.0e4, -1.0e4, 0.0],
            pressure_pa: 1.0e5,
            ..Default::default()
        };
        let loads = panel_load_scene(&header, &[load], &m).unwrap();
        assert_valid(SCENE_UPDATE_SCHEMA, &loads);
        let v: serde_json::Value = serde_json::from_slice(&loads).unwrap();
        let arrow = &v["entities"][0]["arrows"][0];
        // 5 % of 12 m per decade of kN: |F| = 22.4 kN → 0.6 · log10(23.4) m.
        let expected = 0.6 * (1.0 + 22_360.679_774_997_9 / 1e3_f64).log10();
        assert!((arrow["shaft_length"].as_f64().unwrap() - expected).abs() < 1e-9);
        // The tip ends on the panel's centroid (4.25, 1, 0.75), the arrow along the force.
        let q = &arrow["pose"]["orientation"];
        let (w, z) = (q["w"].as_f64().unwrap(), q["z"].as_f64().unwrap());
        let angle = 2.0 * z.atan2(w);
        assert!(
            (angle.to_degrees().rem_euclid(360.0) - (180.0 + 26.565_051_177)).abs() < 1e-6,
            "{angle}"
        );
        // 100 kPa: two decades above 1 kPa of four: halfway from yellow to red.
        assert_eq!(v["entities"][0]["triangles"][0]["color"]["g"], 0.45);
        assert!(panel_load_scene(&header, &[load], &ViewMemory::default()).is_none());

        let stress = HotSpotStress {
            hot_spot_id: 2,
            flags: 0,
            stress_pa: -117.5e6,
        };
        let hs = hot_spot_scene(&header, &[stress], &m).unwrap();
        assert_valid(SCENE_UPDATE_SCHEMA, &hs);
        let v: serde_json::Value = serde_json::from_slice(&hs).unwrap();
        assert_eq!(v["entities"][0]["texts"][0]["text"], "HS2 -117.5 MPa");
        assert_eq!(
            v["entities"][0]["spheres"][0]["color"],
            serde_json::json!({"r": 0.5, "g": 0.5, "b": 1.0, "a": 1.0})
        );
    }

    #[test]
    fn a_view_that_breaks_foxgloves_schema_is_caught() {
        // The check can fail: a SceneUpdate whose entity lacks `frame_id`, and a bad quaternion type.
        let schema: serde_json::Value = serde_json::from_str(SCENE_UPDATE_SCHEMA).unwrap();
        let validator = jsonschema::validator_for(&schema).unwrap();
        let mut v: serde_json::Value =
            serde_json::from_slice(&hull_scene(&MessageHeader::default(), &memory().hull, 0))
                .unwrap();
        v["entities"][0].as_object_mut().unwrap().remove("frame_id");
        assert!(!validator.is_valid(&v));
        let mut w: serde_json::Value =
            serde_json::from_slice(&hull_scene(&MessageHeader::default(), &memory().hull, 0))
                .unwrap();
        w["entities"][0]["triangles"][0]["pose"]["orientation"]["w"] = "one".into();
        assert!(!validator.is_valid(&w));
    }

    #[test]
    fn ice_scene_is_decimated_to_the_object_limit() {
        let states = vec![
            ParticleState {
                equivalent_radius_m: 0.5,
                orientation_wxyz: [1.0, 0.0, 0.0, 0.0],
                ..Default::default()
            };
            1000
        ];
        let header = MessageHeader {
            sim_time_s: 1.5,
            ..Default::default()
        };
        let v: serde_json::Value =
            serde_json::from_slice(&ice_scene(&header, &states, 300, None)).unwrap();
        let spheres = v["entities"][0]["spheres"].as_array().unwrap();
        assert!(
            spheres.len() <= 300 && spheres.len() >= 250,
            "{}",
            spheres.len()
        );
        assert_eq!(spheres[0]["size"]["x"], 1.0);
        assert_eq!(v["entities"][0]["timestamp"]["sec"], 1);
        assert_eq!(v["entities"][0]["timestamp"]["nsec"], 500_000_000);
    }
}
