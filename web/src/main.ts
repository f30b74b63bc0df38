/**
 * Entry point of the ground-station page: loads the configuration, scenes and agents, opens the
 * WebSocket (operator with the page's ?token=, else viewer), wires the sidebar and the Live,
 * Replay and Compare tabs together and routes the server's messages to them.
 * `?bench=1` leaves out the 3D view and the plots, to measure streaming alone.
 */
import './style.css';
import * as api from './api';
import { CompareView } from './compare';
import { Connection } from './connection';
import type { ConnectionState } from './connection';
import { FlightControls } from './flight_controls';
import { LiveView } from './live';
import type { ClientMessage, Role, ServerMessage } from './protocol';
import { ReplayView } from './replay';
import { byId, reportError, showMessage } from './ui';

const BOOT_RETRY_MS = 3000;

const params = new URLSearchParams(location.search);
const token = params.get('token');
api.setToken(token);

const send = (m: ClientMessage) => connection.send(m);

const live = new LiveView({ sceneChanged: (scene) => void controls.selectScene(scene) },
                          params.get('bench') === '1');
const controls = new FlightControls({
  send,
  runningFlight: () => live.runningFlight(),
  loadScene: (scene) => live.loadScene(scene),
}, live.map);
live.map.picking = controls;
window.skyWorldToMap = (x, y) => live.map.worldToCanvas(x, y);

const replay = new ReplayView({
  useAsGoal: (scene, x, y, yaw) => {
    showPage('page-live');
    controls.useAsGoal(scene, x, y, yaw).catch(reportError);
  },
});
const compare = new CompareView({ send, mapSpec: () => controls.spec(), speed: () => controls.speedValue });

// ---- tabs ----

const tabs = [...document.querySelectorAll<HTMLButtonElement>('nav.tabs button')];
let page = 'page-live';

function showPage(id: string) {
  page = id;
  for (const tab of tabs) {
    const active = tab.dataset.page === id;
    tab.classList.toggle('active', active);
    byId(tab.dataset.page!).hidden = !active;
  }
  if (id === 'page-replay') void replay.refresh();
  if (id === 'page-compare') void compare.refresh();
}
for (const tab of tabs) tab.onclick = () => showPage(tab.dataset.page!);
showPage(page);

// ---- connection ----

const banner = byId('conn-banner');
const roleText = byId('role');

// One operator page at a time is in control (server/PROTOCOL.md, "Roles"): this page's connection
// id and the holder's, from the welcome and every control message.
const controlText = byId('control');
const takeControl = byId<HTMLButtonElement>('take-control');
let role: Role | null = null;
let myConnection: number | null = null;
let holder: number | null = null;
takeControl.onclick = () => connection.send({ op: 'take_control' });

function showControl() {
  const mine = holder !== null && holder === myConnection;
  const elsewhere = holder !== null && !mine;
  controlText.textContent = mine ? '· in control' : elsewhere ? `· operator page ${holder} in control` : '';
  controlText.className = mine ? 'control-state mine' : 'control-state';
  takeControl.hidden = role !== 'operator' || !elsewhere;
  const busy = role === 'operator' && elsewhere
    ? `Operator page ${holder} is in control: press Take control first (Stop works from every operator page)` : '';
  controls.setRole(role, busy);
  compare.setRole(role, busy);
}

function connectionState(s: ConnectionState) {
  if (s === 'lost') banner.hidden = false;
  if (s === 'open') banner.hidden = true;
  if (s !== 'open') {
    roleText.textContent = s === 'lost' ? 'disconnected' : 'connecting';
    roleText.className = 'role';
    role = myConnection = holder = null;
    showControl();
  }
}

function message(m: ServerMessage) {
  if (m.op === 'welcome') {
    roleText.textContent = m.role;
    roleText.className = `role ${m.role}`;
    role = m.role;
    myConnection = m.connection;
    holder = m.control;
    showControl();
  } else if (m.op === 'control') {
    holder = m.holder;
    showControl();
  } else if (m.op === 'error') {
    showMessage(m.request ? `${m.request}: ${m.message}` : m.message);
  } else if (m.op === 'event' && m.kind === 'ended' && page === 'page-replay') {
    void replay.refresh();
  }
  live.handle(m);
  compare.handle(m);
}

const connection = new Connection(token, { message, frame: (f) => live.frame(f), state: connectionState });

// ---- start-up data ----

async function boot() {
  try {
    const [config, scenes, agents] = await Promise.all([api.config(), api.scenes(), api.agents()]);
    controls.setChoices(scenes, agents, config.default_scene, config.default_agent);
    if (config.vehicle) {
      byId('vehicle').textContent = config.vehicle;
      byId('vehicle-line').hidden = false;
    }
    replay.setChoices(scenes, agents);
    compare.setAgents(agents);
    await controls.selectScene(config.default_scene);
  } catch (e) {
    reportError(e);
    window.setTimeout(() => void boot(), BOOT_RETRY_MS);
  }
}
void boot();
