/**
 * The sidebar's flight form: scene, agent, goal mode, speed, seed, random start, Fly and Stop,
 * and the flight plan (start and goal poses) that clicks on the live map set. A pick is checked
 * against the scene's free grid first and refused with its reason. In image mode the sidebar
 * shows the goal view the agent will be given.
 */
import * as api from './api';
import { FreeGrid } from './geometry';
import type { MapPicking, MapView, PickKind, Pose } from './map_view';
import { protocol } from './protocol';
import type { AgentInfo, ClientMessage, FlySpec, Mode, Role, SceneEntry, SceneMap } from './protocol';
import { byId, fillSelect, fixed, gate, reportError, setBusy, showMessage } from './ui';

/** Speed choices, × real time; 0 is as fast as possible. */
const SPEEDS: [string, string][] = [
  ...[0.25, 0.5, 1, 2, 4, 8, 16, 64]
    .filter((s) => s >= protocol.min_speed && s <= protocol.max_speed)
    .map((s): [string, string] => [String(s), `${s}×`]),
  ['0', 'max'],
];

export interface ControlsDeps {
  send(m: ClientMessage): boolean;
  /** The flight the live view follows while it runs, for Stop and speed changes. */
  runningFlight(): string | null;
  /** Loads a scene into the live views; resolves to its map, or null when loading failed. */
  loadScene(scene: string): Promise<SceneMap | null>;
}

export class FlightControls implements MapPicking {
  private readonly scene = byId<HTMLSelectElement>('scene-select');
  private readonly agent = byId<HTMLSelectElement>('agent-select');
  private readonly speed = byId<HTMLSelectElement>('speed-select');
  private readonly seed = byId<HTMLInputElement>('seed-input');
  private readonly randomStart = byId<HTMLInputElement>('random-start');
  private readonly startModeBox = byId<HTMLInputElement>('start-mode');
  private readonly fly = byId<HTMLButtonElement>('fly-button');
  private readonly stop = byId<HTMLButtonElement>('stop-button');
  private readonly plan = byId('plan');
  private readonly goalViewBox = byId('goal-view-box');
  private readonly goalView = byId<HTMLImageElement>('goal-view');
  private lineRequest = 0;
  private readonly modeButtons = [...byId('mode-switch').querySelectorAll<HTMLButtonElement>('button')];
  private mode: Mode = 'point';
  private grid: FreeGrid | null = null;
  private map: SceneMap | null = null;
  private start: Pose | null = null;
  private goal: Pose | null = null;

  constructor(private readonly deps: ControlsDeps, private readonly liveMap: MapView) {
    fillSelect(this.speed, SPEEDS, '1');
    for (const b of this.modeButtons) b.onclick = () => this.setMode(b.dataset.mode as Mode);
    this.scene.onchange = () => void this.selectScene(this.scene.value);
    this.randomStart.onchange = () => this.planChanged();
    this.speed.onchange = () => {
      const flight = this.deps.runningFlight();
      if (flight) this.deps.send({ op: 'speed', flight, speed: Number(this.speed.value) });
    };
    this.fly.onclick = () => this.sendFly();
    this.stop.onclick = () => {
      const flight = this.deps.runningFlight();
      if (!flight) showMessage('no flight is running', 'info');
      else this.deps.send({ op: 'stop', flight });
    };
    this.setMode('point');
    this.setRole(null);
  }

  /** Fills the selects; the defaults come from /api/config. */
  setChoices(scenes: SceneEntry[], agents: AgentInfo[], defaultScene: string, defaultAgent: string) {
    fillSelect(this.scene, scenes.map((s): [string, string] => [s.id, `${s.id} (${s.split})`]),
               defaultScene);
    fillSelect(this.agent, agents.map((a): [string, string] =>
      [a.name, a.privileged ? `${a.name} (privileged)` : a.name]), defaultAgent);
    for (const option of this.agent.options)
      option.title = agents.find((a) => a.name === option.value)?.description ?? '';
  }

  /** `busy`: why another operator page is in control, which leaves this one only Stop. */
  setRole(role: Role | null, busy = '') {
    gate(this.fly, role, busy);
    gate(this.stop, role);
  }

  /** Selects a scene, clears the plan and loads the scene's map. */
  async selectScene(scene: string) {
    this.scene.value = scene;
    this.grid = null;
    this.map = null;
    this.start = null;
    this.goal = null;
    this.planChanged();
    const map = await this.deps.loadScene(scene);
    if (map && this.scene.value === scene) {
      this.map = map;
      this.grid = new FreeGrid(map);
    }
  }

  /** The flight the form describes (without agent), or why there is none. */
  spec(): FlySpec | string {
    if (!this.map) return 'the scene map is not loaded yet';
    if (!this.goal) return 'click the map to set a goal';
    const random = this.randomStart.checked;
    if (!random && !this.start) return 'shift-click the map to set a start, or tick "Start: random"';
    const z = this.map.altitude;
    const spec: FlySpec = {
      scene: this.scene.value,
      mode: this.mode,
      goal: [this.goal.x, this.goal.y, z],
      start: random || !this.start ? null : [this.start.x, this.start.y, z],
      seed: Math.max(0, Math.floor(Number(this.seed.value) || 0)),
      speed: Number(this.speed.value),
    };
    const goalYaw = this.goalYaw();
    if (goalYaw !== undefined) spec.goal_yaw = goalYaw;
    if (spec.start && this.start) spec.start_yaw = this.start.yaw ?? this.facingGoal();
    return spec;
  }

  get speedValue(): number {
    return Number(this.speed.value);
  }

  /** Makes (x, y, yaw) in `scene` the goal of an image-goal flight (Replay's "use this frame"). */
  async useAsGoal(scene: string, x: number, y: number, yaw: number) {
    if (this.scene.value !== scene || !this.grid) await this.selectScene(scene);
    this.setMode('image');
    const reason = this.refuse('goal', x, y);
    if (reason) this.refused('goal', reason);
    else this.picked('goal', { x, y, yaw });
  }

  // ---- MapPicking ----

  startMode(): boolean {
    return this.startModeBox.checked;
  }

  refuse(kind: PickKind, x: number, y: number): string | null {
    if (!this.grid) return 'the scene map is not loaded yet';
    const from = kind === 'goal' && this.start && !this.randomStart.checked
      ? [this.start.x, this.start.y] as [number, number]
      : null;
    return this.grid.refuse(x, y, from);
  }

  refused(kind: PickKind, reason: string) {
    showMessage(`${kind} not set: ${reason}`);
  }

  picked(kind: PickKind, pose: Pose) {
    showMessage(`${kind} set at (${fixed(pose.x)}, ${fixed(pose.y)})`, 'info');
    if (kind === 'start') {
      this.start = pose;
      this.randomStart.checked = false;
      if (this.goal && this.grid?.refuse(this.goal.x, this.goal.y, [pose.x, pose.y])) {
        this.goal = null;
        showMessage('start set; goal cleared: unreachable from the new start', 'info');
      }
    } else {
      this.goal = pose;
    }
    this.planChanged();
  }

  // ---- private ----

  private setMode(mode: Mode) {
    this.mode = mode;
    for (const b of this.modeButtons) b.classList.toggle('active', b.dataset.mode === mode);
    this.planChanged();
  }

  private sendFly() {
    const spec = this.spec();
    if (typeof spec === 'string') {
      showMessage(`cannot fly: ${spec}`);
      return;
    }
    if (!this.deps.send({ op: 'fly', agent: this.agent.value, ...spec }))
      showMessage('not connected to the server');
  }

  /** The heading of the goal view: the one dragged, else (image mode) facing away from the start. */
  private goalYaw(): number | undefined {
    if (!this.goal) return undefined;
    if (this.goal.yaw !== undefined) return this.goal.yaw;
    return this.mode === 'image' ? this.facingGoal() : undefined;
  }

  /** The direction from the start to the goal (0 without both). */
  private facingGoal(): number {
    if (!this.start || !this.goal || this.randomStart.checked) return 0;
    return Math.atan2(this.goal.y - this.start.y, this.goal.x - this.start.x);
  }

  private planChanged() {
    const random = this.randomStart.checked;
    const describe = (p: Pose | null, yaw: number | undefined) => p
      ? `(${fixed(p.x)}, ${fixed(p.y)})${yaw === undefined ? '' : ` ${fixed((yaw * 180) / Math.PI, 0)}°`}`
      : 'not set';
    const startYaw = this.start ? this.start.yaw ?? this.facingGoal() : undefined;
    this.plan.textContent =
      `start ${random ? 'random' : describe(this.start, startYaw)} · goal ${describe(this.goal, this.goalYaw())}`;
    this.liveMap.layers.start = random || !this.start ? null : { ...this.start, yaw: startYaw };
    this.liveMap.layers.goal = this.goal && { ...this.goal, yaw: this.goalYaw() };
    this.liveMap.layers.line = null;
    this.liveMap.invalidate();
    this.updateGoalView();
    if (!random && this.start && this.goal) this.checkLine(this.start, this.goal);
  }

  /** Asks whether the straight line from start to goal is blocked, and shows it on the map. */
  private checkLine(start: Pose, goal: Pose) {
    const asked = ++this.lineRequest;
    api.line(this.scene.value, start.x, start.y, goal.x, goal.y).then((r) => {
      if (asked !== this.lineRequest) return;  // the plan changed meanwhile
      const blocked = r.blocked;
      this.liveMap.layers.line = { from: [start.x, start.y], to: [goal.x, goal.y], blocked };
      this.liveMap.invalidate();
      this.plan.textContent += blocked ? ' · straight line blocked' : ' · straight line clear';
    }).catch(reportError);
  }

  private updateGoalView() {
    const show = this.mode === 'image' && this.goal !== null;
    this.goalViewBox.hidden = !show;
    if (!show || !this.goal) return;
    const url = api.viewUrl(this.scene.value, this.goal.x, this.goal.y, this.goalYaw() ?? 0);
    if (this.goalView.dataset.view === url) return;
    this.goalView.dataset.view = url;
    setBusy(byId('goal-view-frame'), 'Rendering goal view…');
    api.view(url).then((blob) => {
      if (this.goalView.dataset.view !== url) return;  // a later goal asked for another view
      URL.revokeObjectURL(this.goalView.src);
      this.goalView.src = URL.createObjectURL(blob);
    }).catch((e) => {
      if (this.goalView.dataset.view === url) delete this.goalView.dataset.view;  // retry later
      showMessage(`the goal view could not be loaded: ${(e as Error).message}`);
    }).finally(() => {
      const current = this.goalView.dataset.view;
      if (current === url || current === undefined) setBusy(byId('goal-view-frame'), null);
    });
  }
}
