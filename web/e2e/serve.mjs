// `skytopia serve` as a child process for the Node tests of web/e2e: started on a free port,
// its URL read from its first stdout line, and stopped with SIGINT.
//
//   const server = startServer(bin, ['serve', '--port', '0', '--db', db]);
//   const url = await server.url;          // http://127.0.0.1:PORT
//   ...
//   await stopServer(server);              // SIGINT; SIGKILL and a throw after 10 s
import { spawn } from 'node:child_process';

/** Starts `serve` and resolves `url` to its URL, read from its first stdout line. */
export function startServer(bin, args) {
  const child = spawn(bin, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  let output = '';
  const url = new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`no URL from serve in 30 s:\n${output}`)), 30000);
    const read = (chunk) => {
      output += chunk;
      const m = /skytopia serve: (http:\/\/127\.0\.0\.1:\d+)/.exec(output);
      if (m) {
        clearTimeout(timer);
        resolve(m[1]);
      }
    };
    child.stdout.on('data', read);
    child.stderr.on('data', (chunk) => (output += chunk));
    child.on('exit', (code) => reject(new Error(`serve exited (${code}) before listening:\n${output}`)));
  });
  const exited = new Promise((resolve) => child.on('exit', (code, signal) => resolve(code ?? signal)));
  return { child, url, exited };
}

/** SIGINT, then waits up to 10 s for the server to exit. */
export async function stopServer(server) {
  if (server.child.exitCode !== null || server.child.signalCode !== null) return;
  server.child.kill('SIGINT');
  const result = await Promise.race([server.exited, new Promise((r) => setTimeout(() => r('timeout'), 10000))]);
  if (result === 'timeout') {
    server.child.kill('SIGKILL');
    throw new Error('serve did not exit within 10 s of SIGINT');
  }
}
