//! `singular run --live [ADDR]`: the recording's channels served over the Foxglove WebSocket
//! protocol while the run goes (the `foxglove` crate's server, feature `live`).
//!
//! The recorder hands every channel and message to a [`MessageTap`] on its writer thread, after
//! writing it to the MCAP file; the tap passes it to the server, whose per-client queues drop
//! the oldest messages when a client is slow. So the control thread never waits for a client,
//! and the channels, schemas and message bytes are those of the file. The t = 0 messages (robot
//! descriptions, meshes: the topics written once) are kept and sent again to each client that
//! subscribes later.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex};

use anyhow::{Context as _, Result};
use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{
    ChannelBuilder, ChannelId, Context, PartialMetadata, RawChannel, Schema, WebSocketServer,
    WebSocketServerHandle,
};
use singular_record::{schemas, MessageTap, TapChannel};

/// The default address of `--live`: loopback only.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

/// The t = 0 message of each channel that has one, by server channel id.
type Latched = Arc<Mutex<HashMap<ChannelId, (Arc<RawChannel>, Vec<u8>)>>>;

/// A running live server.
pub struct LiveServer {
    context: Arc<Context>,
    latched: Latched,
    handle: WebSocketServerHandle,
}

/// Sends each late subscriber the t = 0 message of the channel.
struct Replay(Latched);

impl ServerListener for Replay {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        let latched = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((raw, data)) = latched.get(&channel.id()) {
            raw.log_with_meta_to_sink(
                data,
                PartialMetadata { log_time: Some(0) },
                client.sink_id(),
            );
        }
    }
}

impl LiveServer {
    /// Starts the server on `addr` (`host:port`).
    pub fn start(addr: &str) -> Result<Self> {
        let parsed: SocketAddr = addr
            .parse()
            .with_context(|| format!("--live: \"{addr}\" is not an address host:port"))?;
        let context = Context::new();
        let latched: Latched = Arc::default();
        let handle = WebSocketServer::new()
            .name("singular")
            .bind(parsed.ip().to_string(), parsed.port())
            .context(&context)
            .listener(Arc::new(Replay(Arc::clone(&latched))))
            .start_blocking()
            .with_context(|| format!("--live: cannot serve on {addr}"))?;
        eprintln!(
            "live: Foxglove WebSocket server on ws://{}:{} (open it in Foxglove: Open connection → Foxglove WebSocket)",
            parsed.ip(),
            handle.port()
        );
        Ok(Self {
            context,
            latched,
            handle,
        })
    }

    /// A tap for one recording: its channels become the server's.
    pub fn tap(&self) -> Box<dyn MessageTap> {
        Box::new(LiveTap {
            context: Arc::clone(&self.context),
            latched: Arc::clone(&self.latched),
            channels: HashMap::new(),
        })
    }

    /// Lets the clients take what is queued, then stops the server.
    pub fn stop(self) {
        std::thread::sleep(std::time::Duration::from_millis(500));
        self.handle.stop().wait_blocking();
    }
}

struct LiveTap {
    context: Arc<Context>,
    latched: Latched,
    /// By MCAP channel id: the server's channel, and whether its one message is kept.
    channels: HashMap<u16, (Arc<RawChannel>, bool)>,
}

/// The topics written once, at t = 0, which a client that subscribes later still needs.
const ONCE: [&str; 4] = [
    schemas::TOPIC_ROBOT_DESCRIPTION,
    schemas::TOPIC_ENV_ROBOT_DESCRIPTION,
    schemas::TOPIC_ROBOT_MESHES_VISUAL,
    schemas::TOPIC_ROBOT_MESHES_COLLISION,
];

impl MessageTap for LiveTap {
    fn channel(&mut self, c: &TapChannel<'_>) {
        let schema = Schema::new(c.schema_name, c.schema_encoding, c.schema_data.to_vec());
        let built = ChannelBuilder::new(c.topic)
            .context(&self.context)
            .message_encoding(c.message_encoding)
            .schema(schema)
            .metadata(c.metadata.clone())
            .build_raw();
        match built {
            Ok(raw) => {
                self.channels.insert(c.id, (raw, ONCE.contains(&c.topic)));
            }
            Err(e) => eprintln!("live: channel {} not served: {e}", c.topic),
        }
    }

    fn message(&mut self, channel_id: u16, log_time: u64, data: &[u8]) {
        let Some((raw, once)) = self.channels.get(&channel_id) else {
            return;
        };
        if *once {
            let mut latched = self.latched.lock().unwrap_or_else(|e| e.into_inner());
            latched.insert(raw.id(), (Arc::clone(raw), data.to_vec()));
        }
        raw.log_with_meta(
            data,
            PartialMetadata {
                log_time: Some(log_time),
            },
        );
    }
}
