// pdrig dashboard: live data and status arrive as server-sent events from
// /api/events (live ~4 Hz, status ~1 Hz, sim on every point change); when no event
// has come for 1.5 s (no EventSource, stream refused or broken) it polls /api/status
// (1 Hz), /api/live (4 Hz) and /api/sim (0.5 Hz) instead, until events flow again. It
// lists /api/sessions (0.2 Hz), draws the time trace and the PSD with the simulated PSD
// of the open run's point (plots.js, dygraphs), the RMS measured and simulated, the
// study table and the simulation queue of the live twin (docs/live-twin.md), flagged when
// its particles run at reduced stiffness, starts and
// stops runs through POST /api/runs/* and links to each session's report.
// No external resources, no build step. A token (when the daemon needs one) is taken
// from ?token= and sent as "Authorization: Bearer".
// Every value from the daemon (labels, ids, file names, errors: all of them can come
// from a sender) enters the page as text: table rows are built as HTML with each value
// through esc(), the one escaping helper, and single fields are set with textContent.
// The daemon's Content-Security-Policy forbids inline script besides.
'use strict';
const token = new URLSearchParams(location.search).get('token');
const headers = token ? { Authorization: 'Bearer ' + token } : {};
const psdPlot = makePsdPlot(document.getElementById('psd'), document.getElementById('psd-legend'));
const tracePlot = makeTracePlot(document.getElementById('trace'), document.getElementById('trace-legend'));
window.pdrigPlots = { psd: psdPlot, trace: tracePlot };  // for the browser test
let driverTeeth = 0;  // from /api/status rig: mesh frequency = teeth x speed / 60
let openRuns = {};    // sensor id -> its open run (status)
let hasTwin = true;
let selected = null;
let source = null;    // EventSource on /api/events for the selected sensor
let lastEvent = 0;    // Date.now() of the last server-sent event
const eventsFresh = () => Date.now() - lastEvent < 1500;

function $(id) { return document.getElementById(id); }
/// Text for HTML content or a quoted attribute: & < > " ' as entities.
function esc(v) {
  return String(v === null || v === undefined ? '' : v).replace(/[&<>"']/g,
    c => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);
}
function fmt(v, d = 4) { return v === null || v === undefined ? '–' : Number(v).toPrecision(d); }
async function getJson(path) {
  const r = await fetch(path, { headers });
  if (!r.ok) throw new Error(path + ': ' + r.status);
  return r.json();
}

function drawLive(live) {
  tracePlot.update(live.trace, live.axes, live.sample_rate_hz);
  const sim = live.simulated;
  const axis = $('axis-select').value;
  const a = Math.max(0, live.axes.indexOf(axis));
  const run = openRuns[live.sensor];
  const mesh = run && run.speed_rpm && driverTeeth ? driverTeeth * run.speed_rpm / 60 : null;
  if (live.psd_frequency_hz.length)
    psdPlot.update(live.psd_frequency_hz, live.psd[a], sim ? sim.psd[a] : null, mesh);
  const rows = live.axes.map((ax, k) => `<tr><th>${esc(ax)}</th><td class="rms" data-axis="${esc(ax)}">${esc(fmt(live.rms[k]))}</td>` +
    `<td class="sim-rms" data-axis="${esc(ax)}">${esc(sim ? fmt(sim.rms[ax]) : '–')}</td></tr>`);
  rows.push(`<tr><th>vector</th><td id="vector-rms">${esc(fmt(live.vector_rms))}</td><td id="sim-vector-rms">${esc(sim ? fmt(sim.rms.vector) : '–')}</td></tr>`);
  rows.push(`<tr><th>frames</th><td id="live-frames">${esc(live.frames_total)}</td><td></td></tr>`);
  $('rms').tBodies[0].innerHTML = rows.join('');
  $('sim-note').textContent = live.simulation === undefined ? '' :
    sim ? `simulated: point ${fmt(sim.speed_rpm)} rpm, ${fmt(sim.filling_rate * 100, 3)} % (run ${sim.run_label})` :
    'simulated: ' + live.simulation;
}

function fill(v) { return v === null || v === undefined ? '–' : fmt(v * 100, 3) + ' %'; }
function axesText(o, d) { return o ? ['x', 'y', 'z'].map(a => fmt(o[a], d)).join(' / ') : '–'; }

// The study table: rows filling rate, columns speed, cells "measured / simulated".
function drawStudy(study) {
  const m = study.measured, s = study.simulated;
  const speeds = [...new Set([...(m ? m.speeds_rpm : []), ...(s ? s.speeds_rpm : [])])].filter(v => v !== null).sort((a, b) => a - b);
  const fills = [...new Set([...(m ? m.filling_rates : []), ...(s ? s.filling_rates : [])])].filter(v => v !== null).sort((a, b) => a - b);
  const cell = (t, rpm, phi) => {
    if (!t) return null;
    const c = t.speeds_rpm.indexOf(rpm), r = t.filling_rates.indexOf(phi);
    return c < 0 || r < 0 ? null : t.cells[r][c];
  };
  const best = (t, rpm) => t ? t.best.find(b => b.speed_rpm === rpm) : undefined;
  $('study').tHead.innerHTML = '<tr><th>filling rate</th>' + speeds.map(v => `<th>${esc(fmt(v))} rpm</th>`).join('') + '</tr>';
  const rows = fills.map(phi => '<tr><th>' + esc(fill(phi)) + '</th>' + speeds.map(rpm => {
    const bm = best(m, rpm), bs = best(s, rpm);
    const named = (b) => b && b.optimum && b.filling_rate === phi;  // the rule of docs/analysis-json.md
    const cls = (named(bm) ? ' best-measured' : '') + (named(bs) ? ' best-simulated' : '');
    return `<td class="study-cell${cls}">${esc(fmt(cell(m, rpm, phi)))} / ${esc(fmt(cell(s, rpm, phi)))}</td>`;
  }).join('') + '</tr>');
  const line = (title, f) => `<tr><th>${esc(title)}</th>` + speeds.map(rpm => `<td>${esc(f(best(m, rpm)))} / ${esc(f(best(s, rpm)))}</td>`).join('') + '</tr>';
  // The server applies the best-filling-rate rule and words the verdict (daq/study_table.hpp).
  rows.push(line('best filling rate', b => b ? b.verdict : '–'));
  rows.push(line('lowest filled point', b => b ? fill(b.filling_rate) : '–'));
  rows.push(line('lowest vs 0 % [dB]', b => b && b.reduction_db !== null ? fmt(b.reduction_db, 3) : '–'));
  rows.push(line('lowest vs 0 % [%]', b => b && b.reduction_percent !== null ? fmt(b.reduction_percent, 3) : '–'));
  $('study').tBodies[0].innerHTML = rows.join('');
}

// The twin's particles at reduced stiffness (GET /api/sim reduced_stiffness, stiffness_scale:
// docs/live-twin.md): flagged beside the simulated RMS and on the study, empty and hidden at 1.
function stiffnessFlag(sim) {
  return sim.reduced_stiffness === true ? `REDUCED STIFFNESS (E x ${Number(Number(sim.stiffness_scale).toPrecision(3))})` : '';
}
function drawSim(sim) {
  $('sim-case').textContent = `case ${sim.case_name} (${sim.case}, digest ${sim.digest}), ${sim.jobs} at once`;
  const flag = stiffnessFlag(sim);
  for (const id of ['sim-stiffness', 'study-stiffness']) { $(id).textContent = flag; $(id).hidden = !flag; }
  $('sim-queue').tBodies[0].innerHTML = sim.points.map(p =>
    `<tr data-point="${esc(p.label)}" class="${esc(p.state)}"><th>${esc(fmt(p.speed_rpm))} rpm, ${esc(fill(p.filling_rate))}</th><td class="state">${esc(p.state)}</td>` +
    `<td><progress max="1" value="${esc(p.progress)}"></progress> ${esc(fmt(p.progress * 100, 3))} %</td>` +
    `<td>${esc(p.eta_s === null ? '–' : fmt(p.eta_s, 3))}</td><td>${esc(p.origin)}</td><td>${esc(p.error || '')}</td></tr>`).join('');
  drawStudy(sim.study);
}

function reportUrl(name) {
  return '/report?session=' + encodeURIComponent(name) + (token ? '&token=' + encodeURIComponent(token) : '');
}
function baseName(path) { return path.split('/').pop(); }

function drawSessions(list) {
  $('sessions').tBodies[0].innerHTML = list.sessions.map(s =>
    `<tr data-session="${esc(s.name)}"><th>${esc(s.name)}${s.live ? ' (recording)' : ''}</th><td>${esc(s.size_bytes)}</td>` +
    `<td>${esc(String(s.modified_utc).slice(0, 19))}</td><td><a class="session-report" href="${esc(reportUrl(s.name))}">report</a></td></tr>`).join('');
}

function drawStatus(st) {
  $('session').textContent = st.session_file || '(no file)';
  if (st.rig) driverTeeth = st.rig.driver_teeth;
  openRuns = {};
  for (const r of st.runs) if (r.open) openRuns[r.sensor_id] = r;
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
    return `<tr data-sensor="${esc(s.id)}"><th>${esc(s.id)}</th><td>${esc(s.sample_rate_hz)}</td><td class="measured-rate">${esc(fmt(s.measured_rate_hz, 6))}</td>` +
      `<td class="frames">${esc(s.frames_received)}</td><td>${esc(s.frames_recorded)}</td><td>${esc(s.lost_samples)}</td><td>${esc(gaps)}</td><td>${esc(s.queue_bytes)}</td></tr>`;
  }).join('');
  $('runs').tBodies[0].innerHTML = st.runs.map(r =>
    `<tr><td>${esc(r.index)}</td><th class="run-label">${esc(r.label)}</th><td>${esc(r.sensor_id)}</td><td>${esc(fmt(r.speed_rpm))}</td>` +
    `<td>${esc(r.filling_rate === null ? '–' : fmt(r.filling_rate * 100, 3) + ' %')}</td><td>${esc(r.first_sample)}</td>` +
    `<td>${esc(r.sample_count)}</td><td class="${r.open ? 'open' : ''}">${r.open ? 'open' : 'done'}</td>` +
    `<td class="run-sim">${esc(r.simulation === undefined ? '–' : r.simulation)}</td>` +
    `<td class="run-rms-error">${esc(r.comparison && !r.comparison.error ? axesText(r.comparison.rms_error_percent, 3) : '–')}</td>` +
    `<td class="run-correlation">${esc(r.comparison && !r.comparison.error ? axesText(r.comparison.log_spectrum_correlation, 3) : '–')}</td></tr>`).join('');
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
  source.addEventListener('sim', e => { lastEvent = Date.now(); drawSim(JSON.parse(e.data)); });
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
async function pollSim() {
  if (!hasTwin || eventsFresh()) return;
  try {
    const r = await fetch('/api/sim', { headers });
    if (r.status === 404) { hasTwin = false; $('twin').hidden = true; return; }
    if (r.ok) drawSim(await r.json());
  } catch (e) { /* next poll */ }
}
async function pollSessions() {
  try { drawSessions(await getJson('/api/sessions')); } catch (e) { /* next poll */ }
}
async function pollLive(force = false) {
  showTransport();
  if (!selected || (eventsFresh() && !force)) return;
  try { drawLive(await getJson('/api/live?sensor=' + encodeURIComponent(selected))); } catch (e) { /* next poll */ }
}

$('sensor-select').addEventListener('change', e => { selected = e.target.value; lastEvent = 0; openEvents(); pollLive(); });
$('axis-select').addEventListener('change', () => pollLive(true));
$('run-start').addEventListener('click', () => postRun('start'));
$('run-stop').addEventListener('click', () => postRun('stop'));
pollStatus();
pollSessions();
fetch('/api/sim', { headers }).then(async r => {
  if (r.status === 404) { hasTwin = false; $('twin').hidden = true; } else if (r.ok) drawSim(await r.json());
}).catch(() => { /* the polls retry */ });
setInterval(pollSim, 2000);
setInterval(pollStatus, 1000);
setInterval(pollSessions, 5000);
setInterval(pollLive, 250);
