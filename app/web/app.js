// pdrig dashboard: live data and status arrive as server-sent events from
// /api/events (live ~4 Hz, status ~1 Hz); when no event has come for 1.5 s (no
// EventSource, stream refused or broken) it polls /api/status (1 Hz) and /api/live
// (4 Hz) instead, until events flow again. It lists /api/sessions (0.2 Hz), draws the
// time trace and the PSD as SVG polylines, starts/stops runs through POST /api/runs/*
// and links to each session's report (/report?session=).
// Vanilla JS, no external resources, no build step. A token (when the daemon needs
// one) is taken from ?token= and sent as "Authorization: Bearer".
'use strict';
const token = new URLSearchParams(location.search).get('token');
const headers = token ? { Authorization: 'Bearer ' + token } : {};
const colours = ['#c00', '#070', '#00c'];
let selected = null;
let source = null;    // EventSource on /api/events for the selected sensor
let lastEvent = 0;    // Date.now() of the last server-sent event
const eventsFresh = () => Date.now() - lastEvent < 1500;

function $(id) { return document.getElementById(id); }
function fmt(v, d = 4) { return v === null || v === undefined ? '–' : Number(v).toPrecision(d); }
async function getJson(path) {
  const r = await fetch(path, { headers });
  if (!r.ok) throw new Error(path + ': ' + r.status);
  return r.json();
}

function polyline(svg, xs, ys, colour, xmin, xmax, ymin, ymax) {
  const w = 600, h = 200, pts = [];
  for (let i = 0; i < xs.length; i++) {
    const x = (xs[i] - xmin) / (xmax - xmin || 1) * w;
    const y = h - (ys[i] - ymin) / (ymax - ymin || 1) * h;
    if (isFinite(x) && isFinite(y)) pts.push(x.toFixed(1) + ',' + y.toFixed(1));
  }
  const p = document.createElementNS('http://www.w3.org/2000/svg', 'polyline');
  p.setAttribute('points', pts.join(' '));
  p.setAttribute('fill', 'none');
  p.setAttribute('stroke', colour);
  p.setAttribute('stroke-width', '1');
  svg.appendChild(p);
}

function drawLive(live) {
  const n = live.axes.length, frames = live.trace.length / n;
  const trace = $('trace'), psd = $('psd');
  trace.replaceChildren();
  psd.replaceChildren();
  let lo = Infinity, hi = -Infinity;
  for (const v of live.trace) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  const xs = Array.from({ length: frames }, (_, k) => k);
  for (let a = 0; a < n; a++) {
    const ys = xs.map(k => live.trace[k * n + a]);
    polyline(trace, xs, ys, colours[a], 0, frames - 1, lo, hi);
  }
  if (live.psd_frequency_hz.length) {
    let plo = Infinity, phi = -Infinity;
    const logs = live.psd.map(axis => axis.map(v => Math.log10(Math.max(v, 1e-30))));
    for (const axis of logs) for (const v of axis) { plo = Math.min(plo, v); phi = Math.max(phi, v); }
    const f = live.psd_frequency_hz;
    logs.forEach((axis, a) => polyline(psd, f, axis, colours[a], f[0], f[f.length - 1], plo, phi));
  }
  const rows = live.axes.map((ax, a) => `<tr><th>${ax}</th><td class="rms" data-axis="${ax}">${fmt(live.rms[a])}</td></tr>`);
  rows.push(`<tr><th>vector</th><td id="vector-rms">${fmt(live.vector_rms)}</td></tr>`);
  rows.push(`<tr><th>frames</th><td id="live-frames">${live.frames_total}</td></tr>`);
  $('rms').tBodies[0].innerHTML = rows.join('');
}

function reportUrl(name) {
  return '/report?session=' + encodeURIComponent(name) + (token ? '&token=' + encodeURIComponent(token) : '');
}
function baseName(path) { return path.split('/').pop(); }

function drawSessions(list) {
  $('sessions').tBodies[0].innerHTML = list.sessions.map(s =>
    `<tr data-session="${s.name}"><th>${s.name}${s.live ? ' (recording)' : ''}</th><td>${s.size_bytes}</td>` +
    `<td>${s.modified_utc.slice(0, 19)}</td><td><a class="session-report" href="${reportUrl(s.name)}">report</a></td></tr>`).join('');
}

function drawStatus(st) {
  $('session').textContent = st.session_file || '(no file)';
  if (st.session_file) $('report-link').href = reportUrl(baseName(st.session_file));
  $('recorder').textContent = 'recorder: ' + st.recorder;
  const sel = $('sensor-select');
  if (sel.options.length !== st.sensors.length) {
    sel.replaceChildren(...st.sensors.map(s => new Option(s.id, s.id)));
    selected = selected || (st.sensors[0] && st.sensors[0].id);
    sel.value = selected;
    if (!source) openEvents();
  }
  $('sensors').tBodies[0].innerHTML = st.sensors.map(s => {
    const gaps = Object.entries(s.gaps).filter(([, v]) => v > 0).map(([k, v]) => k + ' ' + v).join(', ') || '0';
    return `<tr data-sensor="${s.id}"><th>${s.id}</th><td>${s.sample_rate_hz}</td><td class="measured-rate">${fmt(s.measured_rate_hz, 6)}</td>` +
      `<td class="frames">${s.frames_received}</td><td>${s.frames_recorded}</td><td>${s.lost_samples}</td><td>${gaps}</td><td>${s.queue_bytes}</td></tr>`;
  }).join('');
  $('runs').tBodies[0].innerHTML = st.runs.map(r =>
    `<tr><td>${r.index}</td><th class="run-label">${r.label}</th><td>${r.sensor_id}</td><td>${fmt(r.speed_rpm)}</td>` +
    `<td>${r.filling_rate === null ? '–' : fmt(r.filling_rate * 100, 3) + ' %'}</td><td>${r.first_sample}</td>` +
    `<td>${r.sample_count}</td><td class="${r.open ? 'open' : ''}">${r.open ? 'open' : 'done'}</td></tr>`).join('');
  const open = st.runs.filter(r => r.open);
  $('current-run').textContent = open.length ? 'open: ' + open.map(r => r.label + ' (' + r.sensor_id + ')').join(', ') : 'no open run';
}

function withToken(path) { return token ? path + '&token=' + encodeURIComponent(token) : path; }
function openEvents() {
  if (source) source.close();
  source = null;
  if (!window.EventSource || !selected) return;
  source = new EventSource(withToken('/api/events?sensor=' + encodeURIComponent(selected)));
  source.addEventListener('live', e => { lastEvent = Date.now(); drawLive(JSON.parse(e.data)); showTransport(); });
  source.addEventListener('status', e => { lastEvent = Date.now(); drawStatus(JSON.parse(e.data)); });
}
function showTransport() {
  $('live-transport').textContent = eventsFresh() ? 'live: server-sent events' : 'live: polling';
}

async function postRun(action) {
  const body = action === 'stop' ? {} : {
    label: $('run-label').value,
    speed_rpm: parseFloat($('run-speed').value),
    filling_rate: parseFloat($('run-fill').value) / 100,
    particle_material: $('run-material').value,
    particle_diameter_m: parseFloat($('run-diameter').value) / 1000,
  };
  for (const k of Object.keys(body)) if (typeof body[k] === 'number' && !isFinite(body[k])) body[k] = null;
  const r = await fetch('/api/runs/' + action, {
    method: 'POST', headers: Object.assign({ 'Content-Type': 'application/json' }, headers), body: JSON.stringify(body),
  });
  const j = await r.json();
  $('run-message').textContent = r.ok ? '' : j.error;
  pollStatus(true);
}

async function pollStatus(force = false) {
  if (eventsFresh() && !force) return;
  try { drawStatus(await getJson('/api/status')); } catch (e) { $('recorder').textContent = String(e); }
}
async function pollSessions() {
  try { drawSessions(await getJson('/api/sessions')); } catch (e) { /* next poll */ }
}
async function pollLive() {
  showTransport();
  if (!selected || eventsFresh()) return;
  try { drawLive(await getJson('/api/live?sensor=' + encodeURIComponent(selected))); } catch (e) { /* next poll */ }
}

$('sensor-select').addEventListener('change', e => { selected = e.target.value; lastEvent = 0; openEvents(); pollLive(); });
$('run-start').addEventListener('click', () => postRun('start'));
$('run-stop').addEventListener('click', () => postRun('stop'));
pollStatus();
pollSessions();
setInterval(pollStatus, 1000);
setInterval(pollSessions, 5000);
setInterval(pollLive, 250);
