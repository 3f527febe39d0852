//! Foxglove 3D views of brash channels: the ice pieces and the hull as `foxglove.SceneUpdate`,
//! the hull pose as `foxglove.FrameTransform`.
//!
//! The types mirror the Foxglove schemas (the fields Foxglove reads, all present), so Foxglove's
//! 3D panel shows them without plugins. Frames: `world` (fixed) and `hull` (moves with the ship).

use brash_schemas::MessageHeader;
use brash_schemas::messages::{HullPose, HullTriangle, ParticleState};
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

/// JSON Schema of `foxglove.SceneUpdate` (the subset written here).
pub fn scene_update_schema() -> String {
    schema_of::<SceneUpdate>("foxglove.SceneUpdate")
}

/// JSON Schema of `foxglove.FrameTransform`.
pub fn frame_transform_schema() -> String {
    schema_of::<FrameTransform>("foxglove.FrameTransform")
}

fn schema_of<T: schemars::JsonSchema>(title: &str) -> String {
    let generator = schemars::generate::SchemaSettings::draft2020_12()
        .with(|s| s.inline_subschemas = true)
        .into_generator();
    let mut schema = generator.into_root_schema_for::<T>();
    schema.insert("title".into(), title.into());
    serde_json::to_string_pretty(&schema).expect("schema serializes")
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

/// The ice pieces as spheres of their equivalent radius; at most `max_objects` of them (evenly
/// spaced through the message when there are more).
pub fn ice_scene(header: &MessageHeader, states: &[ParticleState], max_objects: usize) -> Vec<u8> {
    let stride = states.len().div_ceil(max_objects.max(1)).max(1);
    let ice = Color {
        r: 0.85,
        g: 0.93,
        b: 1.0,
        a: 1.0,
    };
    let spheres = states
        .iter()
        .step_by(stride)
        .map(|s| {
            let d = 2.0 * s.equivalent_radius_m;
            SpherePrimitive {
                pose: Pose {
                    position: vector(s.position_m),
                    orientation: quaternion(s.orientation_wxyz),
                },
                size: Vector3 { x: d, y: d, z: d },
                color: ice,
            }
        })
        .collect();
    let entity = SceneEntity {
        spheres,
        ..SceneEntity::new(time_of(header), WORLD_FRAME, "ice")
    };
    serde_json::to_vec(&SceneUpdate {
        deletions: vec![],
        entities: vec![entity],
    })
    .expect("serializes")
}

/// The hull mesh as one triangle list in the hull frame.
pub fn hull_scene(header: &MessageHeader, triangles: &[HullTriangle]) -> Vec<u8> {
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
        ..SceneEntity::new(time_of(header), HULL_FRAME, "hull")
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
    /// Entity; `arrows`, `cubes`, `cylinders`, `lines`, `texts` and `models` are always empty here.
    #[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
    pub struct SceneEntity {
        pub timestamp: Time,
        pub frame_id: String,
        pub id: String,
        pub lifetime: Time,
        pub frame_locked: bool,
        pub metadata: Vec<KeyValuePair>,
        pub arrows: Vec<serde_json::Value>,
        pub cubes: Vec<serde_json::Value>,
        pub spheres: Vec<SpherePrimitive>,
        pub cylinders: Vec<serde_json::Value>,
        pub lines: Vec<serde_json::Value>,
        pub triangles: Vec<TriangleListPrimitive>,
        pub texts: Vec<serde_json::Value>,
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
            serde_json::from_slice(&ice_scene(&header, &states, 300)).unwrap();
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
