//! A tap: one recorded channel, its subscriber and how its messages are written — exactly, as a
//! Foxglove 3D view, or both (two MCAP channels).

use brash_launch::{ChannelPlan, RecordMode};
use brash_recording::RecordingWriter;
use brash_recording::views::{
    self, HOT_SPOT_VIEW, HULL_MESH_VIEW, HULL_POSE_VIEW, ICE_VIEW, PANEL_LOAD_VIEW, ViewKind,
    ViewMemory,
};
use brash_runtime::{Input, NodeContext};
use brash_schemas::messages as m;
use brash_schemas::messages::{
    HotSpotSite, HotSpotStress, HullPose, HullTriangle, PanelIceLoad, ParticleState,
};
use brash_schemas::{Message, MessageHeader, envelope, with_message_type};

use crate::RecorderError;

/// One recorded channel.
pub(crate) trait Tap {
    /// Writes every message waiting; returns the (step, time) of the newest one, if any.
    fn drain(
        &mut self,
        writer: &mut RecordingWriter,
        memory: &mut ViewMemory,
    ) -> Result<Option<(u64, f64)>, RecorderError>;
    /// True once its stream has ended.
    fn is_finished(&self) -> bool;
    /// True for the channels other views draw on (the hull, the hot spots' sites): drained first.
    fn feeds_views(&self) -> bool;
}

/// How one message becomes a view message: `None` when it cannot be drawn yet (a load before
/// the hull is known).
type ViewEncoder<T> = fn(&MessageHeader, &[T], &ChannelPlan, &ViewMemory, u64) -> Option<Vec<u8>>;

/// What a message of the channel tells the other views.
type Remember<T> = fn(&mut ViewMemory, &[T]);

struct ChannelTap<T: Message> {
    input: Input<T>,
    plan: ChannelPlan,
    /// The exact record: MCAP channel, every how many.
    exact: Option<(u16, u64)>,
    /// The view: MCAP channel, every how many, how.
    view: Option<(u16, u64, ViewEncoder<T>)>,
    remember: Option<Remember<T>>,
    seen: u64,
}

impl<T: Message> Tap for ChannelTap<T> {
    fn drain(
        &mut self,
        writer: &mut RecordingWriter,
        memory: &mut ViewMemory,
    ) -> Result<Option<(u64, f64)>, RecorderError> {
        let mut newest = None;
        while let Some(msg) = self.input.try_recv()? {
            if msg.is_end_of_stream() {
                continue;
            }
            let header = *msg.header();
            let n = self.seen;
            self.seen += 1;
            if let Some(remember) = self.remember {
                remember(memory, msg.items());
            }
            if let Some((id, every)) = self.exact
                && n.is_multiple_of(every)
            {
                let data =
                    envelope::encode(&header, msg.items()).map_err(|e| RecorderError::Encode {
                        channel: self.input.channel().to_string(),
                        step: header.step,
                        message: e.to_string(),
                    })?;
                writer.write(id, &header, &data)?;
            }
            if let Some((id, every, encode)) = self.view
                && n.is_multiple_of(every)
                && let Some(data) = encode(&header, msg.items(), &self.plan, memory, n)
            {
                writer.write(id, &header, &data)?;
            }
            newest = Some((header.step, header.sim_time_s));
        }
        Ok(newest)
    }

    fn is_finished(&self) -> bool {
        self.input.is_finished()
    }

    fn feeds_views(&self) -> bool {
        self.remember.is_some()
    }
}

/// What the recorder draws of a message type: its 3D view (Foxglove topic, schema, encoder) and
/// what it tells other views. Implemented for every message type (`with_message_type!` needs
/// it), most with neither.
trait Viewed: Message {
    /// The view of this type, if any.
    fn view() -> Option<(ViewKind, &'static str, ViewEncoder<Self>)> {
        None
    }
    /// What a message tells the other views, if anything.
    fn remember() -> Option<Remember<Self>> {
        None
    }
}

impl Viewed for ParticleState {
    fn view() -> Option<(ViewKind, &'static str, ViewEncoder<Self>)> {
        Some((
            ICE_VIEW,
            views::SCENE_UPDATE_SCHEMA,
            |h, items, plan, memory, _| {
                Some(views::ice_scene(
                    h,
                    items,
                    plan.record.view_max_objects as usize,
                    memory.ice_thickness_m,
                ))
            },
        ))
    }
}

impl Viewed for HullTriangle {
    fn view() -> Option<(ViewKind, &'static str, ViewEncoder<Self>)> {
        Some((
            HULL_MESH_VIEW,
            views::SCENE_UPDATE_SCHEMA,
            |h, items, _, _, part| Some(views::hull_scene(h, items, part)),
        ))
    }
    fn remember() -> Option<Remember<Self>> {
        Some(|m, items| m.add_hull(items))
    }
}

impl Viewed for HullPose {
    fn view() -> Option<(ViewKind, &'static str, ViewEncoder<Self>)> {
        Some((
            HULL_POSE_VIEW,
            views::FRAME_TRANSFORM_SCHEMA,
            |h, items, _, _, _| items.first().map(|p| views::hull_transform(h, p)),
        ))
    }
}

impl Viewed for PanelIceLoad {
    fn view() -> Option<(ViewKind, &'static str, ViewEncoder<Self>)> {
        Some((
            PANEL_LOAD_VIEW,
            views::SCENE_UPDATE_SCHEMA,
            |h, items, _, memory, _| views::panel_load_scene(h, items, memory),
        ))
    }
}

impl Viewed for HotSpotStress {
    fn view() -> Option<(ViewKind, &'static str, ViewEncoder<Self>)> {
        Some((
            HOT_SPOT_VIEW,
            views::SCENE_UPDATE_SCHEMA,
            |h, items, _, memory, _| views::hot_spot_scene(h, items, memory),
        ))
    }
}

impl Viewed for HotSpotSite {
    fn remember() -> Option<Remember<Self>> {
        Some(|m, items| m.sites = items.to_vec())
    }
}

impl Viewed for m::FlowFieldNode {}
impl Viewed for m::HydroForce {}
impl Viewed for m::HullPanelLoad {}
impl Viewed for m::IceLoad {}
impl Viewed for m::DamageSummary {}
impl Viewed for m::DemEnergy {}
impl Viewed for m::DemStageTimes {}
impl Viewed for m::RunControl {}
impl Viewed for m::NodeStatus {}

fn open<T: Viewed>(
    ctx: &NodeContext,
    channel: &ChannelPlan,
    writer: &mut RecordingWriter,
) -> Result<Box<dyn Tap>, RecorderError> {
    let record = channel.record;
    let exact = if record.keeps_exact() {
        let id = writer.add_exact_channel(&channel.name, channel.message, record.decimate)?;
        Some((id, record.decimate as u64))
    } else {
        None
    };
    let view = match record.view_every() {
        Some(every) => {
            let (kind, schema, encode) = T::view().ok_or_else(|| RecorderError::Encode {
                channel: channel.name.clone(),
                step: 0,
                message: format!("no 3D view of {}", channel.message),
            })?;
            let id = writer.add_view_channel(
                kind.topic,
                kind.schema_name,
                schema,
                &channel.name,
                every,
            )?;
            Some((id, every as u64, encode))
        }
        None => None,
    };
    Ok(Box::new(ChannelTap::<T> {
        input: ctx.input::<T>(&channel.name)?,
        plan: channel.clone(),
        exact,
        view,
        remember: T::remember(),
        seen: 0,
    }))
}

/// Opens the tap of a recorded channel and adds its MCAP channel(s).
pub(crate) fn open_tap(
    ctx: &NodeContext,
    channel: &ChannelPlan,
    writer: &mut RecordingWriter,
) -> Result<Box<dyn Tap>, RecorderError> {
    debug_assert!(
        channel.record.mode != RecordMode::Off,
        "only recorded channels get a tap"
    );
    with_message_type!(channel.message, T => open::<T>(ctx, channel, writer))
}
