//! The live view of a running simulation (`squirm run --live [ADDR]`): the log's channels,
//! with the same schemas and the same message bytes, served over the Foxglove WebSocket
//! protocol by the Foxglove SDK's own server, so the Foxglove app can connect and watch the run.
//!
//! It only ever sees finished payloads: the writer hands over each message after writing it
//! to the segment, so the live view can change neither the state nor the log. The SDK queues
//! outgoing messages per client on its own threads and drops a slow client's oldest ones
//! when its backlog is full (`BACKLOG` messages), so the solver never waits for a client.

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::Arc;

use ::foxglove::websocket::Capability;
use ::foxglove::{
    ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer, WebSocketServerHandle,
};

use super::writer::{ChannelLayout, channel_topics};

/// Messages buffered per client before its oldest are dropped: a few hundred logged steps.
const BACKLOG: usize = 4096;

/// A running live view; the server stops when it is dropped.
pub struct LiveView {
    server: Option<WebSocketServerHandle>,
    /// The server holds its context weakly: it lives as long as the view.
    _context: Arc<Context>,
    channels: BTreeMap<String, Arc<RawChannel>>,
    address: SocketAddr,
}

/// Why the live view could not start.
#[derive(Debug, thiserror::Error)]
#[error("cannot serve the live view on {address}: {reason}")]
pub struct LiveError {
    pub address: SocketAddr,
    pub reason: String,
}

impl LiveView {
    /// Serve every channel of `layout` on `address` (port 0 picks a free one).
    pub fn start(address: SocketAddr, layout: &ChannelLayout) -> Result<LiveView, LiveError> {
        let failed = |reason: String| LiveError { address, reason };
        let context = Context::new();
        let mut channels = BTreeMap::new();
        for (topic, schema) in channel_topics(layout) {
            let channel = ChannelBuilder::new(topic.clone())
                .message_encoding("json")
                .schema(Schema::new(schema.name, "jsonschema", schema.bytes))
                .context(&context)
                .build_raw()
                .map_err(|error| failed(error.to_string()))?;
            channels.insert(topic, channel);
        }
        let server = WebSocketServer::new()
            .name(format!("squirm {}", env!("CARGO_PKG_VERSION")))
            .bind(address.ip().to_string(), address.port())
            .capabilities([Capability::Time])
            .message_backlog_size(BACKLOG)
            .context(&context)
            .start_blocking()
            .map_err(|error| failed(error.to_string()))?;
        let address = SocketAddr::new(address.ip(), server.port());
        Ok(LiveView { server: Some(server), _context: context, channels, address })
    }

    /// Where the server listens (with the port it was given).
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// Send one logged message to every subscribed client, stamped with its log time.
    pub(crate) fn publish(&self, topic: &str, log_time: u64, payload: &[u8]) {
        if let Some(channel) = self.channels.get(topic) {
            channel.log_with_meta(payload, PartialMetadata { log_time: Some(log_time) });
        }
        if topic == super::DIAGNOSTICS_TOPIC
            && let Some(server) = &self.server
        {
            server.broadcast_time(log_time);
        }
    }
}

impl Drop for LiveView {
    fn drop(&mut self) {
        if let Some(server) = self.server.take() {
            server.stop().wait_blocking();
        }
    }
}
