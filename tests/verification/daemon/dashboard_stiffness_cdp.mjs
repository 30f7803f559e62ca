// Opens the dashboard of a daemon with a live twin in Debian's headless chromium, waits
// until the page has drawn the twin's state (the simulation queue's case line), then
// reports the reduced-stiffness flags (text, rendered or not), the case line's text, any
// element inside it, any JavaScript dialog and whether a handler set window.pwned (a case
// name with markup must show as text, never run). Prints one JSON line.
// usage: node --experimental-websocket dashboard_stiffness_cdp.mjs URL USER_DATA_DIR
import { launch } from './cdp.mjs';

const [url, profile] = process.argv.slice(2);
const { chrome, openPage, onEvent, sleep } = await launch({ profile, timeoutMs: 120000 });
const dialogs = [];
onEvent((m) => { if (m.method === 'Page.javascriptDialogOpening') dialogs.push(m.params.message); });
const { page, evaluate, waitFor } = await openPage();
await page('Page.enable');
await page('Page.navigate', { url });
await waitFor(`document.getElementById('sim-case').textContent.startsWith('case ')`, 'the twin case line',
  { seen: `document.getElementById('sim-case').textContent` });
await sleep(2000);  // an onerror handler would have fired by then
const seen = await evaluate(`(() => ({ ok: true,
  stiffness_flags: [...document.querySelectorAll('.stiffness-flag')].map(e => e.textContent),
  stiffness_flags_shown: [...document.querySelectorAll('.stiffness-flag')].map(e => !e.hidden && e.getClientRects().length > 0),
  sim_case: document.getElementById('sim-case').textContent,
  elements_in_case: document.getElementById('sim-case').children.length,
  pwned: window.pwned === undefined ? null : String(window.pwned) }))()`);
seen.dialogs = dialogs;
console.log(JSON.stringify(seen));
chrome.kill('SIGKILL');
process.exit(0);
