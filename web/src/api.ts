/**
 * The server's HTTP API (server/PROTOCOL.md): one function per route. Failures throw an Error
 * whose message names the request and the server's reason, ready to show to the user. Scene
 * maps, map images and point clouds are cached: they do not change while the server runs.
 */
import type {
  AgentInfo, ComparisonDetail, ComparisonSummary, Config, EpisodeDetail, EpisodeFilter,
  EpisodeSummary, LineCheck, SceneEntry, SceneMap,
} from './protocol';

let operatorToken: string | null = null;

/**
 * The page's operator token, sent with every request as "Authorization: Bearer": the server
 * lets only an operator make it generate a scene that is not in its cache.
 */
export function setToken(token: string | null) {
  operatorToken = token;
}

async function request(path: string): Promise<Response> {
  const headers = operatorToken ? { Authorization: `Bearer ${operatorToken}` } : undefined;
  let response: Response;
  try {
    response = await fetch(path, { headers });
  } catch (e) {
    throw new Error(`GET ${path}: ${(e as Error).message}`);
  }
  if (!response.ok) {
    let reason = response.statusText;
    try {
      const body = (await response.json()) as { message?: string };
      if (body.message) reason = body.message;
    } catch {
      // Not the JSON error of PROTOCOL.md; the status text is all there is.
    }
    throw new Error(`GET ${path}: ${response.status} ${reason}`);
  }
  return response;
}

async function json<T>(path: string): Promise<T> {
  return (await (await request(path)).json()) as T;
}

function cached<T>(cache: Map<string, Promise<T>>, key: string, load: () => Promise<T>): Promise<T> {
  let p = cache.get(key);
  if (!p) {
    p = load();
    cache.set(key, p);
    p.catch(() => cache.delete(key));  // let a later call retry
  }
  return p;
}

const maps = new Map<string, Promise<SceneMap>>();
const images = new Map<string, Promise<HTMLImageElement>>();
const clouds = new Map<string, Promise<Float32Array>>();

export const config = () => json<Config>('/api/config');
export const scenes = () => json<SceneEntry[]>('/api/scenes');
export const agents = () => json<AgentInfo[]>('/api/agents');

/** The map of a scene; the server loads the scene on first use, which can take seconds. */
export const sceneMap = (scene: string) =>
  cached(maps, scene, () => json<SceneMap>(`/api/scenes/${encodeURIComponent(scene)}/map`));

/** The top-down map image of a scene map, decoded. */
export function mapImage(map: SceneMap): Promise<HTMLImageElement> {
  return cached(images, map.image.url, async () => {
    const blob = await (await request(map.image.url)).blob();
    const image = new Image();
    image.src = URL.createObjectURL(blob);
    await image.decode();
    return image;
  });
}

/** Decimated Gaussian centres, 6 floats per point: x, y, z, r, g, b. */
export const points = (scene: string, max = 30000) =>
  cached(clouds, `${scene}?${max}`, async () => {
    const bytes = await (await request(`/api/scenes/${encodeURIComponent(scene)}/points?max=${max}`))
      .arrayBuffer();
    return new Float32Array(bytes, 0, Math.floor(bytes.byteLength / 4 / 6) * 6);
  });

/** The goal view an image-goal flight with this goal pose is given, as a URL. */
export const viewUrl = (scene: string, x: number, y: number, yaw: number) =>
  `/api/scenes/${encodeURIComponent(scene)}/view?x=${x.toFixed(3)}&y=${y.toFixed(3)}&yaw=${yaw.toFixed(4)}`;

/** Whether the straight segment between two points meets an obstacle in the flight band. */
export function line(scene: string, x0: number, y0: number, x1: number, y1: number) {
  const q = new URLSearchParams(
    { x0: x0.toFixed(3), y0: y0.toFixed(3), x1: x1.toFixed(3), y1: y1.toFixed(3) });
  return json<LineCheck>(`/api/scenes/${encodeURIComponent(scene)}/line?${q}`);
}

/** The JPEG at a viewUrl, fetched with the page's token (the server limits views per client). */
export const view = async (url: string) => (await request(url)).blob();

export function episodes(filter: EpisodeFilter = {}): Promise<EpisodeSummary[]> {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(filter)) if (v) q.set(k, v);
  const s = q.toString();
  return json<EpisodeSummary[]>(`/api/episodes${s ? `?${s}` : ''}`);
}

export const episode = (id: number) => json<EpisodeDetail>(`/api/episodes/${id}`);

/** The recorded view before a step (one of the episode's frame_steps). */
export const frame = async (id: number, step: number) =>
  (await request(`/api/episodes/${id}/frames/${step}`)).blob();

/** The recording as an MCAP file, for Foxglove or Lichtblick (docs/mcap.md). */
export const episodeMcap = async (id: number) =>
  (await request(`/api/episodes/${id}/mcap`)).blob();

export const comparisons = () => json<ComparisonSummary[]>('/api/comparisons');
export const comparison = (cid: string) =>
  json<ComparisonDetail>(`/api/comparisons/${encodeURIComponent(cid)}`);

/** Any same-origin resource (the map image for an SVG export) as a data URL. */
export async function dataUrl(path: string): Promise<string> {
  const blob = await (await request(path)).blob();
  return new Promise((resolve, reject) => {
    const reader = new FileReader();
    reader.onload = () => resolve(reader.result as string);
    reader.onerror = () => reject(new Error(`reading ${path}: ${reader.error?.message}`));
    reader.readAsDataURL(blob);
  });
}
