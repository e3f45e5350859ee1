//! The run log as an MCAP file (docs/design.md §6): a [`TickSink`] that writes every
//! tick onto the channels of [`super::channels`], zstd-compressed chunks, with
//! the mission and profile as an MCAP metadata record named `run`.
//!
//! Each log has its own Foxglove `Context` (not the global one), so two logs
//! (or tests) in one process never see each other's channels.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use budde_core::stack::{TickRecord, TickSink};
use foxglove::{ChannelBuilder, Context, McapWriterHandle, PartialMetadata, RawChannel};

use super::channels::RunChannels;
use super::{LogContext, LogError, LogStats};

/// An open MCAP run log. Ticks with a bad time are skipped; the first such
/// error is returned by [`McapLog::finish`] (after the file is closed).
#[derive(Debug)]
pub struct McapLog {
    path: PathBuf,
    /// Owns the channels and the sink; dropped with the log.
    context: Arc<Context>,
    handle: McapWriterHandle<BufWriter<File>>,
    channels: RunChannels,
    /// Channels of bytes with no schema (a drive's wires, its tick records),
    /// made when first written to; with their message counts.
    raw: BTreeMap<String, (Arc<RawChannel>, u64)>,
}

impl McapLog {
    /// Creates the file (refusing to overwrite an existing one: a previous
    /// run's log is evidence) and declares the channels.
    pub fn create(path: &Path, context: LogContext<'_>) -> Result<McapLog, LogError> {
        // Anything at the path, a device such as /dev/full included, is not
        // overwritten: said as such, not as the OS's "File exists".
        match path.symlink_metadata() {
            Ok(meta) if meta.is_file() || meta.is_symlink() => {
                return Err(LogError::Exists {
                    path: path.to_path_buf(),
                });
            }
            Ok(_) => {
                return Err(LogError::NotAFile {
                    path: path.to_path_buf(),
                });
            }
            Err(_) => {}
        }
        let ctx = Context::new();
        // Converts the map first, so a malformed map leaves no half-made file.
        let channels = RunChannels::new(&ctx, &context)?;
        let create_error = |source| LogError::Create {
            path: path.to_path_buf(),
            source,
        };
        let handle = ctx
            .mcap_writer()
            .create_new_buffered_file(path)
            .map_err(create_error)?;
        let run = BTreeMap::from([
            ("mission".to_string(), context.mission.clone()),
            ("profile".to_string(), context.profile.clone()),
        ]);
        handle.write_metadata("run", run).map_err(create_error)?;
        Ok(McapLog {
            path: path.to_path_buf(),
            context: ctx,
            handle,
            channels,
            raw: BTreeMap::new(),
        })
    }

    /// Writes `bytes` at `t_ns` on `topic`, a channel of messages in
    /// `encoding` with no schema (made on its first message). A channel that
    /// cannot be made loses its messages; none can fail once an encoding is
    /// given.
    pub fn log_raw(&mut self, topic: &str, encoding: &str, bytes: &[u8], t_ns: u64) {
        if !self.raw.contains_key(topic) {
            let Ok(channel) = ChannelBuilder::new(topic)
                .message_encoding(encoding)
                .context(&self.context)
                .build_raw()
            else {
                return;
            };
            self.raw.insert(topic.to_string(), (channel, 0));
        }
        if let Some((channel, count)) = self.raw.get_mut(topic) {
            channel.log_with_meta(bytes, PartialMetadata::with_log_time(t_ns));
            *count += 1;
        }
    }

    /// Messages written per topic so far.
    pub fn messages_per_channel(&self) -> &BTreeMap<String, u64> {
        self.channels.counts()
    }

    /// Flushes and closes the file. A log without ticks still gets its map
    /// and mission plan (at time 0), so it opens on something.
    pub fn finish(mut self) -> Result<LogStats, LogError> {
        if !self.channels.has_published() {
            self.channels.publish_static(0);
        }
        let mut messages_per_channel = self.channels.counts().clone();
        for (topic, (_, count)) in &self.raw {
            messages_per_channel.insert(topic.clone(), *count);
        }
        let stats = LogStats {
            messages_per_channel,
        };
        let rejected = self.channels.take_error();
        self.handle.close().map_err(|source| LogError::Finish {
            path: self.path.clone(),
            source,
        })?;
        match rejected {
            Some(e) => Err(e),
            None => Ok(stats),
        }
    }
}

impl TickSink for McapLog {
    fn record(&mut self, tick: &TickRecord<'_>) {
        self.channels.publish_tick(tick);
    }
}
