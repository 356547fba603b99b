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
const COM_DASHES = 64;  // up to 1 m
const TRAIL_S = 1.5;

// Without a GPU (SwiftShader, llvmpipe: WebGL drawn by the CPU) every pixel of a frame costs CPU time the
// simulator on the same machine needs: no multisampling, and the 3D view drawn at most this many pixels
// (scaled up to its size on the page). `?quality=full` in the page's URL turns this off.
export const SOFTWARE_PIXELS = 160000;
const SOFTWARE_RENDERER = /SwiftShader|llvmpipe|softpipe|software|Basic Render/i;

// Everything but the robot in one shader: three.js compiles one program per material kind and per
// opaque / transparent and with / without normals, and without a GPU each costs a few hundred ms before the
// first frame. So lines too are drawn with MeshBasicMaterial, all of them "transparent" (blended: opacity 1
// looks the same) and their geometries without the normals an unlit material does not use.
function basic(parameters) {
  return new THREE.MeshBasicMaterial({ transparent: true, ...parameters });
}
function flat(geometry) {
  geometry.deleteAttribute('normal');
  return geometry;
}

function rendererName(gl) {
  const ext = gl.getExtension('WEBGL_debug_renderer_info');
  return String(gl.getParameter(ext ? ext.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
}

export class Scene {
  constructor(canvas) {
    // The context is made without multisampling first; on a GPU it is made again with it (a new canvas:
    // one canvas has one context), which costs milliseconds there.
    const full = new URLSearchParams(location.search).get('quality') === 'full';
    const attributes = { alpha: false, antialias: false, depth: true, stencil: false, powerPreference: 'high-performance' };
    let gl = canvas.getContext('webgl2', attributes);
    this.rendererName = gl ? rendererName(gl) : 'none';
    this.software = SOFTWARE_RENDERER.test(this.rendererName) && !full;
    if (gl && !this.software) {
      const fresh = canvas.cloneNode(false);
      canvas.replaceWith(fresh);
      canvas = fresh;
      gl = canvas.getContext('webgl2', { ...attributes, antialias: true });
    }
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, context: gl ?? undefined });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    // three's shaders, not ours: without a GPU each check is a round trip that waits for the compiler
    if (this.software) this.renderer.debug.checkShaderErrors = false;
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xeef1f5);
    this.camera = new THREE.PerspectiveCamera(38, 1, 0.01, 50);
    this.world = new THREE.Group();  // z-up world
    this.world.rotation.x = -Math.PI / 2;
    this.scene.add(this.world);

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8d8d, 2.2));  // (the ground's colour below)
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(1.5, 3, 1);
    this.scene.add(sun);

    // The ground is flat and the lights are uniform: its lit colour is one colour, the Lambert shading of the
    // hemisphere and the sun for a normal straight up (three.js: (irradiance / pi) * albedo), drawn unlit.
    const up = new THREE.Vector3(0, 1, 0), sunDir = sun.position.clone().normalize();
    const groundColor = new THREE.Color(COLORS.ground).multiplyScalar((2.2 + 1.6 * Math.max(0, up.dot(sunDir))) / Math.PI);
    const ground = new THREE.Mesh(flat(new THREE.PlaneGeometry(20, 20)), basic({ color: groundColor }));
    ground.position.z = -0.0005;
    this.world.add(ground);
    // The 10 cm grid (the axes through the origin darker): plain line segments in two colours rather than
    // GridHelper's per-vertex colours, which would be one more shader to compile (slow without a GPU).
    const gridLines = (keep) => {
      const points = [];
      for (let i = -100; i <= 100; ++i) {
        if (!keep(i)) continue;
        const c = i * 0.1;
        points.push(c, -10, 0, c, 10, 0, -10, c, 0, 10, c, 0);
      }
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.Float32BufferAttribute(points, 3));
      return g;
    };
    for (const [keep, color] of [[(i) => i !== 0, 0xc4c7bd], [(i) => i === 0, 0xa8aca0]]) {
      const grid = new THREE.LineSegments(gridLines(keep), basic({ color }));
      grid.renderOrder = 1;  // over the ground (both are drawn among the transparent things)
      this.world.add(grid);
    }

    // Footsteps: all planned outlines in one vertex buffer, all actual soles in another, each drawn by two
    // objects (done: solid, to come: faint) over the two parts of it (steps are sorted by their start).
    this.planGroup = new THREE.Group();
    this.stepGroup = new THREE.Group();
    this.world.add(this.planGroup, this.stepGroup);
    this.planMaterials = [
      basic({ color: COLORS.plan }),
      basic({ color: COLORS.plan, transparent: true, opacity: 0.25 }),
    ];
    this.stepMaterials = [
      basic({ color: COLORS.steps, transparent: true, opacity: 0.55, depthWrite: false }),
      basic({ color: COLORS.steps, transparent: true, opacity: 0.15, depthWrite: false }),
    ];
    // One drawn object per material, all over the group's one buffer: `Kind` is LineSegments or Mesh.
    const drawnOver = (Kind, materials, group, z, renderOrder) => materials.map((m) => {
      const o = new Kind(new THREE.BufferGeometry(), m);
      o.position.z = z;
      o.renderOrder = renderOrder;
      o.frustumCulled = false;
      group.add(o);
      return o;
    });
    this.planDrawn = drawnOver(THREE.LineSegments, this.planMaterials, this.planGroup, 0.0015, 3);
    this.stepDrawn = drawnOver(THREE.Mesh, this.stepMaterials, this.stepGroup, 0.001, 2);
    this.planSteps = [];
    this.actualSteps = [];

    const disc = (r, color, z) => {
      const m = new THREE.Mesh(flat(new THREE.CircleGeometry(r, 32)), basic({ color, depthTest: false }));
      m.position.z = z;
      m.renderOrder = 5;
      this.world.add(m);
      return m;
    };
    this.cop = disc(0.008, COLORS.cop, 0.002);
    this.zmp = new THREE.Mesh(flat(new THREE.RingGeometry(0.009, 0.014, 32)),
      basic({ color: COLORS.zmp, depthTest: false }));
    this.zmp.renderOrder = 6;
    this.world.add(this.zmp);
    this.comGround = disc(0.007, COLORS.com, 0.003);
    this.com = new THREE.Mesh(flat(new THREE.SphereGeometry(0.009, 16, 12)), basic({ color: COLORS.com, depthTest: false }));
    this.com.renderOrder = 7;
    this.world.add(this.com);
    // COM to the ground, dashed (10 mm dashes, 6 mm gaps): the dashes as segments, so the plain line shader.
    const dashes = new THREE.BufferGeometry();
    dashes.setAttribute('position', new THREE.BufferAttribute(new Float32Array(COM_DASHES * 6), 3));
    this.comLine = new THREE.LineSegments(dashes, basic({ color: COLORS.com, depthTest: false }));
    this.comLine.frustumCulled = false;
    this.comLine.renderOrder = 7;
    this.world.add(this.comLine);
    this.copTrail = this.trail(COLORS.cop);
    this.zmpTrail = this.trail(COLORS.zmp);
    this.push = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, COLORS.push, 0.03, 0.018);
    this.push.visible = false;
    this.push.line.material = basic({ color: COLORS.push });
    this.push.cone.material = basic({ color: COLORS.push });
    if (this.push.cone.geometry.hasAttribute('normal')) flat(this.push.cone.geometry);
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
    const line = new THREE.Line(geometry, basic({ color, transparent: true, opacity: 0.7, depthTest: false }));
    line.renderOrder = 4;
    line.frustumCulled = false;
    line.capacity = n;
    this.world.add(line);
    return line;
  }

  resize() {
    const el = this.canvas.parentElement;
    const w = Math.max(1, el.clientWidth), h = Math.max(1, el.clientHeight);
    const dpr = window.devicePixelRatio || 1;
    this.renderer.setPixelRatio(this.software ? Math.min(dpr, Math.sqrt(SOFTWARE_PIXELS / (w * h))) : dpr);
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
  // actual soles filled. `update` decides which are drawn as done (solid) and which are still to come (faint).
  setPlannedSteps(steps) {
    this.planSteps = steps;
    const hw = SOLE.length / 2, hh = SOLE.width / 2;
    const corners = [[-hw, -hh], [hw, -hh], [hw, -hh], [hw, hh], [hw, hh], [-hw, hh], [-hw, hh], [-hw, -hh]];  // 4 edges
    this.setStepBuffer(this.planDrawn, steps, corners, (s) => ({ ...soleCentreFromAnkle(s), yaw: s.yaw }));
  }

  setActualSteps(steps) {
    this.actualSteps = steps;
    const hw = SOLE.length / 2, hh = SOLE.width / 2;
    const corners = [[-hw, -hh], [hw, -hh], [hw, hh], [-hw, -hh], [hw, hh], [-hw, hh]];  // 2 triangles
    this.setStepBuffer(this.stepDrawn, steps, corners, (s) => s);
  }

  setStepBuffer(objects, steps, corners, centre) {
    const v = new Float32Array(steps.length * corners.length * 3);
    let k = 0;
    for (const s of steps) {
      const c = centre(s), cos = Math.cos(c.yaw), sin = Math.sin(c.yaw);
      for (const [dx, dy] of corners) {
        v[k++] = c.x + cos * dx - sin * dy;
        v[k++] = c.y + sin * dx + cos * dy;
        v[k++] = 0;
      }
    }
    const position = new THREE.BufferAttribute(v, 3);
    for (const o of objects) {
      o.geometry.dispose();
      o.geometry = new THREE.BufferGeometry();
      o.geometry.setAttribute('position', position);
      o.geometry.setDrawRange(0, 0);
    }
    objects.perStep = corners.length;
    this.needsRender = true;
  }

  // Steps begun by time t (sorted by t0): drawn solid; the rest faint.
  showStepsAt(objects, steps, t) {
    let lo = 0, hi = steps.length;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (steps[mid].t0 <= t) lo = mid + 1; else hi = mid;
    }
    const n = objects.perStep ?? 0;
    objects[0].geometry.setDrawRange(0, lo * n);
    objects[1].geometry.setDrawRange(lo * n, (steps.length - lo) * n);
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
    this.showStepsAt(this.planDrawn, this.planSteps, t);
    this.showStepsAt(this.stepDrawn, this.actualSteps, t);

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
      let k = 0;
      for (let z = 0.003; z < cz && k < COM_DASHES; z += 0.016, ++k) {
        p.setXYZ(2 * k, cx, cy, z);
        p.setXYZ(2 * k + 1, cx, cy, Math.min(cz, z + 0.01));
      }
      p.needsUpdate = true;
      this.comLine.geometry.setDrawRange(0, 2 * k);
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

  // Without a GPU each shader takes a few hundred ms to compile and each new kind of draw (shader, blending,
  // lines or triangles) as long again to build for the CPU renderer, the first time it is drawn. So every
  // kind of thing the view draws (footsteps, trails, the push arrow, the COM line, a mesh in the robot's
  // material) is put in the scene shrunk to nothing and its shaders compiled (prepare: the compiler runs
  // while the page goes on, as long as nothing asks about the result), then drawn once (warmUp) while the
  // logs are still coming in, instead of all of it in the first frame with the data.
  prepare() {
    const dot = { foot: 'l', x: 0, y: 0, yaw: 0, t0: 0, t1: 0 };
    this.dummy = { plan: [dot, { ...dot, t0: 1 }], actual: [dot, { ...dot, t0: 1 }],
      stand: new THREE.Mesh(new THREE.BoxGeometry(1e-6, 1e-6, 1e-6), this.robotMaterial) };
    this.dummy.stand.position.copy(this.target);
    this.world.add(this.dummy.stand);
    this.setPlannedSteps(this.dummy.plan);
    this.setActualSteps(this.dummy.actual);
    this.renderer.compile(this.scene, this.camera);
  }

  warmUp() {
    const d = this.dummy;
    if (!d) return;
    this.dummy = null;
    const push = this.push.visible;
    this.push.visible = true;
    this.push.setLength(1e-6, 1e-6, 1e-6);
    for (const line of [this.copTrail, this.zmpTrail, this.comLine]) if (line.geometry.drawRange.count === 0) line.geometry.setDrawRange(0, 2);
    const steps = [this.planDrawn, this.stepDrawn];
    for (const objects of steps) objects.forEach((o) => o.scale.setScalar(1e-6));
    if (this.planSteps === d.plan) this.showStepsAt(this.planDrawn, d.plan, 0.5);
    if (this.actualSteps === d.actual) this.showStepsAt(this.stepDrawn, d.actual, 0.5);
    this.render();
    for (const objects of steps) objects.forEach((o) => o.scale.setScalar(1));
    if (this.planSteps === d.plan) this.setPlannedSteps([]);  // unless the real ones came meanwhile
    if (this.actualSteps === d.actual) this.setActualSteps([]);
    this.push.visible = push;
    this.world.remove(d.stand);
    d.stand.geometry.dispose();
    this.needsRender = true;
  }

  // Resolves with performance.now() once the GPU (or the CPU drawing for it) has finished everything
  // asked of it so far: a WebGL2 fence, polled without blocking. What render() returns is only the time
  // the commands were sent; this is when the frame's pixels exist.
  whenDrawn() {
    const gl = this.renderer.getContext();
    if (typeof gl.fenceSync !== 'function') return new Promise((r) => setTimeout(() => r(performance.now()), 0));
    const sync = gl.fenceSync(gl.SYNC_GPU_COMMANDS_COMPLETE, 0);
    gl.flush();
    return new Promise((resolve) => {
      const poll = () => {
        if (gl.isContextLost() || gl.getSyncParameter(sync, gl.SYNC_STATUS) === gl.SIGNALED) {
          gl.deleteSync(sync);
          resolve(performance.now());
        } else {
          setTimeout(poll, 1);
        }
      };
      setTimeout(poll, 0);
    });
  }
}
