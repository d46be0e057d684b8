// The live FAP stream client: connects to ws://HOST/stream, parses each message (stream_message.js),
// holds masked-out FAPs from the previous frame (reset when a hello says a new session started), keeps
// only the newest frame for the next screen refresh, and reconnects after the server goes away.
import { parseFapMessage, parseTextMessage } from './stream_message.js';
import { holdFrom } from './fap_file.js';

const RECONNECT_MS = [250, 500, 1000, 2000];

export class LiveStream {
  // callbacks: onStatus(text), onError(message), onHello(hello)
  constructor(url, callbacks) {
    this.url = url;
    this.callbacks = callbacks;
    this.latest = null; // newest parsed message not yet shown
    this.previous = null; // for holding masked-out values
    this.received = []; // {session, sequence, frame, sum of values} per frame message, for the test hook
    this.stats = { connections: 0, messages: 0, bytes: 0, errors: 0, skipped: 0, ended: false };
    this.session = null;
    this.attempt = 0;
    this.connect();
  }

  connect() {
    const ws = new WebSocket(this.url);
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    ws.onopen = () => {
      this.attempt = 0;
      ++this.stats.connections;
      this.callbacks.onStatus(`live: connected to ${this.url}`);
    };
    ws.onmessage = (event) => this.receive(event.data);
    ws.onclose = () => {
      const delay = RECONNECT_MS[Math.min(this.attempt++, RECONNECT_MS.length - 1)];
      this.callbacks.onStatus(`live: not connected; retrying in ${delay} ms`);
      this.timer = setTimeout(() => this.connect(), delay);
    };
  }

  receive(data) {
    const size = typeof data === 'string' ? new TextEncoder().encode(data).length : data.byteLength;
    this.stats.bytes += size;
    ++this.stats.messages;
    try {
      if (typeof data === 'string') {
        const message = parseTextMessage(data);
        if (message.type === 'hello') {
          this.session = message.session;
          this.previous = null; // a new session: nothing to hold from
          this.stats.ended = false;
          this.callbacks.onHello(message);
        } else {
          this.stats.ended = true;
          this.callbacks.onStatus('live: the source has ended');
        }
        return;
      }
      const message = parseFapMessage(data);
      holdFrom(message.frame, this.previous ? this.previous.frame : null);
      this.previous = message;
      if (this.latest) ++this.stats.skipped;
      this.latest = message;
      if (this.received.length >= 20000) this.received.shift();
      let sum = 0;
      for (const v of message.frame.values) sum += v;
      this.received.push({ session: this.session, sequence: message.sequence, frame: message.frame.frameNumber, sum });
    } catch (e) {
      ++this.stats.errors;
      this.callbacks.onError(`${this.url}: ${e.message}`);
    }
  }

  // The newest frame since the last call, or null.
  take() {
    const m = this.latest;
    this.latest = null;
    return m;
  }
}
