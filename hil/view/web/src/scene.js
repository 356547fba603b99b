// The 3D view: the robot from assets/darwin-op.urdf (its collision shapes: the URDF has no visual meshes),
// the ground, planned and actual footsteps, the true CoP, the ZMP reference, the COM and its ground
// projection, push forces as arrows. World frame of the logs: x forward, y left, z up (a group turns it
// into three.js's y-up).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import URDFLoader from 'urdf-loader';
import { SOLE, soleCentreFromAnkle } from './data.js';

export const COLORS = {
  robot: 0xe8731a,
  plan: 0x2f5fd0,
  steps: 0x2e9e48,
  cop: 0xd62828,
  zmp: 0xb5179e,
  com: 0x222222,
  push: 0xe0a000,
  ground: 0xd9dcd3,
};

// The point of the trunk where scenario pushes act (assets/scenarios/push-sideways.yaml, the trunk COM).
const PUSH_POINT = new THREE.Vector3(-0.05, 0, -0.08);
const PUSH_M_PER_N = 0.012;
const TRAIL_S = 1.5;

export class Scene {
  constructor(canvas) {
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xeef1f5);
    this.camera = new THREE.PerspectiveCamera(38, 1, 0.01, 50);
    this.world = new THREE.Group();  // z-up world
    this.world.rotation.x = -Math.PI / 2;
    this.scene.add(this.world);

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8d8d, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(1.5, 3, 1);
    this.scene.add(sun);

    const ground = new THREE.Mesh(new THREE.PlaneGeometry(20, 20), new THREE.MeshLambertMaterial({ color: COLORS.ground }));
    ground.position.z = -0.0005;
    this.world.add(ground);
    const grid = new THREE.GridHelper(20, 200, 0xa8aca0, 0xc4c7bd);
    grid.rotation.x = Math.PI / 2;
    this.world.add(grid);

    this.planGroup = new THREE.Group();
    this.stepGroup = new THREE.Group();
    this.world.add(this.planGroup, this.stepGroup);
    this.planMaterials = [
      new THREE.LineBasicMaterial({ color: COLORS.plan }),
      new THREE.LineBasicMaterial({ color: COLORS.plan, transparent: true, opacity: 0.25 }),
    ];
    this.stepMaterials = [
      new THREE.MeshBasicMaterial({ color: COLORS.steps, transparent: true, opacity: 0.55, depthWrite: false }),
      new THREE.MeshBasicMaterial({ color: COLORS.steps, transparent: true, opacity: 0.15, depthWrite: false }),
    ];
    this.planSteps = [];
    this.actualSteps = [];

    const disc = (r, color, z) => {
      const m = new THREE.Mesh(new THREE.CircleGeometry(r, 32), new THREE.MeshBasicMaterial({ color, depthTest: false }));
      m.position.z = z;
      m.renderOrder = 5;
      this.world.add(m);
      return m;
    };
    this.cop = disc(0.008, COLORS.cop, 0.002);
    this.zmp = new THREE.Mesh(new THREE.RingGeometry(0.009, 0.014, 32),
      new THREE.MeshBasicMaterial({ color: COLORS.zmp, depthTest: false }));
    this.zmp.renderOrder = 6;
    this.world.add(this.zmp);
    this.comGround = disc(0.007, COLORS.com, 0.003);
    this.com = new THREE.Mesh(new THREE.SphereGeometry(0.009, 16, 12), new THREE.MeshBasicMaterial({ color: COLORS.com, depthTest: false }));
    this.com.renderOrder = 7;
    this.world.add(this.com);
    this.comLine = new THREE.Line(new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]),
      new THREE.LineDashedMaterial({ color: COLORS.com, dashSize: 0.01, gapSize: 0.006, depthTest: false }));
    this.comLine.renderOrder = 7;
    this.world.add(this.comLine);
    this.copTrail = this.trail(COLORS.cop);
    this.zmpTrail = this.trail(COLORS.zmp);
    this.push = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, COLORS.push, 0.03, 0.018);
    this.push.visible = false;
    this.world.add(this.push);

    this.robot = null;
    this.robotMaterial = new THREE.MeshLambertMaterial({ color: COLORS.robot });
    this.followRobot = true;
    this.target = new THREE.Vector3(0, 0, 0.2);  // world frame
    this.setCameraDefault(0, 0);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.copy(this.toThree(this.target));
    this.controls.update();
    this.needsRender = true;
    this.controls.addEventListener('change', () => { this.needsRender = true; });
    this.resize();
    new ResizeObserver(() => this.resize()).observe(canvas.parentElement);
  }

  toThree(v) { return new THREE.Vector3(v.x, v.z, -v.y); }

  setCameraDefault(x, y) {
    this.target.set(x, y, 0.2);
    const eye = new THREE.Vector3(x + 1.05, y - 0.95, 0.62);
    this.camera.position.copy(this.toThree(eye));
    this.camera.lookAt(this.toThree(this.target));
    if (this.controls) {
      this.controls.target.copy(this.toThree(this.target));
      this.controls.update();
    }
  }

  trail(color) {
    const n = 400;
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(n * 3), 3));
    geometry.setDrawRange(0, 0);
    const line = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color, transparent: true, opacity: 0.7, depthTest: false }));
    line.renderOrder = 4;
    line.frustumCulled = false;
    line.capacity = n;
    this.world.add(line);
    return line;
  }

  resize() {
    const el = this.canvas.parentElement;
    const w = Math.max(1, el.clientWidth), h = Math.max(1, el.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.needsRender = true;
  }

  async loadRobot(url, servos) {
    const text = await (await fetch(url)).text();
    const loader = new URDFLoader();
    loader.parseVisual = true;
    loader.parseCollision = true;  // this URDF has only collision shapes: they are the drawing
    const robot = loader.parse(text);
    robot.traverse((o) => {
      if (o.isMesh) o.material = this.robotMaterial;
    });
    for (const name of Object.keys(robot.joints)) robot.joints[name].ignoreLimits = true;
    const missing = servos.filter((s) => !(s.joint in robot.joints)).map((s) => s.joint);
    if (missing.length) throw new Error(`the URDF has no joint ${missing.join(', ')} (servo map)`);
    robot.rotation.order = 'ZYX';
    this.world.add(robot);
    this.robot = robot;
    this.servos = servos;
  }

  // Footsteps as drawn: planned outlines (sole-sized, centred on the sole from the planned ankle point),
  // actual soles filled. `t` decides which are drawn as done (solid) and which are still to come (faint).
  setPlannedSteps(steps) {
    this.planGroup.clear();
    this.planSteps = steps.map((s) => {
      const c = soleCentreFromAnkle(s);
      const hw = SOLE.length / 2, hh = SOLE.width / 2;
      const g = new THREE.BufferGeometry().setFromPoints([
        new THREE.Vector3(-hw, -hh, 0), new THREE.Vector3(hw, -hh, 0), new THREE.Vector3(hw, hh, 0), new THREE.Vector3(-hw, hh, 0)]);
      const line = new THREE.LineLoop(g, this.planMaterials[0]);
      line.position.set(c.x, c.y, 0.0015);
      line.rotation.z = s.yaw;
      line.renderOrder = 3;
      line.userData.step = s;
      this.planGroup.add(line);
      return line;
    });
  }

  setActualSteps(steps) {
    this.stepGroup.clear();
    const geometry = new THREE.PlaneGeometry(SOLE.length, SOLE.width);
    this.actualSteps = steps.map((s) => {
      const m = new THREE.Mesh(geometry, this.stepMaterials[0]);
      m.position.set(s.x, s.y, 0.001);
      m.rotation.z = s.yaw;
      m.renderOrder = 2;
      m.userData.step = s;
      this.stepGroup.add(m);
      return m;
    });
  }

  // The state at one ground-truth row (and the darwin-walk row that goes with it, or -1).
  update(truth, row, walk, walkRow) {
    if (row < 0) return;
    const g = (name) => truth.get(name, row);
    const t = g('t');
    if (this.robot) {
      this.robot.position.set(g('base_x'), g('base_y'), g('base_z'));
      this.robot.rotation.set(g('roll'), g('pitch'), g('yaw'), 'ZYX');
      for (const s of this.servos) this.robot.setJointValue(s.joint, s.sign * (truth.get(s.column, row) - s.offset));
    }
    for (const line of this.planSteps) line.material = this.planMaterials[line.userData.step.t0 <= t ? 0 : 1];
    for (const m of this.actualSteps) m.material = this.stepMaterials[m.userData.step.t0 <= t ? 0 : 1];

    const show = (obj, x, y, z) => {
      obj.visible = Number.isFinite(x) && Number.isFinite(y);
      if (obj.visible) obj.position.set(x, y, z ?? obj.position.z);
    };
    show(this.cop, truth.has('cop_x') ? g('cop_x') : NaN, truth.has('cop_y') ? g('cop_y') : NaN);
    const cx = truth.has('com_x') ? g('com_x') : NaN, cy = truth.has('com_y') ? g('com_y') : NaN, cz = g('com_z');
    show(this.comGround, cx, cy);
    show(this.com, cx, cy, cz);
    this.comLine.visible = this.com.visible;
    if (this.comLine.visible) {
      const p = this.comLine.geometry.attributes.position;
      p.setXYZ(0, cx, cy, 0.003);
      p.setXYZ(1, cx, cy, cz);
      p.needsUpdate = true;
      this.comLine.computeLineDistances();
    }
    this.fillTrail(this.copTrail, truth.col('t'), truth.has('cop_x') ? truth.col('cop_x') : null,
      truth.has('cop_y') ? truth.col('cop_y') : null, row, t);
    if (walk && walkRow >= 0) {
      show(this.zmp, walk.get('zmp_ref_x', walkRow), walk.get('zmp_ref_y', walkRow), 0.0025);
      this.fillTrail(this.zmpTrail, null, walk.col('zmp_ref_x'), walk.col('zmp_ref_y'), walkRow, t);
    } else {
      this.zmp.visible = false;
      this.zmpTrail.geometry.setDrawRange(0, 0);
    }

    const fx = truth.has('push_fx') ? g('push_fx') : 0, fy = truth.has('push_fy') ? g('push_fy') : 0,
      fz = truth.has('push_fz') ? g('push_fz') : 0;
    const f = Math.hypot(fx, fy, fz);
    this.push.visible = f > 1e-3 && this.robot !== null;
    if (this.push.visible) {
      this.robot.updateMatrixWorld(true);
      const at = PUSH_POINT.clone().applyMatrix4(this.robotMatrixInWorld());
      const dir = new THREE.Vector3(fx, fy, fz).normalize();
      const len = Math.max(0.04, f * PUSH_M_PER_N);
      this.push.position.copy(at.clone().addScaledVector(dir, -len));
      this.push.setDirection(dir);
      this.push.setLength(len, Math.min(0.03, len * 0.35), Math.min(0.018, len * 0.2));
    }

    if (this.followRobot && this.robot) {
      const nt = new THREE.Vector3(g('base_x'), g('base_y'), 0.2);
      const d = this.toThree(nt).sub(this.controls.target);
      this.controls.target.add(d);
      this.camera.position.add(d);
      this.controls.update();
    }
  }

  // The last TRAIL_S seconds up to `row`, as a line on the ground.
  fillTrail(line, times, xs, ys, row, t) {
    if (!xs || !ys) {
      line.geometry.setDrawRange(0, 0);
      return;
    }
    const p = line.geometry.attributes.position;
    const n = Math.min(line.capacity, row + 1, times ? Infinity : Math.round(TRAIL_S / 0.01));
    let k = 0;
    for (let i = row - n + 1; i <= row; ++i) {
      if (times && times[i] < t - TRAIL_S) continue;
      if (!Number.isFinite(xs[i]) || !Number.isFinite(ys[i])) continue;
      p.setXYZ(k++, xs[i], ys[i], 0.002);
    }
    p.needsUpdate = true;
    line.geometry.setDrawRange(0, k);
  }

  // The robot's root link (the trunk) relative to the world group, and any link's point in the world frame.
  robotMatrixInWorld() {
    this.robot.updateMatrix();
    return this.robot.matrix;
  }
  linkPoint(link, p) {
    const l = this.robot.links[link];
    if (!l) throw new Error(`no link ${link}`);
    this.world.updateMatrixWorld(true);
    const inverse = this.world.matrixWorld.clone().invert();
    const v = new THREE.Vector3(p[0], p[1], p[2]).applyMatrix4(l.matrixWorld).applyMatrix4(inverse);
    return [v.x, v.y, v.z];
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }
}
