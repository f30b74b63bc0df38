/**
 * The 3D view (three.js): the scene's decimated Gaussian centres as a coloured point cloud, the
 * planned path and the flown trajectory as lines, the drone as a small cone along its heading,
 * and orbit controls. It renders only when something changed, at most ~15 times a second. When
 * WebGL is not available it says so and every method does nothing.
 */
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import type { Vec3 } from './protocol';
import { el } from './ui';

const MIN_FRAME_MS = 66;

interface Gl {
  renderer: THREE.WebGLRenderer;
  scene: THREE.Scene;
  camera: THREE.PerspectiveCamera;
  controls: OrbitControls;
  cloud: THREE.Points | null;
  path: THREE.Line;
  trail: THREE.Line;
  drone: THREE.Mesh;
}

export class View3D {
  private readonly gl: Gl | null;
  private trailPoints = new Float32Array(3 * 1024);
  private trailCount = 0;
  private timer = 0;
  private lastRender = 0;

  constructor(private readonly container: HTMLElement) {
    this.gl = this.createGl();
    if (!this.gl) container.append(el('div', { class: 'unavailable' }, '3D view unavailable'));
  }

  /**
   * Points as float32 [x, y, z, r, g, b] rows; those above cutZ are left out (as the map leaves
   * out what is above the flight band) so ceilings and canopies do not hide the flight. The
   * camera frames the rest.
   */
  setCloud(points: Float32Array, cutZ: number) {
    const gl = this.gl;
    if (!gl) return;
    if (gl.cloud) {
      gl.scene.remove(gl.cloud);
      gl.cloud.geometry.dispose();
    }
    const rows = points.length / 6;
    const position = new Float32Array(3 * rows);
    const colour = new Float32Array(3 * rows);
    let n = 0;
    for (let k = 0; k < rows; ++k) {
      if (!(points[6 * k + 2] <= cutZ)) continue;
      position.set(points.subarray(6 * k, 6 * k + 3), 3 * n);
      colour.set(points.subarray(6 * k + 3, 6 * k + 6), 3 * n);
      ++n;
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(position.subarray(0, 3 * n), 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(colour.subarray(0, 3 * n), 3));
    gl.cloud = new THREE.Points(geometry,
                                new THREE.PointsMaterial({ size: 0.06, vertexColors: true }));
    gl.scene.add(gl.cloud);
    geometry.computeBoundingBox();
    const box = geometry.boundingBox!;
    const centre = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3()).length();
    gl.controls.target.copy(centre);
    gl.camera.position.set(centre.x - 0.35 * size, centre.y - 0.5 * size, centre.z + 0.55 * size);
    gl.camera.far = 10 * size;
    gl.camera.updateProjectionMatrix();
    gl.controls.update();
    this.requestRender();
  }

  setPath(points: Vec3[]) {
    if (!this.gl) return;
    const geometry = new THREE.BufferGeometry().setFromPoints(
      points.map((p) => new THREE.Vector3(p[0], p[1], p[2])));
    this.gl.path.geometry.dispose();
    this.gl.path.geometry = geometry;
    this.requestRender();
  }

  clearTrail() {
    this.trailCount = 0;
    if (this.gl) this.gl.drone.visible = false;
    this.updateTrail();
  }

  /** Appends a trajectory point and moves the drone there, facing yaw. */
  addPose(p: Vec3, yaw: number) {
    const gl = this.gl;
    if (!gl) return;
    if (3 * (this.trailCount + 1) > this.trailPoints.length) {
      const bigger = new Float32Array(2 * this.trailPoints.length);
      bigger.set(this.trailPoints);
      this.trailPoints = bigger;
    }
    this.trailPoints.set(p, 3 * this.trailCount++);
    gl.drone.position.set(p[0], p[1], p[2]);
    gl.drone.rotation.set(0, 0, yaw);
    gl.drone.visible = true;
    this.updateTrail();
  }

  private updateTrail() {
    const gl = this.gl;
    if (!gl) return;
    const attribute = gl.trail.geometry.getAttribute('position') as THREE.BufferAttribute | undefined;
    if (!attribute || attribute.array !== this.trailPoints) {
      gl.trail.geometry.setAttribute('position', new THREE.BufferAttribute(this.trailPoints, 3));
    } else {
      attribute.needsUpdate = true;
    }
    gl.trail.geometry.setDrawRange(0, this.trailCount);
    gl.trail.geometry.computeBoundingSphere();
    this.requestRender();
  }

  private createGl(): Gl | null {
    let renderer: THREE.WebGLRenderer;
    try {
      renderer = new THREE.WebGLRenderer({ antialias: false, powerPreference: 'low-power' });
    } catch {
      return null;
    }
    renderer.setPixelRatio(1);
    renderer.setClearColor('#0d1117');
    this.container.append(renderer.domElement);
    const scene = new THREE.Scene();
    const camera = new THREE.PerspectiveCamera(50, 1, 0.05, 500);
    camera.up.set(0, 0, 1);  // the world is ENU, z up
    const controls = new OrbitControls(camera, renderer.domElement);
    controls.addEventListener('change', () => this.requestRender());
    const path = new THREE.Line(new THREE.BufferGeometry(),
                                new THREE.LineBasicMaterial({ color: '#4cc9f0' }));
    const trail = new THREE.Line(new THREE.BufferGeometry(),
                                 new THREE.LineBasicMaterial({ color: '#ffb703' }));
    const cone = new THREE.ConeGeometry(0.12, 0.35, 12).rotateZ(-Math.PI / 2);  // points along +x
    const drone = new THREE.Mesh(cone, new THREE.MeshBasicMaterial({ color: '#ffffff' }));
    drone.visible = false;
    scene.add(path, trail, drone);
    const gl = { renderer, scene, camera, controls, cloud: null, path, trail, drone };
    new ResizeObserver(() => {
      const w = this.container.clientWidth;
      const h = this.container.clientHeight;
      if (w === 0 || h === 0) return;
      renderer.setSize(w, h, false);
      camera.aspect = w / h;
      camera.updateProjectionMatrix();
      this.requestRender();
    }).observe(this.container);
    return gl;
  }

  private requestRender() {
    if (!this.gl || this.timer) return;
    const wait = Math.max(0, MIN_FRAME_MS - (performance.now() - this.lastRender));
    this.timer = window.setTimeout(() => {
      this.timer = 0;
      this.lastRender = performance.now();
      if (this.gl) this.gl.renderer.render(this.gl.scene, this.gl.camera);
    }, wait);
  }
}
