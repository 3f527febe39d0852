//! A tap: one recorded channel, its subscriber and how its messages are written.

use brash_launch::{ChannelPlan, RecordMode};
use brash_recording::RecordingWriter;
use brash_recording::views::{self, HULL_MESH_VIEW, HULL_POSE_VIEW, ICE_VIEW};
use brash_runtime::{Input, NodeContext};
use brash_schemas::messages::{HullPose, HullTriangle, ParticleState};
use brash_schemas::{Message, MessageHeader, MessageType, envelope, with_message_type};

use crate::RecorderError;

/// One recorded channel.
pub(crate) trait Tap {
    /// Writes every message waiting; returns the (step, time) of the newest one, if any.
    fn drain(&mut self, writer: &mut RecordingWriter) -> Result<Option<(u64, f64)>, RecorderError>;
    /// True once its stream has ended.
    fn is_finished(&self) -> bool;
}

/// How one message becomes a recorded message.
type Encoder<T> = fn(&MessageHeader, &[T], usize) -> Result<Vec<u8>, String>;

struct ChannelTap<T: Message> {
    input: Input<T>,
    mcap_channel: u16,
    decimate: u64,
    max_objects: usize,
    seen: u64,
    encode: Encoder<T>,
}

impl<T: Message> Tap for ChannelTap<T> {
    fn drain(&mut self, writer: &mut RecordingWriter) -> Result<Option<(u64, f64)>, RecorderError> {
        let mut newest = None;
        while let Some(msg) = self.input.try_recv()? {
            if msg.is_end_of_stream() {
                continue;
            }
            let header = *msg.header();
            let keep = self.seen.is_multiple_of(self.decimate);
            self.seen += 1;
            if keep {
                let data =
                    (self.encode)(&header, msg.items(), self.max_objects).map_err(|message| {
                        RecorderError::Encode {
                            channel: self.input.channel().to_string(),
                            step: header.step,
                            message,
                        }
                    })?;
                writer.write(self.mcap_channel, &header, &data)?;
            }
            newest = Some((header.step, header.sim_time_s));
        }
        Ok(newest)
    }

    fn is_finished(&self) -> bool {
        self.input.is_finished()
    }
}

fn exact<T: Message>(header: &MessageHeader, items: &[T], _: usize) -> Result<Vec<u8>, String> {
    envelope::encode(header, items).map_err(|e| e.to_string())
}

fn boxed<T: Message>(
    ctx: &NodeContext,
    channel: &ChannelPlan,
    mcap_channel: u16,
    encode: Encoder<T>,
) -> Result<Box<dyn Tap>, RecorderError> {
    Ok(Box::new(ChannelTap {
        input: ctx.input::<T>(&channel.name)?,
        mcap_channel,
        decimate: channel.record.decimate as u64,
        max_objects: channel.record.view_max_objects as usize,
        seen: 0,
        encode,
    }))
}

/// Opens the tap of a recorded channel and adds its MCAP channel.
pub(crate) fn open_tap(
    ctx: &NodeContext,
    channel: &ChannelPlan,
    writer: &mut RecordingWriter,
) -> Result<Box<dyn Tap>, RecorderError> {
    let decimate = channel.record.decimate;
    match channel.record.mode {
        RecordMode::Exact => {
            let id = writer.add_exact_channel(&channel.name, channel.message, decimate)?;
            with_message_type!(channel.message, T => boxed::<T>(ctx, channel, id, exact::<T>))
        }
        RecordMode::View => match channel.message {
            MessageType::ParticleState => {
                let id = view_channel(writer, ICE_VIEW, &views::scene_update_schema(), channel)?;
                boxed::<ParticleState>(ctx, channel, id, |h, items, max| {
                    Ok(views::ice_scene(h, items, max))
                })
            }
            MessageType::HullTriangle => {
                let id = view_channel(
                    writer,
                    HULL_MESH_VIEW,
                    &views::scene_update_schema(),
                    channel,
                )?;
                boxed::<HullTriangle>(ctx, channel, id, |h, items, _| {
                    Ok(views::hull_scene(h, items))
                })
            }
            MessageType::HullPose => {
                let id = view_channel(
                    writer,
                    HULL_POSE_VIEW,
                    &views::frame_transform_schema(),
                    channel,
                )?;
                boxed::<HullPose>(ctx, channel, id, |h, items, _| match items.first() {
                    Some(p) => Ok(views::hull_transform(h, p)),
                    None => Err("a HullPose message with no pose".into()),
                })
            }
            other => Err(RecorderError::Encode {
                channel: channel.name.clone(),
                step: 0,
                message: format!("no 3D view of {other}"),
            }),
        },
        RecordMode::Off => unreachable!("only recorded channels get a tap"),
    }
}

fn view_channel(
    writer: &mut RecordingWriter,
    kind: views::ViewKind,
    schema: &str,
    channel: &ChannelPlan,
) -> Result<u16, RecorderError> {
    Ok(writer.add_view_channel(
        kind.topic,
        kind.schema_name,
        schema,
        &channel.name,
        channel.record.decimate,
    )?)
}
