// The TypeScript types of protocol.ts against server/protocol.json's "fields", the list the C++
// side is tested against too (tests/server/station/ground_station_test.cpp). Each `Record<keyof T, true>`
// below must name exactly T's keys or `tsc` (npm run build) fails; the test then holds those keys
// equal to the schema's, so a field added, renamed or dropped on either side fails here.
import { describe, expect, it } from 'vitest';

import {
  protocol, STEP,
  type AgentInfo, type ComparisonDetail, type ComparisonRun, type ComparisonSummary, type Config,
  type EpisodeDetail, type EpisodeResult, type EpisodeSummary, type FlightEvent, type LineCheck,
  type Metrics, type SceneEntry, type ServerMessage, type StartedDetail, type Telemetry,
} from './protocol';

type Op<K extends ServerMessage['op']> = Extract<ServerMessage, { op: K }>;
type Keys<T> = Record<keyof T, true>;
type ComparisonFlight = Op<'comparison'>['flights'][number];
type ErrorDetail = Extract<FlightEvent, { kind: 'error' }>['detail'];

const welcome: Keys<Op<'welcome'>> = { op: true, role: true, connection: true, control: true };
const control: Keys<Op<'control'>> = { op: true, holder: true };
const pong: Keys<Op<'pong'>> = { op: true };
const flight: Keys<Op<'flight'>> = { op: true, flight: true };
const comparison: Keys<Op<'comparison'>> = { op: true, comparison: true, flights: true };
const comparisonFlight: Keys<ComparisonFlight> = { agent: true, flight: true };
const stopping: Keys<Op<'stopping'>> = { op: true, flight: true };
const speedSet: Keys<Op<'speed_set'>> = { op: true, flight: true };
const path: Keys<Op<'path'>> = { op: true, flight: true, points: true };
const telemetry: Keys<Telemetry> = {
  op: true, flight: true, step: true, t: true, p: true, q: true, v: true, vb: true, cmd: true,
  clearance: true, goal_distance: true,
};
const event: Keys<FlightEvent> = { op: true, flight: true, kind: true, detail: true };
const started: Keys<StartedDetail> = {
  episode: true, agent: true, mode: true, seed: true, scene: true, comparison: true, record: true,
};
const errorDetail: Keys<ErrorDetail> = { message: true };
const error: Keys<Op<'error'>> = { op: true, message: true, request: true };
const config: Keys<Config> = {
  version: true, default_scene: true, default_agent: true, modes: true, control_rate_hz: true,
  frame_every: true, vehicle: true,
};
const sceneEntry: Keys<SceneEntry> = { id: true, family: true, split: true };
const lineCheck: Keys<LineCheck> = { blocked: true, length: true };
const agent: Keys<AgentInfo> = { name: true, description: true, privileged: true };
const episodeSummary: Keys<EpisodeSummary> = {
  id: true, episode_id: true, scene: true, agent: true, mode: true, state: true, termination: true,
  steps: true, frames: true, started_at: true, comparison: true,
};
const episodeDetail: Keys<EpisodeDetail> = {
  id: true, episode: true, agent: true, mode: true, state: true, termination: true, result: true,
  comparison: true, steps: true, frame_steps: true,
};
const comparisonSummary: Keys<ComparisonSummary> = {
  comparison: true, scene: true, mode: true, agents: true, started_at: true,
};
const comparisonRun: Keys<ComparisonRun> = {
  id: true, agent: true, state: true, termination: true, result: true,
};
const comparisonDetail: Keys<ComparisonDetail> = {
  comparison: true, scene: true, mode: true, episode: true, runs: true,
};
const result: Keys<EpisodeResult> = {
  episode_id: true, scene_id: true, agent: true, mode: true, seed: true, termination: true,
  steps: true, queries: true, metrics: true, trajectory: true, record: true,
};
const metrics: Keys<Metrics> = {
  ne: true, min_distance: true, success: true, oracle_success: true, spl: true, path_length: true,
  geodesic_distance: true, contact_free_distance: true, time_to_contact: true,
};

const typed: Record<string, object> = {
  welcome, control, pong, flight, comparison, comparison_flight: comparisonFlight, stopping,
  speed_set: speedSet, path, telemetry, event, started_detail: started, error_detail: errorDetail,
  error, config, scene_entry: sceneEntry, line_check: lineCheck, agent,
  episode_summary: episodeSummary, episode_detail: episodeDetail,
  comparison_summary: comparisonSummary, comparison_run: comparisonRun,
  comparison_detail: comparisonDetail, result, metrics,
};

const schema = protocol.fields as Record<string, string[]>;
const names = (keys: string[]) => keys.map((k) => k.replace(/\?$/, '')).sort();

describe('protocol.json fields', () => {
  it('has a TypeScript type for every object it lists, and no other', () => {
    expect(Object.keys(typed).sort()).toEqual(Object.keys(schema).sort());
  });
  for (const [kind, keys] of Object.entries(schema)) {
    it(`${kind}: the type's keys are the schema's`, () => {
      expect(Object.keys(typed[kind] ?? {}).sort()).toEqual(names(keys));
    });
  }
  it("orders a recorded step's array as STEP does", () => {
    const snake = (k: string) => k.replace(/[A-Z]/g, (c) => `_${c.toLowerCase()}`);
    const byIndex = Object.entries(STEP).sort((a, b) => a[1] - b[1]).map(([k]) => snake(k));
    expect(byIndex).toEqual(protocol.step_row);
  });
  it('lists an op for every message object and a server op for every one of those', () => {
    for (const op of protocol.server_ops) expect(schema[op], op).toBeDefined();
  });
});
