/**
 * The WebSocket to the ground station: says hello with the page's token, parses text messages
 * and binary frames, and reconnects with exponential backoff whenever the socket closes.
 *
 *   const c = new Connection(token, { message: m => ..., frame: f => ..., state: s => ... });
 *   c.send({ op: 'stop', flight: 'f3' });
 */
import { parseFrame, parseServerMessage } from './protocol';
import type { ClientMessage, Frame, Role, ServerMessage } from './protocol';

export type ConnectionState = 'connecting' | 'open' | 'lost';

export interface ConnectionHandlers {
  message(m: ServerMessage): void;
  frame(f: Frame): void;
  state(s: ConnectionState): void;
}

const FIRST_RETRY_MS = 500;
const MAX_RETRY_MS = 8000;

export class Connection {
  role: Role | null = null;
  private socket: WebSocket | null = null;
  private retryMs = FIRST_RETRY_MS;

  constructor(private readonly token: string | null, private readonly on: ConnectionHandlers) {
    this.open();
  }

  /** Sends a message; false (nothing sent) while the socket is not open. */
  send(m: ClientMessage): boolean {
    if (!this.socket || this.socket.readyState !== WebSocket.OPEN) return false;
    this.socket.send(JSON.stringify(m));
    return true;
  }

  private open() {
    const scheme = location.protocol === 'https:' ? 'wss:' : 'ws:';
    const socket = new WebSocket(`${scheme}//${location.host}/ws`);
    socket.binaryType = 'arraybuffer';
    this.socket = socket;
    this.on.state('connecting');
    socket.onopen = () => {
      this.send(this.token ? { op: 'hello', token: this.token } : { op: 'hello' });
    };
    socket.onmessage = (e: MessageEvent<string | ArrayBuffer>) => {
      if (typeof e.data === 'string') {
        const m = parseServerMessage(e.data);
        if (!m) return;
        if (m.op === 'welcome') {
          this.role = m.role;
          this.retryMs = FIRST_RETRY_MS;
          this.on.state('open');
        }
        this.on.message(m);
      } else {
        const f = parseFrame(e.data);
        if (f) this.on.frame(f);
      }
    };
    socket.onclose = () => {
      if (this.socket !== socket) return;
      this.socket = null;
      this.role = null;
      this.on.state('lost');
      window.setTimeout(() => this.open(), this.retryMs);
      this.retryMs = Math.min(this.retryMs * 2, MAX_RETRY_MS);
    };
  }
}
