// The DevTools-protocol plumbing both dashboard drivers share (Node 20's built-in
// WebSocket, no npm packages): starts Debian's headless chromium on a fresh profile,
// connects to its browser endpoint and opens one page target.
// launch({ profile, args, timeoutMs }) -> { chrome, send, fail, sleep, openPage }
//   send(method, params, sessionId): one protocol call; rejects on a protocol error.
//   fail(msg): prints {"ok": false, "error": msg}, kills chromium, exits 1 (also after timeoutMs).
//   openPage(): a new about:blank target -> { page(method, params), evaluate(expr) }.
import { spawn } from 'node:child_process';

export async function launch({ profile, args = [], timeoutMs }) {
  const chrome = spawn('/usr/bin/chromium', [
    '--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
    '--disable-sync', '--no-first-run', '--disable-extensions', ...args, '--remote-debugging-port=0',
    '--user-data-dir=' + profile, 'about:blank'], { stdio: ['ignore', 'ignore', 'pipe'] });
  const fail = (msg) => { console.log(JSON.stringify({ ok: false, error: msg })); chrome.kill('SIGKILL'); process.exit(1); };
  setTimeout(() => fail('timeout'), timeoutMs).unref();

  const wsUrl = await new Promise((resolve) => {
    let buf = '';
    chrome.stderr.on('data', (d) => {
      buf += d;
      const m = buf.match(/DevTools listening on (ws:\/\/\S+)/);
      if (m) resolve(m[1]);
    });
  });
  const ws = new WebSocket(wsUrl);
  await new Promise((r) => ws.addEventListener('open', r));
  let nextId = 1;
  const pending = new Map();
  ws.addEventListener('message', (ev) => {
    const msg = JSON.parse(ev.data);
    if (msg.id && pending.has(msg.id)) {
      const { resolve, reject } = pending.get(msg.id);
      pending.delete(msg.id);
      msg.error ? reject(new Error(JSON.stringify(msg.error))) : resolve(msg.result);
    }
  });
  const send = (method, params = {}, sessionId) => new Promise((resolve, reject) => {
    const id = nextId++;
    pending.set(id, { resolve, reject });
    ws.send(JSON.stringify({ id, method, params, sessionId }));
  });
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
  const openPage = async () => {
    const { targetId } = await send('Target.createTarget', { url: 'about:blank' });
    const { sessionId } = await send('Target.attachToTarget', { targetId, flatten: true });
    const page = (m, p) => send(m, p, sessionId);
    const evaluate = async (expr) => (await page('Runtime.evaluate', { expression: expr, returnByValue: true })).result.value;
    return { page, evaluate };
  };
  return { chrome, send, fail, sleep, openPage };
}
