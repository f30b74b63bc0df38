/**
 * The top-down map on a 2D canvas: the scene's map image with the planned path, a trail, the
 * drone (a triangle along its heading) and the start and goal markers drawn over it.
 * Wheel zooms around the cursor; dragging with the middle or right button pans. With `picking`
 * set, a left click sets the goal and a shift-click (or start mode) the start; dragging from the
 * click point before releasing sets the heading, drawn as an arrow.
 */
import { pixelToWorld, worldToPixel } from './geometry';
import type { SceneMap, Vec2 } from './protocol';

export interface Pose {
  x: number;
  y: number;
  /** Heading (rad, 0 = +x, counter-clockwise); absent when none was chosen. */
  yaw?: number;
}

export type PickKind = 'start' | 'goal';

export interface MapPicking {
  /** Start mode is on: a plain click sets the start. */
  startMode(): boolean;
  /** Why a start or goal cannot be at (x, y), or null. */
  refuse(kind: PickKind, x: number, y: number): string | null;
  refused(kind: PickKind, reason: string): void;
  picked(kind: PickKind, pose: Pose): void;
}

export interface MapLayers {
  path: Vec2[];
  trail: Vec2[];
  drone: Pose | null;
  start: Pose | null;
  goal: Pose | null;
  /** The straight line from start to goal, red where an obstacle in the flight band blocks it. */
  line: { from: Vec2; to: Vec2; blocked: boolean } | null;
}

type Drag =
  | { kind: 'pan'; x0: number; y0: number; tx0: number; ty0: number }
  | { kind: PickKind; pose: Pose; x0: number; y0: number };

const HEADING_DRAG_PX = 8;
const COLOURS = {
  path: '#4cc9f0', trail: '#ffb703', drone: '#ffffff', start: '#52d17c', goal: '#ff5d8f',
  blocked: '#ff3b30', clear: '#9be7a8',
};

export class MapView {
  readonly layers: MapLayers = { path: [], trail: [], drone: null, start: null, goal: null, line: null };
  private map: SceneMap | null = null;
  private image: HTMLImageElement | null = null;
  /** Canvas CSS pixel = image pixel · scale + (tx, ty). */
  private scale = 1;
  private tx = 0;
  private ty = 0;
  private fitted = false;
  private drag: Drag | null = null;
  private frameRequested = false;

  /** Set to make left clicks set the start and goal. */
  picking: MapPicking | null = null;

  constructor(readonly canvas: HTMLCanvasElement) {
    new ResizeObserver(() => this.resize()).observe(canvas);
    canvas.addEventListener('wheel', (e) => this.wheel(e), { passive: false });
    canvas.addEventListener('pointerdown', (e) => this.pointerDown(e));
    canvas.addEventListener('pointermove', (e) => this.pointerMove(e));
    canvas.addEventListener('pointerup', (e) => this.pointerUp(e));
    canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  }

  setMap(map: SceneMap | null, image: HTMLImageElement | null) {
    this.map = map;
    this.image = image;
    this.fitted = false;
    this.resize();
  }

  /** Canvas CSS pixel of a world point, or null without a map. */
  worldToCanvas(x: number, y: number): Vec2 | null {
    if (!this.map) return null;
    const [u, v] = worldToPixel(this.map.image, x, y);
    return [u * this.scale + this.tx, v * this.scale + this.ty];
  }

  /** Redraws on the next animation frame (call after changing layers). */
  invalidate() {
    if (this.frameRequested) return;
    this.frameRequested = true;
    requestAnimationFrame(() => {
      this.frameRequested = false;
      this.draw();
    });
  }

  private canvasToWorld(cx: number, cy: number): Vec2 | null {
    if (!this.map) return null;
    return pixelToWorld(this.map.image, (cx - this.tx) / this.scale, (cy - this.ty) / this.scale);
  }

  private resize() {
    const dpr = window.devicePixelRatio || 1;
    const w = this.canvas.clientWidth;
    const h = this.canvas.clientHeight;
    if (w === 0 || h === 0) return;
    this.canvas.width = Math.round(w * dpr);
    this.canvas.height = Math.round(h * dpr);
    if (!this.fitted && this.map) {
      const { width, height } = this.map.image;
      this.scale = Math.min(w / width, h / height);
      this.tx = (w - width * this.scale) / 2;
      this.ty = (h - height * this.scale) / 2;
      this.fitted = true;
    }
    this.invalidate();
  }

  private wheel(e: WheelEvent) {
    if (!this.map) return;
    e.preventDefault();
    const factor = Math.exp(-e.deltaY * 0.0015);
    const fit = Math.min(this.canvas.clientWidth / this.map.image.width,
                         this.canvas.clientHeight / this.map.image.height);
    const scale = Math.min(fit * 40, Math.max(fit * 0.5, this.scale * factor));
    const k = scale / this.scale;
    this.tx = e.offsetX - (e.offsetX - this.tx) * k;
    this.ty = e.offsetY - (e.offsetY - this.ty) * k;
    this.scale = scale;
    this.invalidate();
  }

  private pointerDown(e: PointerEvent) {
    if (!this.map) return;
    if (e.button === 1 || e.button === 2) {
      e.preventDefault();
      this.drag = { kind: 'pan', x0: e.offsetX, y0: e.offsetY, tx0: this.tx, ty0: this.ty };
    } else if (e.button === 0 && this.picking) {
      const kind: PickKind = e.shiftKey || this.picking.startMode() ? 'start' : 'goal';
      const [x, y] = this.canvasToWorld(e.offsetX, e.offsetY)!;
      const reason = this.picking.refuse(kind, x, y);
      if (reason) {
        this.picking.refused(kind, reason);
        return;
      }
      this.drag = { kind, pose: { x, y }, x0: e.offsetX, y0: e.offsetY };
    } else {
      return;
    }
    this.canvas.setPointerCapture(e.pointerId);
  }

  private pointerMove(e: PointerEvent) {
    const d = this.drag;
    if (!d) return;
    if (d.kind === 'pan') {
      this.tx = d.tx0 + e.offsetX - d.x0;
      this.ty = d.ty0 + e.offsetY - d.y0;
    } else if (Math.hypot(e.offsetX - d.x0, e.offsetY - d.y0) >= HEADING_DRAG_PX) {
      // Canvas y points down, world y up.
      d.pose.yaw = Math.atan2(d.y0 - e.offsetY, e.offsetX - d.x0);
    } else {
      delete d.pose.yaw;
    }
    this.invalidate();
  }

  private pointerUp(e: PointerEvent) {
    const d = this.drag;
    this.drag = null;
    if (this.canvas.hasPointerCapture(e.pointerId)) this.canvas.releasePointerCapture(e.pointerId);
    if (d && d.kind !== 'pan') this.picking?.picked(d.kind, d.pose);
    this.invalidate();
  }

  private draw() {
    const ctx = this.canvas.getContext('2d');
    if (!ctx) return;
    const dpr = window.devicePixelRatio || 1;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#11151c';
    ctx.fillRect(0, 0, this.canvas.clientWidth, this.canvas.clientHeight);
    if (!this.map) return;
    if (this.image) {
      ctx.imageSmoothingEnabled = this.scale < 2;
      ctx.drawImage(this.image, this.tx, this.ty, this.map.image.width * this.scale,
                    this.map.image.height * this.scale);
    }
    const { path, trail, drone, line } = this.layers;
    let { start, goal } = this.layers;
    const d = this.drag;
    if (d?.kind === 'start') start = d.pose;
    if (d?.kind === 'goal') goal = d.pose;
    if (line && !d) {
      this.polyline(ctx, [line.from, line.to], line.blocked ? COLOURS.blocked : COLOURS.clear, 1.5,
                    [2, 4]);
    }
    this.polyline(ctx, path, COLOURS.path, 2, [6, 4]);
    this.polyline(ctx, trail, COLOURS.trail, 2.5, []);
    if (start) this.marker(ctx, start, COLOURS.start, 'S');
    if (goal) this.marker(ctx, goal, COLOURS.goal, 'G');
    if (drone) this.triangle(ctx, drone);
  }

  private polyline(ctx: CanvasRenderingContext2D, points: Vec2[], colour: string, width: number,
                   dash: number[]) {
    if (points.length < 2) return;
    ctx.beginPath();
    for (let k = 0; k < points.length; ++k) {
      const [cx, cy] = this.worldToCanvas(points[k][0], points[k][1])!;
      if (k === 0) ctx.moveTo(cx, cy);
      else ctx.lineTo(cx, cy);
    }
    ctx.setLineDash(dash);
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.lineJoin = 'round';
    ctx.stroke();
    ctx.setLineDash([]);
  }

  private marker(ctx: CanvasRenderingContext2D, pose: Pose, colour: string, letter: string) {
    const [cx, cy] = this.worldToCanvas(pose.x, pose.y)!;
    if (pose.yaw !== undefined) {
      const ex = cx + 26 * Math.cos(pose.yaw);
      const ey = cy - 26 * Math.sin(pose.yaw);
      ctx.strokeStyle = colour;
      ctx.lineWidth = 2.5;
      ctx.beginPath();
      ctx.moveTo(cx, cy);
      ctx.lineTo(ex, ey);
      const a = Math.atan2(ey - cy, ex - cx);
      ctx.moveTo(ex - 8 * Math.cos(a - 0.5), ey - 8 * Math.sin(a - 0.5));
      ctx.lineTo(ex, ey);
      ctx.lineTo(ex - 8 * Math.cos(a + 0.5), ey - 8 * Math.sin(a + 0.5));
      ctx.stroke();
    }
    ctx.beginPath();
    ctx.arc(cx, cy, 8, 0, 2 * Math.PI);
    ctx.fillStyle = colour;
    ctx.fill();
    ctx.strokeStyle = '#11151c';
    ctx.lineWidth = 1.5;
    ctx.stroke();
    ctx.fillStyle = '#11151c';
    ctx.font = 'bold 10px system-ui, sans-serif';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    ctx.fillText(letter, cx, cy + 0.5);
  }

  private triangle(ctx: CanvasRenderingContext2D, pose: Pose) {
    const [cx, cy] = this.worldToCanvas(pose.x, pose.y)!;
    const a = -(pose.yaw ?? 0);
    ctx.save();
    ctx.translate(cx, cy);
    ctx.rotate(a);
    ctx.beginPath();
    ctx.moveTo(11, 0);
    ctx.lineTo(-7, 6.5);
    ctx.lineTo(-4, 0);
    ctx.lineTo(-7, -6.5);
    ctx.closePath();
    ctx.fillStyle = COLOURS.drone;
    ctx.fill();
    ctx.strokeStyle = '#000';
    ctx.lineWidth = 1;
    ctx.stroke();
    ctx.restore();
  }
}
