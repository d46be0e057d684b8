// The facedrive web player page: what to load (URL parameters head=, fap=, video=, live=, else the
// server's /session.json, else file pickers), the play clock (the video's frames when there is a video,
// else the FAP file's frame rate; or the live stream's newest frame), the controls, the weight readout
// and FAP curves, visible errors, and the test hook window.facedrive (docs/web-player.md).
import { HeadView } from './head_view.js';
import { parseFapFile } from './fap_file.js';
import { LiveStream } from './live_stream.js';

const $ = (id) => document.getElementById(id);
const errors = [];
const nowMs = () => performance.timeOrigin + performance.now();

function showError(message) {
  errors.push(message);
  console.error(`facedrive: ${message}`);
  const box = $('error');
  box.hidden = false;
  const line = document.createElement('div');
  line.textContent = message;
  box.appendChild(line);
}

function setStatus(text) {
  $('status').textContent = text;
}

async function fetchBytes(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status} ${response.statusText}`);
  return response.arrayBuffer();
}

const state = {
  view: null,
  mapping: null,
  sequence: null, // parsed .fap
  frameRate: 25,
  frame: -1, // index into sequence.frames now shown
  pausedFrame: 0, // shown while paused (no video)
  playing: false,
  clockStart: 0,
  clockFrame: 0,
  video: null,
  videoFrame: null,
  live: null,
  livePose: null,
  liveHistory: [], // recent frames' values for the curve
  latencies: [], // capture -> applied, ms
  pose: null,
  rendered: 0,
  fps: 0,
  fpsWindow: { start: 0, frames: 0 },
  waiters: [],
  plotFaps: [],
};

function frameCount() {
  return state.sequence ? state.sequence.frames.length : 0;
}

function poseOf(index) {
  return state.mapping.pose(state.sequence.frames[index]);
}

// Which frame of the .fap should be on screen now.
function wantedFrame() {
  const n = frameCount();
  if (n === 0) return -1;
  if (state.video) {
    if (state.videoFrame !== null) return Math.min(n - 1, Math.max(0, state.videoFrame));
    return Math.min(n - 1, Math.max(0, Math.round(state.video.currentTime * state.frameRate)));
  }
  if (!state.playing) return Math.min(n - 1, state.pausedFrame);
  const elapsed = (performance.now() - state.clockStart) / 1000;
  return (state.clockFrame + Math.floor(elapsed * state.frameRate)) % n;
}

function applyPose(pose) {
  state.view.apply(pose);
  state.pose = pose;
}

function tick() {
  const t = performance.now();
  if (state.mapping) {
    if (state.live) {
      const message = state.live.take();
      if (message) {
        applyPose(state.mapping.pose(message.frame));
        state.latencies.push(nowMs() - message.captureTimeMs);
        if (state.latencies.length > 100000) state.latencies.shift();
        state.liveHistory.push(message.frame.values.slice());
        if (state.liveHistory.length > 250) state.liveHistory.shift();
        updateReadout(`live frame ${message.frame.frameNumber} (#${message.sequence})`);
      }
    } else if (state.sequence) {
      const wanted = wantedFrame();
      if (wanted !== state.frame && wanted >= 0) {
        state.frame = wanted;
        applyPose(poseOf(wanted));
        $('seek').value = String(wanted);
        updateReadout(`frame ${wanted + 1} / ${frameCount()} (${(wanted / state.frameRate).toFixed(2)} s)`);
      }
    }
    state.view.render();
    ++state.rendered;
  }
  const w = state.fpsWindow;
  if (w.start === 0) w.start = t;
  ++w.frames;
  if (t - w.start >= 1000) {
    state.fps = (1000 * w.frames) / (t - w.start);
    w.start = t;
    w.frames = 0;
    $('fps').textContent = `${state.fps.toFixed(0)} frames/s`;
  }
  const waiters = state.waiters;
  state.waiters = [];
  for (const resolve of waiters) resolve();
  requestAnimationFrame(tick);
}

function updateReadout(label) {
  $('time').textContent = label;
  const pose = state.pose;
  if (!pose) return;
  const rows = Array.from(pose.weights, (w, k) => ({ k, w }))
    .filter((r) => r.w !== 0)
    .sort((a, b) => Math.abs(b.w) - Math.abs(a.w))
    .slice(0, 12);
  const table = $('weights');
  table.textContent = '';
  for (const { k, w } of rows) {
    const tr = document.createElement('tr');
    const name = document.createElement('td');
    name.textContent = state.mapping.targets[k].name;
    const value = document.createElement('td');
    value.textContent = w.toFixed(3);
    const barCell = document.createElement('td');
    const bar = document.createElement('div');
    bar.className = w < 0 ? 'bar neg' : 'bar';
    bar.style.width = `${Math.min(100, Math.abs(w) * 100)}%`;
    barCell.appendChild(bar);
    tr.append(name, value, barCell);
    table.appendChild(tr);
  }
  drawCurves();
}

// FAP curves: over the whole file with a cursor, or the last 10 s of the live stream.
function drawCurves() {
  const canvas = $('curves');
  const ctx = canvas.getContext('2d');
  const w = canvas.width;
  const h = canvas.height;
  ctx.clearRect(0, 0, w, h);
  const series = state.live ? state.liveHistory : state.sequence ? state.sequence.frames.map((f) => f.values) : [];
  if (series.length < 2) return;
  if (state.plotFaps.length === 0 || state.live) state.plotFaps = liveliestFaps(series, 4);
  const colours = ['#c0392b', '#2471a3', '#229954', '#b9770e'];
  let legend = 8;
  state.plotFaps.forEach((fap, c) => {
    let lo = Infinity;
    let hi = -Infinity;
    for (const v of series) {
      lo = Math.min(lo, v[fap - 1]);
      hi = Math.max(hi, v[fap - 1]);
    }
    const range = hi - lo || 1;
    ctx.strokeStyle = colours[c];
    ctx.beginPath();
    series.forEach((v, i) => {
      const x = (i / (series.length - 1)) * w;
      const y = h - 4 - ((v[fap - 1] - lo) / range) * (h - 8);
      if (i === 0) ctx.moveTo(x, y);
      else ctx.lineTo(x, y);
    });
    ctx.stroke();
    ctx.fillStyle = colours[c];
    const target = state.mapping.targets.find((t) => t.fap === fap);
    const label = `FAP ${fap}${target ? ' ' + target.name.replace(/_neg$/, '') : ''}`;
    ctx.fillText(label, legend, 12);
    legend += ctx.measureText(label).width + 12;
  });
  if (!state.live && state.frame >= 0) {
    const x = (state.frame / (series.length - 1)) * w;
    ctx.strokeStyle = '#000';
    ctx.beginPath();
    ctx.moveTo(x, 0);
    ctx.lineTo(x, h);
    ctx.stroke();
  }
}

function liveliestFaps(series, count) {
  const spread = [];
  for (let fap = 3; fap <= 68; ++fap) {
    let lo = Infinity;
    let hi = -Infinity;
    for (const v of series) {
      lo = Math.min(lo, v[fap - 1]);
      hi = Math.max(hi, v[fap - 1]);
    }
    if (hi > lo) spread.push({ fap, s: hi - lo });
  }
  return spread.sort((a, b) => b.s - a.s).slice(0, count).map((x) => x.fap);
}

function setPlaying(playing) {
  if (playing === state.playing) return;
  if (!state.video) {
    if (playing) {
      state.clockStart = performance.now();
      state.clockFrame = state.pausedFrame;
    } else {
      state.pausedFrame = Math.max(0, wantedFrame());
    }
  }
  state.playing = playing;
  $('play').textContent = playing ? 'Pause' : 'Play';
  if (state.video) {
    if (playing) state.video.play().catch((e) => showError(`video: ${e.message}`));
    else state.video.pause();
  }
}

function seek(index) {
  const n = frameCount();
  if (n === 0) return;
  index = Math.min(n - 1, Math.max(0, index));
  if (state.video) {
    state.videoFrame = index;
    state.video.currentTime = (index + 0.5) / state.frameRate;
  } else {
    state.pausedFrame = index;
    state.clockFrame = index;
    state.clockStart = performance.now();
  }
}

function setupVideo(url) {
  const video = $('video');
  video.hidden = false;
  video.src = url;
  video.addEventListener('error', () => showError(`${url}: the video cannot be played`));
  if ('requestVideoFrameCallback' in video) {
    const onFrame = (now, meta) => {
      state.videoFrame = Math.round(meta.mediaTime * state.frameRate);
      video.requestVideoFrameCallback(onFrame);
    };
    video.requestVideoFrameCallback(onFrame);
  }
  video.addEventListener('seeked', () => {
    state.videoFrame = Math.round(video.currentTime * state.frameRate - 0.5);
  });
  video.addEventListener('ended', () => setPlaying(false));
  state.video = video;
}

async function loadHead(source, bytesPromise) {
  const bytes = await bytesPromise;
  state.mapping = await state.view.load(bytes, source);
  $('head-name').textContent = source;
}

function loadFap(source, text) {
  const sequence = parseFapFile(text, source);
  for (const warning of sequence.warnings) console.warn(`facedrive: ${warning}`);
  if (sequence.frames.length === 0) throw new Error(`${source}: no frames`);
  state.sequence = sequence;
  state.frameRate = sequence.frameRate;
  state.frame = -1;
  state.pausedFrame = 0;
  state.plotFaps = [];
  $('seek').max = String(sequence.frames.length - 1);
  $('seek').disabled = false;
  $('play').disabled = false;
}

function liveUrl(value) {
  if (/^wss?:\/\//.test(value)) return value;
  const path = value === '1' || value === '' ? '/stream' : value;
  return `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}${path}`;
}

async function configuration() {
  const params = new URLSearchParams(location.search);
  const config = { head: params.get('head'), fap: params.get('fap'), video: params.get('video'), live: params.get('live') };
  if (config.head || config.fap || config.live !== null) return config;
  try {
    const response = await fetch(new URL('/session.json', location.href));
    if (response.ok) return { ...config, ...(await response.json()) };
  } catch (e) {
    // served without facedrive: the pickers remain
  }
  return config;
}

function setupPickers() {
  $('pick-head').addEventListener('change', async (event) => {
    const file = event.target.files[0];
    if (!file) return;
    try {
      await loadHead(file.name, file.arrayBuffer());
      state.frame = -1; // apply the current frame to the new head
    } catch (e) {
      showError(e.message);
    }
  });
  $('pick-fap').addEventListener('change', async (event) => {
    const file = event.target.files[0];
    if (!file) return;
    try {
      loadFap(file.name, await file.text());
    } catch (e) {
      showError(e.message);
    }
  });
}

async function main() {
  state.view = new HeadView($('view'));
  setupPickers();
  $('play').addEventListener('click', () => setPlaying(!state.playing));
  $('seek').addEventListener('input', (event) => seek(Number(event.target.value)));
  requestAnimationFrame(tick);
  const config = await configuration();
  const frameRate = Number(config.frame_rate) || 25;
  state.frameRate = frameRate;
  const loads = [];
  if (config.head) loads.push(loadHead(config.head, fetchBytes(config.head)).catch((e) => showError(e.message)));
  if (config.fap) {
    loads.push(
      fetch(config.fap)
        .then((r) => {
          if (!r.ok) throw new Error(`${config.fap}: HTTP ${r.status} ${r.statusText}`);
          return r.text();
        })
        .then((text) => loadFap(config.fap, text))
        .catch((e) => showError(e.message)),
    );
  }
  await Promise.all(loads);
  if (config.video && state.sequence) setupVideo(config.video);
  if (config.live !== null && config.live !== undefined && state.mapping) {
    state.live = new LiveStream(liveUrl(String(config.live)), {
      onStatus: setStatus,
      onError: showError,
      onHello: (hello) => {
        state.frameRate = hello.frame_rate || state.frameRate;
        setStatus(`live: session ${hello.session}, ${hello.source}, ${hello.frame_rate} frames/s`);
      },
    });
  }
  if (!config.head) setStatus('choose a head (.afm.glb) and a FAP file (.fap) below');
  else if (state.mapping && !state.sequence && !state.live) setStatus('head loaded; choose a FAP file (.fap)');
}

// The test hook (docs/web-player.md).
window.facedrive = {
  version: 1,
  errors,
  ready: null,
  // The C++ player's pose for frame `index` of the loaded .fap: weights (index-aligned with the AFM's
  // targets), names, and the rotations as [x, y, z, w].
  weightsAt(index) {
    if (!state.mapping || !state.sequence) throw new Error('no head or no FAP file loaded');
    const pose = poseOf(index);
    return {
      frame: index,
      weights: Array.from(pose.weights),
      names: state.mapping.targets.map((t) => t.name),
      head_rotation: pose.rotations.head,
      left_eye_rotation: pose.rotations.left_eye,
      right_eye_rotation: pose.rotations.right_eye,
      missing_faps: pose.missing,
    };
  },
  // Shows frame `index` (pausing) and resolves once it has been drawn.
  showFrame(index) {
    setPlaying(false);
    seek(index);
    return new Promise((resolve) => {
      const check = () => {
        if (state.frame === index) requestAnimationFrame(() => resolve(index));
        else state.waiters.push(check);
      };
      state.waiters.push(check);
    });
  },
  appliedWeights: () => state.view.appliedWeights(),
  // Where a neutral feature point ("2.1") is on the canvas, in CSS pixels from its top left.
  projectFdp(name) {
    const p = state.mapping && state.mapping.fdp[name];
    return p ? state.view.project(p) : null;
  },
  currentFrame: () => state.frame,
  play: () => setPlaying(true),
  pause: () => setPlaying(false),
  stats: () => ({
    fps: state.fps,
    rendered: state.rendered,
    frame: state.frame,
    live: state.live ? { ...state.live.stats, session: state.live.session, received: state.live.received.slice(), latencies_ms: state.latencies.slice() } : null,
  }),
};

window.facedrive.ready = main().catch((e) => showError(e.message || String(e)));
