// Drives Debian's headless chromium over the DevTools protocol (Node 20's built-in
// WebSocket, no npm packages) against the daemon's dashboard while a replay streams:
// checks that live numbers appear and change, by server-sent events and, on a second
// page without EventSource, by polling; then fills the run form and clicks "start run"
// and "stop run" with real mouse events, and waits for the run to show up in the runs
// table; then clicks the link to the session's report and reads the figures of the page
// it leads to. Prints one JSON line with what it saw; exits non-zero on failure, with a
// message naming what it waited for and what it saw last. Every wait is for a condition
// with a deadline (cdp.mjs), none for a fixed time. The replay of the sample session
// lasts 46 s at --speed 1, so what needs frames flowing comes first.
// usage: node --experimental-websocket dashboard_cdp.mjs URL USER_DATA_DIR
import { launch } from './cdp.mjs';

const [url, profile] = process.argv.slice(2);
const { chrome, fail, openPage } = await launch({ profile, timeoutMs: 300000 });
const { page, evaluate, waitFor } = await openPage();
await page('Page.enable');
await page('Page.navigate', { url });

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

const text = (sel) => `(document.querySelector('${sel}') || {}).textContent`;
const frames1 = Number(await waitFor(`Number(${text('#live-frames')}) > 0 && ${text('#live-frames')}`,
  'live frames above 0', { seen: text('#live-frames') }));
const rms1 = await waitFor(text('#vector-rms'), 'vector RMS');
const psdPoints = await waitFor(`window.pdrigPlots.trace.graph && window.pdrigPlots.trace.graph.numColumns() - 1`, 'trace plot');
// The count grows as the replay streams (6400 frames/s): wait for it to pass frames1.
const frames2 = Number(await waitFor(`Number(${text('#live-frames')}) > ${frames1} && ${text('#live-frames')}`,
  `the live frame count to grow past ${frames1}`, { seen: text('#live-frames') }));
const rms2 = await evaluate(text('#vector-rms'));
const rate = await waitFor(text('#sensors .measured-rate'), 'measured rate');
// The page says "server-sent events" while events arrive (the last one < 1.5 s ago) and
// "polling" otherwise; a loaded machine can hold events back for more than 1.5 s, so
// wait for the events' word rather than read whichever shows at one instant.
const transport = await waitFor(`${text('#live-transport')} === 'live: server-sent events' && ${text('#live-transport')}`,
  'the live transport to read "live: server-sent events"', { seen: text('#live-transport') });

// Fallback: a page without EventSource (removed before the page's script runs) polls
// and still shows live numbers that change. Closed afterwards: the run is made on the
// first page, the only one open again.
const { page: plainPage, evaluate: plain, waitFor: plainWaitFor, close: closePlain } = await openPage();
await plainPage('Page.enable');
await plainPage('Page.addScriptToEvaluateOnNewDocument', { source: 'delete window.EventSource;' });
await plainPage('Page.navigate', { url });
const pollFrames1 = Number(await plainWaitFor(`Number(${text('#live-frames')}) > 0 && ${text('#live-frames')}`,
  'live frames above 0 on the page without EventSource', { seen: text('#live-frames') }));
const pollFrames2 = Number(await plainWaitFor(`Number(${text('#live-frames')}) > ${pollFrames1} && ${text('#live-frames')}`,
  `the polled live frame count to grow past ${pollFrames1}`, { seen: text('#live-frames') }));
const pollTransport = await plain(text('#live-transport'));
const pollHasEventSource = await plain(`'EventSource' in window`);
await closePlain();

await typeInto('run-label', 'browser-run');
await typeInto('run-speed', '450');
await typeInto('run-fill', '87');
await click('run-start');
// The runs table (from /api/status): label, state and the sample count as of the
// recorder's last flush (7th cell). Stop once the open run has 1 s of frames (6400) in
// the file, so the report below has them whether or not the flush after the stop came yet.
const runRow = (state) => `[...document.querySelectorAll('#runs tbody tr')].find(r => r.textContent.includes('browser-run') && r.textContent.includes('${state}'))`;
const runsSeen = `[...document.querySelectorAll('#runs tbody tr')].map(r => r.textContent)`;
await waitFor(`!!${runRow('open')}`, 'the open run in the table', { seen: runsSeen });
await waitFor(`(() => { const r = ${runRow('open')}; return !!r && Number(r.cells[6].textContent) >= 6400; })()`,
  'the open run to have 6400 frames flushed to the file', { seen: runsSeen });
await click('run-stop');
await waitFor(`!!${runRow('done')}`, 'the stopped run in the table', { seen: runsSeen });

// Follow the dashboard's link to the report of this session (a real click) and read
// the figures of the page the daemon serves there.
const reportHref = await evaluate(`document.getElementById('report-link').getAttribute('href')`);
await click('report-link');
await waitFor(`location.pathname === '/report' && document.querySelectorAll('figure').length > 0`, 'the report page',
  { seen: `location.href + ': ' + document.title + ': ' + document.body.textContent.slice(0, 300)` });
const reportUrl = await evaluate('location.href');
const reportTitle = await evaluate('document.title');
const reportFigures = await evaluate(`[...document.querySelectorAll('figure')].map(f => f.id)`);

console.log(JSON.stringify({ ok: true, frames1, frames2, rms1, rms2, trace_lines: psdPoints, measured_rate: rate, transport,
  report_href: reportHref, report_url: reportUrl, report_title: reportTitle, report_figures: reportFigures,
  poll_frames1: pollFrames1, poll_frames2: pollFrames2, poll_transport: pollTransport,
  poll_has_event_source: pollHasEventSource }));
chrome.kill('SIGKILL');
process.exit(0);
