// The ASCII .fap format (MPEG4_FBA.md 4.1) read the way facedrive's C++ reader reads it
// (src/mpeg4/fap_file.cpp, lenient mode): header "VERSION NAME FPS NFRAMES", per frame a line of 68
// mask entries and the values (frame number, FAP 1 as 4 integers, FAP 2 as 6, one number per masked FAP
// 3..68) on the rest of that line or the next; '#' comment lines; masked-out FAPs hold the previous
// frame's value (0 before they are first sent). Pure: text in, frames out; throws FapFileError naming
// FILE:LINE.

export const FAP_COUNT = 68;
const VISEME_FIELDS = 4;
const EXPRESSION_FIELDS = 6;

export class FapFileError extends Error {}

// A frame: frameNumber, mask (Uint8Array, entry i = FAP i+1 sent), values (Float64Array, entry i = FAP
// i+1 in FAP units; entries 0 and 1 unused), viseme [select1, select2, blend, def], expression
// [select1, intensity1, select2, intensity2, init_face, def].
export function emptyFrame() {
  return {
    frameNumber: 0,
    mask: new Uint8Array(FAP_COUNT),
    values: new Float64Array(FAP_COUNT),
    viseme: [0, 0, 0, 0],
    expression: [0, 0, 0, 0, 0, 0],
  };
}

const INTEGER = /^[+]?-?[0-9]+$/;
const DECIMAL = /^[+]?-?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?$/;
const SPECIAL = /^[+]?-?(inf|infinity|nan)$/i;

// Numbers as the C++ reader takes them (std::from_chars after dropping one leading '+').
function parseIntToken(token) {
  if (!INTEGER.test(token)) return null;
  const value = Number(token.replace(/^\+/, ''));
  return Number.isSafeInteger(value) && Math.abs(value) <= 2147483647 ? value : null;
}

function parseNumberToken(token) {
  const t = token.replace(/^\+/, '');
  if (DECIMAL.test(token)) return Number(t);
  if (SPECIAL.test(token)) {
    if (/nan/i.test(t)) return NaN;
    return t.startsWith('-') ? -Infinity : Infinity;
  }
  return null;
}

// Returns {name, version, frameRate, frames, warnings}.
export function parseFapFile(text, source = 'FAP file') {
  const lines = [];
  const rawLines = text.split('\n');
  let lastLine = rawLines.length;
  if (text.endsWith('\n')) lastLine -= 1;
  lastLine = Math.max(lastLine, 1);
  rawLines.forEach((raw, i) => {
    const line = raw.endsWith('\r') ? raw.slice(0, -1) : raw;
    const trimmed = line.replace(/^[ \t]+/, '');
    if (trimmed.startsWith('#')) return;
    const tokens = line.split(/[ \t\r\f\v]+/).filter((t) => t.length > 0);
    if (tokens.length > 0) lines.push({ number: i + 1, tokens });
  });
  const fail = (line, message) => {
    throw new FapFileError(`${source}:${line}: ${message}`);
  };
  const quoted = (t) => `'${t}'`;
  if (lines.length === 0) fail(lastLine, "expected the header 'VERSION NAME FPS NFRAMES', got end of file");
  const header = lines[0];
  const h = header.tokens;
  if (h.length !== 4) {
    fail(header.number, `expected the header 'VERSION NAME FPS NFRAMES' (4 fields), got ${h.length} field(s) starting with ${quoted(h[0])}`);
  }
  if (parseNumberToken(h[0]) === null) fail(header.number, `expected a numeric VERSION (e.g. 2.1) as the header's first field, got ${quoted(h[0])}`);
  const fps = parseNumberToken(h[2]);
  if (fps === null || !Number.isFinite(fps) || fps <= 0) fail(header.number, `expected a positive frame rate FPS as the header's third field, got ${quoted(h[2])}`);
  const declared = parseIntToken(h[3]);
  if (declared === null || declared < 0) fail(header.number, `expected a non-negative integer NFRAMES as the header's fourth field, got ${quoted(h[3])}`);

  const frames = [];
  const warnings = [];
  let pos = 1;
  while (pos < lines.length) {
    const index = frames.length;
    const maskLine = lines[pos++];
    const t = maskLine.tokens;
    if (t.length < FAP_COUNT) fail(maskLine.number, `expected a mask line of 68 entries (0/1 for FAP 1..68) for frame #${index}, got ${t.length} entries`);
    const frame = emptyFrame();
    let needed = 1;
    for (let i = 0; i < FAP_COUNT; ++i) {
      if (t[i] !== '0' && t[i] !== '1') fail(maskLine.number, `expected mask entry 0 or 1 for FAP ${i + 1}, got ${quoted(t[i])}`);
      if (t[i] === '1') {
        frame.mask[i] = 1;
        needed += i === 0 ? VISEME_FIELDS : i === 1 ? EXPRESSION_FIELDS : 1;
      }
    }
    let values;
    let valuesLine = maskLine.number;
    if (t.length > FAP_COUNT) {
      values = t.slice(FAP_COUNT);
      if (values.length !== needed) fail(maskLine.number, `expected 68 mask entries, optionally followed on the same line by the ${needed} values the mask asks for, got ${t.length} entries`);
    } else {
      if (pos >= lines.length) fail(lastLine, `expected the value line of frame #${index} (mask on line ${maskLine.number}), got end of file`);
      const line = lines[pos++];
      values = line.tokens;
      valuesLine = line.number;
      if (values.length !== needed) {
        fail(valuesLine, `expected ${needed} values (frame number, then the FAPs the mask on line ${maskLine.number} sets), got ${values.length}${values.length < needed ? ' (missing values)' : ' (too many values)'}`);
      }
    }
    const frameNumber = parseIntToken(values[0]);
    if (frameNumber === null) fail(valuesLine, `expected an integer frame number, got ${quoted(values[0])}`);
    frame.frameNumber = frameNumber;
    let k = 1;
    const nextInt = (field) => {
      const v = parseIntToken(values[k]);
      if (v === null) fail(valuesLine, `expected an integer ${field}, got ${quoted(values[k])}`);
      ++k;
      return v;
    };
    if (frame.mask[0]) frame.viseme = ['viseme_select1', 'viseme_select2', 'viseme_blend', 'viseme_def'].map((f) => nextInt(`${f} (FAP 1)`));
    if (frame.mask[1]) {
      frame.expression = ['expression_select1', 'expression_intensity1', 'expression_select2', 'expression_intensity2', 'init_face', 'expression_def'].map((f) => nextInt(`${f} (FAP 2)`));
    }
    for (let i = 2; i < FAP_COUNT; ++i) {
      if (!frame.mask[i]) continue;
      const v = parseNumberToken(values[k]);
      if (v === null) fail(valuesLine, `expected a number for FAP ${i + 1}, got ${quoted(values[k])}`);
      if (!Number.isFinite(v)) warnings.push(`${source}:${valuesLine}: FAP ${i + 1} of frame ${frameNumber} is ${quoted(values[k])}; read as 0`);
      frame.values[i] = Number.isFinite(v) ? v : 0;
      ++k;
    }
    frames.push(frame);
  }
  if (frames.length !== declared) {
    warnings.push(`${source}:${header.number}: the header declares ${declared} frames (NFRAMES), but the file has ${frames.length}`);
  }
  holdMaskedValues(frames);
  return { version: h[0], name: h[1], frameRate: fps, frames, warnings };
}

// Masked-out FAPs take the previous frame's value (0 in the first frame), as the C++ reader does.
export function holdMaskedValues(frames, previous = null) {
  for (const frame of frames) {
    holdFrom(frame, previous);
    previous = frame;
  }
}

export function holdFrom(frame, previous) {
  for (let i = 0; i < FAP_COUNT; ++i) {
    if (!frame.mask[i]) frame.values[i] = previous ? previous.values[i] : 0;
  }
  frame.values[0] = frame.values[1] = 0;
  if (!frame.mask[0]) frame.viseme = previous ? previous.viseme.slice() : [0, 0, 0, 0];
  if (!frame.mask[1]) frame.expression = previous ? previous.expression.slice() : [0, 0, 0, 0, 0, 0];
}
