// Drives Debian's headless chromium over the DevTools protocol (Node 20's built-in
// WebSocket, no npm packages) against the daemon's dashboard while a replay streams:
// checks that live numbers appear and change, then fills the run form and clicks
// "start run" and "stop run" with real mouse events, and waits for the run to show up
// in the runs table; then clicks the link to the session's report and reads the figures
// of the page it leads to; finally opens the dashboard once more without EventSource
// to see the polling fallback at work. Prints one JSON line with what it saw; exits non-zero on failure.
// usage: node --experimental-websocket dashboard_cdp.mjs URL USER_DATA_DIR
import { launch } from './cdp.mjs';

const [url, profile] = process.argv.slice(2);
const { chrome, fail, sleep, openPage } = await launch({ profile, timeoutMs: 60000 });
const { page, evaluate } = await openPage();
await page('Page.enable');
await page('Page.navigate', { url });

async function waitFor(expr, what, ms = 15000) {
  const end = Date.now() + ms;
  while (Date.now() < end) {
    const v = await evaluate(expr);
    if (v) return v;
    await sleep(100);
  }
  fail('waiting for ' + what);
}
async function click(id) {
  const r = await evaluate(`(() => { const e = document.getElementById('${id}'); e.scrollIntoView({ block: 'center' });
    const b = e.getBoundingClientRect();
    return {x: b.x + b.width / 2, y: b.y + b.height / 2}; })()`);
  for (const type of ['mousePressed', 'mouseReleased'])
    await page('Input.dispatchMouseEvent', { type, x: r.x, y: r.y, button: 'left', clickCount: 1 });
}
async function typeInto(id, text) {
  await evaluate(`(() => { const e = document.getElementById('${id}'); e.focus(); e.select(); })()`);
  await page('Input.insertText', { text });
}

const frames1 = Number(await waitFor(`(document.getElementById('live-frames') || {}).textContent`, 'live frames'));
const rms1 = await waitFor(`(document.getElementById('vector-rms') || {}).textContent`, 'vector RMS');
const psdPoints = await waitFor(`window.pdrigPlots.trace.graph && window.pdrigPlots.trace.graph.numColumns() - 1`, 'trace plot');
await sleep(1500);
const frames2 = Number(await evaluate(`document.getElementById('live-frames').textContent`));
const rms2 = await evaluate(`document.getElementById('vector-rms').textContent`);
const rate = await waitFor(`(document.querySelector('#sensors .measured-rate') || {}).textContent`, 'measured rate');
if (!(frames2 > frames1)) fail(`live frame count did not grow: ${frames1} -> ${frames2}`);
const transport = await evaluate(`document.getElementById('live-transport').textContent`);

await typeInto('run-label', 'browser-run');
await typeInto('run-speed', '450');
await typeInto('run-fill', '87');
await click('run-start');
await waitFor(`[...document.querySelectorAll('#runs tbody tr')].some(r => r.textContent.includes('browser-run') && r.textContent.includes('open'))`, 'open run in the table');
await sleep(600);
await click('run-stop');
await waitFor(`[...document.querySelectorAll('#runs tbody tr')].some(r => r.textContent.includes('browser-run') && r.textContent.includes('done'))`, 'stopped run in the table');

// Follow the dashboard's link to the report of this session (a real click) and read
// the figures of the page the daemon serves there.
await sleep(500);  // > 2 flush intervals: the stopped run is in the file
const reportHref = await evaluate(`document.getElementById('report-link').getAttribute('href')`);
await click('report-link');
await waitFor(`location.pathname === '/report' && document.querySelectorAll('figure').length > 0`, 'the report page', 20000);
const reportUrl = await evaluate('location.href');
const reportTitle = await evaluate('document.title');
const reportFigures = await evaluate(`[...document.querySelectorAll('figure')].map(f => f.id)`);

// Fallback: a page without EventSource (removed before the page's script runs) polls
// and still shows live numbers that change.
const { page: plainPage, evaluate: plain } = await openPage();
await plainPage('Page.enable');
await plainPage('Page.addScriptToEvaluateOnNewDocument', { source: 'delete window.EventSource;' });
await plainPage('Page.navigate', { url });
let pollFrames1 = NaN, pollFrames2 = NaN, pollTransport = '';
for (let end = Date.now() + 15000; !(pollFrames1 > 0) && Date.now() < end; await sleep(100))
  pollFrames1 = Number(await plain(`(document.getElementById('live-frames') || {}).textContent`));
await sleep(1500);
pollFrames2 = Number(await plain(`(document.getElementById('live-frames') || {}).textContent`));
pollTransport = await plain(`document.getElementById('live-transport').textContent`);
const pollHasEventSource = await plain(`'EventSource' in window`);
console.log(JSON.stringify({ ok: true, frames1, frames2, rms1, rms2, trace_lines: psdPoints, measured_rate: rate, transport,
  report_href: reportHref, report_url: reportUrl, report_title: reportTitle, report_figures: reportFigures,
  poll_frames1: pollFrames1, poll_frames2: pollFrames2, poll_transport: pollTransport,
  poll_has_event_source: pollHasEventSource }));
chrome.kill('SIGKILL');
process.exit(0);
