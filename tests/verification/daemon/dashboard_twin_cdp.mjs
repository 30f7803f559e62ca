// Drives Debian's headless chromium over the DevTools protocol (Node 20's built-in
// WebSocket) against the dashboard of a daemon with a live twin while a run is open at
// a simulated point: waits until the PSD plot shows the simulated series next to the
// measured one, the simulation queue lists the points as done and the study table has
// simulated cells, then takes a screenshot (PNG) and prints one JSON line with what the
// page shows (legend, axis labels, plot box in CSS pixels, table texts, the reduced-stiffness
// flags and whether they are rendered). The pixels of
// the screenshot are checked by the C++ test (inspect_dashboard_png.py).
// usage: node --experimental-websocket dashboard_twin_cdp.mjs URL USER_DATA_DIR SCREENSHOT.png
import { writeFileSync } from 'node:fs';
import { launch } from './cdp.mjs';

const [url, profile, shot] = process.argv.slice(2);
const { chrome, openPage } = await launch({
  profile, args: ['--hide-scrollbars', '--window-size=1400,1000'], timeoutMs: 300000 });
const { page, evaluate, waitFor } = await openPage();
await page('Page.enable');
await page('Emulation.setDeviceMetricsOverride', { width: 1400, height: 1000, deviceScaleFactor: 1, mobile: false });
await page('Page.navigate', { url });
// What the page shows of the runs, the study and the queue, for a wait's failure message.
const tables = `JSON.stringify({ runs: [...document.querySelectorAll('#runs tbody tr')].map(r => r.textContent),
  study: [...document.querySelectorAll('#study td')].map(c => c.textContent),
  queue: [...document.querySelectorAll('#sim-queue tbody tr')].map(r => r.textContent) })`;

// The simulated series has values: the overlay is drawn.
await waitFor(`(() => { const g = window.pdrigPlots.psd.graph; if (!g) return false;
  let n = 0; for (let r = 0; r < g.numRows(); r++) if (g.getValue(r, 2) > 0) n++; return n > 10; })()`, 'simulated PSD',
  { seen: tables });
await waitFor(`[...document.querySelectorAll('#sim-queue tbody tr')].filter(r => r.classList.contains('done')).length >= 2`,
  'done points', { seen: tables });
await waitFor(`[...document.querySelectorAll('#study td.study-cell')].some(c => /^[0-9.e+-]+ \\/ [0-9.e+-]+$/.test(c.textContent.trim()))`,
  'a study cell measured / simulated', { ms: 90000, seen: tables });
// The simulated RMS and the note that names the run come with the same live update as
// the overlay: wait for them rather than for a fixed time.
await waitFor(`document.querySelectorAll('#rms td.sim-rms').length === 3 &&
  document.getElementById('sim-note').textContent.includes('(run ')`, 'the simulated RMS and its note',
  { seen: `document.getElementById('sim-note').textContent` });
const seen = await evaluate(`(() => {
  const g = window.pdrigPlots.psd.graph, box = document.getElementById('psd').getBoundingClientRect();
  let measured = 0, simulated = 0;
  for (let r = 0; r < g.numRows(); r++) { if (g.getValue(r, 1) > 0) measured++; if (g.getValue(r, 2) > 0) simulated++; }
  const text = (sel) => [...document.querySelectorAll(sel)].map(e => e.textContent.trim());
  return { ok: true, labels: g.getLabels(), measured_points: measured, simulated_points: simulated,
    legend: document.getElementById('psd-legend').textContent,
    psd_xlabel: text('#psd .dygraph-xlabel'), psd_ylabel: text('#psd .dygraph-ylabel'),
    trace_xlabel: text('#trace .dygraph-xlabel'), trace_ylabel: text('#trace .dygraph-ylabel'),
    psd_ticks: text('#psd .dygraph-axis-label-x').length, psd_yticks: text('#psd .dygraph-axis-label-y').length,
    logscale: g.getOption('logscale'), measured_dashed: JSON.stringify(g.getOption('strokePattern', 'measured')),
    simulated_pattern: JSON.stringify(g.getOption('strokePattern', 'simulated')),
    psd_box: [box.x, box.y, box.width, box.height],
    sim_rms: text('#rms td.sim-rms'), sim_note: document.getElementById('sim-note').textContent,
    queue: text('#sim-queue tbody tr'), study: text('#study td.study-cell'),
    study_head: text('#study thead th'), runs: text('#runs tbody tr'),
    stiffness_flags: text('.stiffness-flag'),
    stiffness_flags_shown: [...document.querySelectorAll('.stiffness-flag')].map(e => !e.hidden && e.getClientRects().length > 0) };
})()`);
const { data } = await page('Page.captureScreenshot', { format: 'png' });
writeFileSync(shot, Buffer.from(data, 'base64'));
console.log(JSON.stringify(seen));
chrome.kill('SIGKILL');
process.exit(0);
