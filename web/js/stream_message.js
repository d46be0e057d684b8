// The live FAP stream's messages (docs/fap-stream.md), parsed the way serve::parse_fap_message does:
// binary frames "FAP" + version 1, sequence, frame number, capture time, source, 68-bit mask, FAP 1/2
// fields, float32 values of the masked FAPs; JSON text messages {"type": "hello" | "end", ...}. Pure:
// bytes in, frame out; throws StreamMessageError saying what is wrong and where.
import { FAP_COUNT, emptyFrame } from './fap_file.js';

export const PROTOCOL_VERSION = 1;
const HEADER_BYTES = 30;
const MASK_OFFSET = 21;
const SOURCES = ['tracked', 'redetected', 'lost', 'file'];

export class StreamMessageError extends Error {}

function fail(what) {
  throw new StreamMessageError(`FAP stream message: ${what}`);
}

// ArrayBuffer -> {sequence, captureTimeMs, source, frame} (frame as in fap_file.js; masked-out FAPs 0).
export function parseFapMessage(buffer) {
  const bytes = new Uint8Array(buffer);
  if (bytes.length < HEADER_BYTES) fail(`expected at least ${HEADER_BYTES} bytes, got ${bytes.length}`);
  if (bytes[0] !== 0x46 || bytes[1] !== 0x41 || bytes[2] !== 0x50) fail("expected the magic 'FAP' at byte 0 (not a facedrive FAP frame)");
  if (bytes[3] !== PROTOCOL_VERSION) fail(`version ${bytes[3]} at byte 3; this reader knows version ${PROTOCOL_VERSION}`);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const sequence = view.getUint32(4, true);
  const frameNumber = view.getUint32(8, true);
  if (frameNumber > 2147483647) fail(`frame number ${frameNumber} at byte 8 is out of range`);
  const captureTimeMs = view.getFloat64(12, true);
  if (!Number.isFinite(captureTimeMs)) fail('the capture time at byte 12 is not a finite number');
  if (bytes[20] >= SOURCES.length) fail(`unknown frame source ${bytes[20]} at byte 20`);
  const frame = emptyFrame();
  frame.frameNumber = frameNumber;
  let expected = HEADER_BYTES;
  let count = 0;
  for (let i = 0; i < FAP_COUNT; ++i) {
    frame.mask[i] = (bytes[MASK_OFFSET + (i >> 3)] >> (i & 7)) & 1;
    if (frame.mask[i]) {
      ++count;
      expected += i === 0 ? 4 : i === 1 ? 6 : 4;
    }
  }
  if ((bytes[29] & 0xf0) !== 0) fail('mask bits beyond FAP 68 are set (byte 29)');
  if (bytes.length !== expected) fail(`the mask sets ${count} FAPs, so the message has ${expected} bytes, got ${bytes.length}`);
  let p = HEADER_BYTES;
  if (frame.mask[0]) {
    frame.viseme = Array.from(bytes.subarray(p, p + 4));
    p += 4;
  }
  if (frame.mask[1]) {
    frame.expression = Array.from(bytes.subarray(p, p + 6));
    p += 6;
  }
  for (let i = 2; i < FAP_COUNT; ++i) {
    if (!frame.mask[i]) continue;
    const value = view.getFloat32(p, true);
    if (!Number.isFinite(value)) fail(`the value of FAP ${i + 1} at byte ${p} is not a finite number`);
    frame.values[i] = value;
    p += 4;
  }
  return { sequence, captureTimeMs, source: SOURCES[bytes[20]], frame };
}

// A text message -> its object ({type: 'hello', session, frame_rate, ...} or {type: 'end'}).
export function parseTextMessage(text) {
  let message;
  try {
    message = JSON.parse(text);
  } catch (e) {
    fail(`text message is not JSON (${e.message})`);
  }
  if (!message || typeof message !== 'object' || (message.type !== 'hello' && message.type !== 'end')) fail("text message without type 'hello' or 'end'");
  if (message.type === 'hello' && message.protocol !== PROTOCOL_VERSION) fail(`hello for protocol ${message.protocol}; this reader knows ${PROTOCOL_VERSION}`);
  return message;
}
