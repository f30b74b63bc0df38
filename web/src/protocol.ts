/**
 * The ground-station protocol as types: every HTTP answer and WebSocket message of
 * server/PROTOCOL.md, and the binary frame header. The constants both sides share (frame magic,
 * header size, op names, modes, terminations, speed limits) come from server/protocol.json, which
 * is imported, never copied; protocol.test.ts holds these types' keys equal to its "fields".
 */
import constants from '../../server/protocol.json';

export const protocol = constants;

export type Vec2 = [number, number];
export type Vec3 = [number, number, number];
/** Quaternion [w, x, y, z]. */
export type Quat = [number, number, number, number];
export type Mode = 'point' | 'image' | 'free';
export type Role = 'operator' | 'viewer';
export type Termination = 'success' | 'collision' | 'out_of_bounds' | 'timeout' | 'stopped';
export type RecordState = 'in_flight' | 'complete' | 'incomplete';

// ---- HTTP ----------------------------------------------------------------------------------

export interface Config {
  version: string;
  default_scene: string;
  default_agent: string;
  modes: Mode[];
  control_rate_hz: number;
  frame_every: number;
  /** The remote vehicle flights fly (`serve --vehicle dds:NAME`), or '' for the local simulation. */
  vehicle: string;
}

export interface SceneEntry {
  id: string;
  family: string;
  split: string;
}

/** GET /api/scenes/{id}/line: the straight start-goal segment, swept by the drone's body. */
export interface LineCheck {
  blocked: boolean;
  length: number;
}

export interface SceneMap {
  scene: string;
  bounds: { min: Vec3; max: Vec3 };
  altitude: number;
  /** Pixel (u, v) is world (north_west.x + u·mpp, north_west.y − v·mpp). */
  image: { url: string; width: number; height: number; north_west: Vec2; metres_per_pixel: number };
  /** region: nx·ny labels, row-major from cell (0, 0), x fastest; -1 blocked, else the
   * connected region (the planner's moves), so a goal must share its start's label. */
  grid: { origin: Vec2; cell: number; nx: number; ny: number; region: number[] };
}

export interface AgentInfo {
  name: string;
  description: string;
  privileged: boolean;
}

export interface EpisodeSummary {
  id: number;
  episode_id: string;
  scene: string;
  agent: string;
  mode: Mode;
  state: RecordState;
  termination: Termination | '';
  steps: number;
  frames: number;
  started_at: string;
  comparison: string;
}

export interface EpisodeFilter {
  scene?: string;
  agent?: string;
  mode?: string;
  termination?: string;
  comparison?: string;
}

/** An episode as in an episode file. */
export interface EpisodeSpec {
  episode_id: string;
  scene_id: string;
  start_position: Vec3;
  start_yaw: number;
  goals: { position: Vec3; radius: number; yaw: number }[];
  reference_path?: Vec3[];
}

export interface Metrics {
  ne: number;
  min_distance: number;
  success: boolean;
  oracle_success: boolean;
  spl: number;
  path_length: number;
  geodesic_distance: number;
  /** Metres flown before the first contact (the whole path when there was none). */
  contact_free_distance: number;
  /** Seconds to the first contact; null when there was none. */
  time_to_contact: number | null;
}

/** eval's per-episode result. */
export interface EpisodeResult {
  episode_id: string;
  scene_id: string;
  agent: string;
  mode: Mode;
  seed: number;
  termination: Termination;
  steps: number;
  /** Policy queries made. */
  queries: number;
  metrics: Metrics;
  trajectory: Vec3[];
  /** The station's row in its episode store, in the results the station sends and serves. */
  record?: number;
}

/** [step, x, y, z, vx, vy, cmd_vx, cmd_vy, cmd_yaw_rate, yaw, v_forward, v_left]. */
export type StepRow = [
  number, number, number, number, number, number, number, number, number, number, number, number,
];
export const STEP = {
  step: 0, x: 1, y: 2, z: 3, vx: 4, vy: 5, cmdVx: 6, cmdVy: 7, cmdYawRate: 8, yaw: 9,
  vForward: 10, vLeft: 11,
} as const;

export interface EpisodeDetail {
  id: number;
  episode: EpisodeSpec;
  agent: string;
  mode: Mode;
  state: RecordState;
  termination: Termination | '';
  result: EpisodeResult | null;
  comparison: string;
  steps: StepRow[];
  frame_steps: number[];
}

export interface ComparisonSummary {
  comparison: string;
  scene: string;
  mode: Mode;
  agents: string[];
  started_at: string;
}

export interface ComparisonRun {
  id: number;
  agent: string;
  state: RecordState;
  termination: Termination | '';
  result: EpisodeResult | null;
}

export interface ComparisonDetail {
  comparison: string;
  scene: string;
  mode: Mode;
  episode: EpisodeSpec;
  runs: ComparisonRun[];
}

// ---- WebSocket, client to server -----------------------------------------------------------

export interface FlySpec {
  scene: string;
  mode: Mode;
  goal: Vec3;
  goal_yaw?: number;
  /** null: a random free start that reaches the goal. */
  start: Vec3 | null;
  start_yaw?: number;
  seed: number;
  /** 0 = as fast as possible, else min_speed..max_speed × real time. */
  speed: number;
}

export type ClientMessage =
  | { op: 'hello'; token?: string }
  | { op: 'ping' }
  | ({ op: 'fly'; agent: string } & FlySpec)
  | ({ op: 'compare'; agents: string[] } & FlySpec)
  | { op: 'compare'; from: number; agents: string[]; speed: number }
  | { op: 'stop'; flight: string }
  | { op: 'speed'; flight: string; speed: number }
  | { op: 'take_control' };

// ---- WebSocket, server to client -----------------------------------------------------------

export interface Telemetry {
  op: 'telemetry';
  flight: string;
  step: number;
  t: number;
  p: Vec3;
  q: Quat;
  v: Vec3;
  /** [forward, left] in the heading frame. */
  vb: Vec2;
  /** [vx, vy, yaw_rate] in the heading frame. */
  cmd: Vec3;
  clearance: number;
  goal_distance: number;
}

export interface StartedDetail {
  episode: EpisodeSpec;
  agent: string;
  mode: Mode;
  seed: number;
  scene: string;
  comparison: string;
  /** The flight's row in the episode store; absent when nothing records. */
  record?: number;
}

export type EndedDetail = EpisodeResult;

export type FlightEvent =
  | { op: 'event'; flight: string; kind: 'started'; detail: StartedDetail }
  | { op: 'event'; flight: string; kind: 'ended'; detail: EndedDetail }
  | { op: 'event'; flight: string; kind: 'error'; detail: { message: string } };

export type ServerMessage =
  | { op: 'welcome'; role: Role; connection: number; control: number | null }
  /** Which operator connection is in control now (null: none); every client hears each change. */
  | { op: 'control'; holder: number | null }
  | { op: 'pong' }
  | { op: 'flight'; flight: string }
  | { op: 'comparison'; comparison: string; flights: { agent: string; flight: string }[] }
  | { op: 'stopping'; flight: string }
  | { op: 'speed_set'; flight: string }
  | { op: 'path'; flight: string; points: Vec3[] }
  | Telemetry
  | FlightEvent
  | { op: 'error'; message: string; request?: string };

/** A JSON text message as a ServerMessage, or null when it is not one of the server's ops. */
export function parseServerMessage(text: string): ServerMessage | null {
  let value: unknown;
  try {
    value = JSON.parse(text);
  } catch {
    return null;
  }
  if (typeof value !== 'object' || value === null) return null;
  const op = (value as { op?: unknown }).op;
  return typeof op === 'string' && protocol.server_ops.includes(op) ? (value as ServerMessage) : null;
}

// ---- Binary frames -------------------------------------------------------------------------

export interface Frame {
  flight: number;
  step: number;
  /** Wall-clock render time, µs since the Unix epoch. */
  renderUs: number;
  jpeg: Uint8Array;
}

/** The header and JPEG of a binary frame message, or null when it is not one. */
export function parseFrame(data: ArrayBuffer): Frame | null {
  const headerBytes = protocol.frame_header_bytes;
  if (data.byteLength <= headerBytes) return null;
  const view = new DataView(data);
  const magic = protocol.frame_magic;
  for (let k = 0; k < magic.length; ++k)
    if (view.getUint8(k) !== magic.charCodeAt(k)) return null;
  return {
    flight: view.getUint32(4, true),
    step: view.getUint32(8, true),
    renderUs: Number(view.getBigUint64(12, true)),
    jpeg: new Uint8Array(data, headerBytes),
  };
}

/** The number of a flight id "f<N>" (the one frame headers carry), or -1. */
export function flightNumber(id: string): number {
  const m = /^f(\d+)$/.exec(id);
  return m ? Number(m[1]) : -1;
}
