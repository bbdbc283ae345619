// The page's link to `milabot twin`: the session token from the page URL, the token-guarded
// JSON routes, and the relay WebSocket (JSON messages, docs/twin.md "Relay messages").

export const token = new URLSearchParams(location.search).get('token') ?? '';

export async function getJSON(path) {
  const r = await fetch(`${path}?token=${encodeURIComponent(token)}`, { cache: 'no-store' });
  if (r.status === 404) return null;
  if (!r.ok) throw new Error(`${path}: ${r.status} ${(await r.text()).trim()}`);
  return r.json();
}

export class Relay {
  constructor() {
    this.handlers = new Map();
    this.ws = null;
    this.open = false;
    this.queue = [];
  }

  on(type, fn) {
    if (!this.handlers.has(type)) this.handlers.set(type, []);
    this.handlers.get(type).push(fn);
  }

  emit(msg) {
    for (const fn of this.handlers.get(msg.type) ?? []) fn(msg);
    for (const fn of this.handlers.get('*') ?? []) fn(msg);
  }

  connect() {
    const proto = location.protocol === 'https:' ? 'wss' : 'ws';
    const ws = new WebSocket(`${proto}://${location.host}/ws?token=${encodeURIComponent(token)}`);
    this.ws = ws;
    ws.onopen = () => {
      this.open = true;
      this.emit({ type: 'connection', open: true });
      for (const m of this.queue.splice(0)) ws.send(m);
    };
    ws.onmessage = (e) => {
      let msg;
      try { msg = JSON.parse(e.data); } catch { return; }
      this.emit(msg);
    };
    ws.onclose = () => {
      this.open = false;
      this.emit({ type: 'connection', open: false });
      setTimeout(() => this.connect(), 1500);
    };
  }

  send(msg) {
    const text = JSON.stringify(msg);
    if (this.open) this.ws.send(text); else this.queue.push(text);
  }
}
