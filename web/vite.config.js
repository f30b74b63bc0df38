// Vite build of the ground-station client into web/dist (served by `skytopia serve --web`).
// `npm run dev` proxies the API and the WebSocket to a running server, SKYTOPIA_URL
// (default http://127.0.0.1:8080); the server checks the WebSocket Origin, so the proxy
// presents the server's own address.
import { defineConfig } from 'vite';

const server = process.env.SKYTOPIA_URL ?? 'http://127.0.0.1:8080';

export default defineConfig({
  base: './',
  server: {
    // src/protocol.ts imports ../server/protocol.json, outside this folder.
    fs: { allow: ['..'] },
    proxy: {
      '/api': server,
      '/ws': {
        target: server.replace(/^http/, 'ws'),
        ws: true,
        configure: (proxy) => proxy.on('proxyReqWs', (req) => req.setHeader('Origin', server)),
      },
    },
  },
  build: { outDir: 'dist', emptyOutDir: true, chunkSizeWarningLimit: 1200 },
});
