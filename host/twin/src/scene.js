// The 3D view: renderer, orbit camera (z up), lights, a floor grid at the lattice pitch, and the
// frame loop. Content layers (blocks, robots, feeds, mesh, editing) are groups added by others.

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

export class View {
  constructor(container) {
    THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.shadowMap.enabled = true;
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xeef1f4);
    this.camera = new THREE.PerspectiveCamera(40, 1, 5, 200000);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(-900, -1300, 1000);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = true;
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8f99, 1.6));
    this.sun = new THREE.DirectionalLight(0xffffff, 1.8);
    this.sun.position.set(-1500, -1000, 3000);
    this.sun.castShadow = true;
    this.sun.shadow.mapSize.set(2048, 2048);
    this.scene.add(this.sun, this.sun.target);
    this.layers = {};
    for (const name of ['floor', 'mesh', 'voxels', 'blocks', 'feeds', 'robots', 'ghosts', 'markers', 'edit']) {
      const g = new THREE.Group();
      g.name = name;
      this.layers[name] = g;
      this.scene.add(g);
    }
    this.onFrame = [];
    this.frames = 0;
    window.addEventListener('resize', () => this.resize());
    this.resize();
    this.renderer.setAnimationLoop(() => this.frame());
  }

  resize() {
    const w = this.container.clientWidth || window.innerWidth, h = this.container.clientHeight || window.innerHeight;
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  frame() {
    const now = performance.now();
    for (const f of this.onFrame) f(now);
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
    this.frames++;
  }

  // Floor grid with lines at every lattice pitch over the cells [lo, hi) (voxel units).
  setFloor(origin, pitch, lo, hi) {
    const floor = this.layers.floor;
    floor.clear();
    const n = Math.max(8, Math.ceil(Math.max(hi[0] - lo[0], hi[1] - lo[1]) + 8));
    const even = n + (n % 2);
    const grid = new THREE.GridHelper(even * pitch, even, 0x9aa4ae, 0xc8cfd6);
    grid.rotation.x = Math.PI / 2;
    const cx = Math.round((lo[0] + hi[0]) / 2), cy = Math.round((lo[1] + hi[1]) / 2);
    grid.position.set(origin[0] + cx * pitch, origin[1] + cy * pitch, origin[2] - 0.5);
    grid.name = 'grid';
    grid.userData = { kind: 'grid', pitch };
    const ground = new THREE.Mesh(
      new THREE.PlaneGeometry(even * pitch, even * pitch),
      new THREE.ShadowMaterial({ opacity: 0.18 }),
    );
    ground.position.copy(grid.position).setZ(origin[2] - 1);
    ground.receiveShadow = true;
    ground.name = 'ground';
    ground.userData = { kind: 'ground' };
    floor.add(grid, ground);
    this.sun.target.position.copy(grid.position);
    const s = this.sun.shadow.camera;
    s.left = s.bottom = -even * pitch * 0.6;
    s.right = s.top = even * pitch * 0.6;
    s.far = 10000;
    s.updateProjectionMatrix();
  }

  // Point the camera at a box (mm) so all of it is in view.
  fit(min, max) {
    const c = new THREE.Vector3().addVectors(new THREE.Vector3(...min), new THREE.Vector3(...max)).multiplyScalar(0.5);
    const r = Math.max(300, new THREE.Vector3(...max).sub(new THREE.Vector3(...min)).length() * 0.55);
    const d = r / Math.sin((this.camera.fov * Math.PI) / 360);
    this.controls.target.copy(c);
    this.camera.position.copy(c).add(new THREE.Vector3(-0.55, -0.75, 0.62).normalize().multiplyScalar(d));
    this.camera.far = d * 20;
    this.camera.updateProjectionMatrix();
    this.controls.update();
  }
}
