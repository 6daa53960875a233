// SPDX-License-Identifier: Apache-2.0
// armmon's view (docs/view.md). The scene comes once (geometry: DH table, peg and hole outlines, block), then
// frames (joints, poses, wrench, ALTER offset, the command's words). Units: mm, degrees, N, N.mm; W is z up.
// What the page knows is also written to document.body.dataset (frames, t, forceArrow, ...) for the tests.
"use strict";

const FORCE_SCALE = 2.5;    // mm of arrow per N
const TORQUE_SCALE = 0.02;  // mm of arrow per N.mm
const CHART_SECONDS = 5;

const state = { scene: null, frame: null, history: [], replay: null, playing: false, speed: 1, t: 0,
                frames: 0, lastWall: null, still: null };
const data = document.body.dataset;
data.frames = "0";

// --- three.js set-up ---
const container = document.getElementById("scene");
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.setClearColor(0x2b3038);
container.appendChild(renderer.domElement);
const scene3 = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(40, 1, 10, 20000);
camera.up.set(0, 0, 1);
camera.position.set(1150, -1000, 950);
const controls = new THREE.OrbitControls(camera, renderer.domElement);
controls.target.set(470, -120, 590);
controls.update();
scene3.add(new THREE.AmbientLight(0xffffff, 0.55));
const sun = new THREE.DirectionalLight(0xffffff, 0.65);
sun.position.set(800, -1200, 2500);
scene3.add(sun);
const floor = new THREE.GridHelper(2000, 20, 0x556070, 0x3a424c);
floor.rotation.x = Math.PI / 2;
scene3.add(floor);

function material(color, extra) {
  return new THREE.MeshLambertMaterial(Object.assign({ color: color }, extra || {}));
}

function mat4(rows) {  // rows 0..2 of a 4x4, translation in mm
  const m = new THREE.Matrix4();
  m.set(rows[0], rows[1], rows[2], rows[3], rows[4], rows[5], rows[6], rows[7],
        rows[8], rows[9], rows[10], rows[11], 0, 0, 0, 1);
  return m;
}

// A cylinder of radius r between points a and b (THREE.Vector3), in parent.
function segment(parent, a, b, r, mat) {
  const d = new THREE.Vector3().subVectors(b, a);
  const len = d.length();
  if (len < 1) return;
  const mesh = new THREE.Mesh(new THREE.CylinderBufferGeometry(r, r, len, 20), mat);
  mesh.position.copy(a).addScaledVector(d, 0.5);
  mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), d.clone().normalize());
  parent.add(mesh);
}

// A prism of outline (array of [x, y]) from z0 to z1 in its own frame.
function prism(outline, z0, z1, mat) {
  const shape = new THREE.Shape(outline.map(p => new THREE.Vector2(p[0], p[1])));
  const g = new THREE.ExtrudeBufferGeometry(shape, { depth: z1 - z0, bevelEnabled: false, curveSegments: 1 });
  g.translate(0, 0, z0);
  return new THREE.Mesh(g, mat);
}

// The band between outline a at za and outline b at zb (same point count): a chamfer.
function band(a, za, b, zb, mat) {
  const pos = [];
  const n = a.length;
  for (let i = 0; i < n; i++) {
    const j = (i + 1) % n;
    const p = [a[i][0], a[i][1], za], q = [a[j][0], a[j][1], za], r = [b[j][0], b[j][1], zb], s = [b[i][0], b[i][1], zb];
    pos.push(...p, ...q, ...r, ...p, ...r, ...s);
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.Float32BufferAttribute(pos, 3));
  g.computeVertexNormals();
  return new THREE.Mesh(g, Object.assign(mat.clone(), { side: THREE.DoubleSide }));
}

// The outline moved out by d along each point's direction from the centroid (exact for a circle; close enough to
// draw a chamfer's other edge).
function grow(outline, d) {
  return outline.map(p => {
    const r = Math.hypot(p[0], p[1]) || 1;
    return [p[0] * (r + d) / r, p[1] * (r + d) / r];
  });
}

function lineLoop(points, color, dashed) {
  const g = new THREE.BufferGeometry().setFromPoints(points);
  const m = dashed ? new THREE.LineDashedMaterial({ color: color, dashSize: 4, gapSize: 3 })
                   : new THREE.LineBasicMaterial({ color: color });
  const line = new THREE.LineLoop(g, m);
  if (dashed) line.computeLineDistances();
  return line;
}

const world = { root: null };

function buildScene(s) {
  if (world.root) scene3.remove(world.root);
  const root = new THREE.Group();
  world.root = root;
  scene3.add(root);
  const armMat = material(0xd8a060), jointMat = material(0x8c6a40), darkMat = material(0x505862);
  // The pedestal up to DH frame 0, and one group per DH frame (placed each frame from the joints).
  const base = new THREE.Group();
  base.matrixAutoUpdate = false;
  base.matrix.copy(mat4(s.X_W0));
  root.add(base);
  segment(base, new THREE.Vector3(0, 0, -s.X_W0[11]), new THREE.Vector3(0, 0, 0), 90, darkMat);
  const links = [];
  const radii = [80, 70, 55, 40, 35, 30];
  for (let i = 0; i < 6; i++) {
    const g = new THREE.Group();
    g.matrixAutoUpdate = false;
    base.add(g);
    links.push(g);
  }
  world.base = base;
  world.links = links;
  world.linkParts = [];
  // The link from frame i-1 to frame i is drawn in frame i-1's group once q is known: it does not depend on q_i
  // except through Rz(q_i), so each link is built in a child of frame i-1 turned by q_i.
  world.turns = [];
  for (let i = 0; i < 6; i++) {
    const parent = i === 0 ? base : links[i - 1];
    const turn = new THREE.Group();
    parent.add(turn);
    world.turns.push(turn);
    const d = s.dh[i][0], a = s.dh[i][1];
    // The joint's own cylinder along z of frame i-1, then the offset d along z and the length a along x.
    const joint = new THREE.Mesh(new THREE.CylinderBufferGeometry(radii[i] * 1.1, radii[i] * 1.1, radii[i] * 1.6, 24), jointMat);
    joint.rotation.x = Math.PI / 2;
    turn.add(joint);
    segment(turn, new THREE.Vector3(0, 0, 0), new THREE.Vector3(0, 0, d), radii[i], armMat);
    segment(turn, new THREE.Vector3(0, 0, d), new THREE.Vector3(a, 0, d), radii[i], armMat);
  }
  // The flange's payload: the gripper (a box from F along z) and the peg at T.
  const tool = new THREE.Group();
  tool.matrixAutoUpdate = false;
  root.add(tool);
  world.tool = tool;  // placed at X_WT (or the true peg pose)
  const zF = -(s.gripper_length + s.peg_length);  // F in T
  const grip = new THREE.Mesh(new THREE.BoxBufferGeometry(46, 60, s.gripper_length), darkMat);
  grip.position.set(0, 0, zF + s.gripper_length / 2);
  tool.add(grip);
  const pegMat = material(0x40c8c0);
  const c = s.peg_tip_chamfer;
  tool.add(prism(s.peg_outline, -s.peg_length, -c, pegMat));
  if (c > 0) tool.add(band(s.peg_outline, -c, grow(s.peg_outline, -c), 0, pegMat));
  const tip = new THREE.Mesh(new THREE.ShapeBufferGeometry(new THREE.Shape(grow(s.peg_outline, -c).map(p => new THREE.Vector2(p[0], p[1])))), pegMat);
  tip.rotation.x = Math.PI;  // faces +z of T (down)
  tool.add(tip);
  const target = new THREE.Mesh(new THREE.SphereBufferGeometry(2.5, 12, 8), material(0xff3030));
  target.position.set(s.target_point[0], s.target_point[1], 0.5);
  tool.add(target);
  // The block in K: slab under the hole, walls round it, the chamfer, the top face.
  const block = new THREE.Group();
  block.matrixAutoUpdate = false;
  block.matrix.copy(mat4(s.X_WK));
  root.add(block);
  world.block = block;
  const blockMat = material(0x8090a8), holeMat = material(0x5a6678);
  const hw = s.block_half_width, h = s.block_height, depth = s.hole_depth, ch = s.hole_chamfer;
  const square = [[-hw, -hw], [hw, -hw], [hw, hw], [-hw, hw]];
  const slab = new THREE.Mesh(new THREE.BoxBufferGeometry(2 * hw, 2 * hw, h - depth), blockMat);
  slab.position.set(0, 0, -depth - (h - depth) / 2);
  block.add(slab);
  const withHole = (outline) => {
    const sh = new THREE.Shape(square.map(p => new THREE.Vector2(p[0], p[1])));
    sh.holes.push(new THREE.Path(outline.slice().reverse().map(p => new THREE.Vector2(p[0], p[1]))));
    return sh;
  };
  const walls = new THREE.Mesh(new THREE.ExtrudeBufferGeometry(withHole(s.hole_outline),
                               { depth: depth - ch, bevelEnabled: false, curveSegments: 1 }), blockMat);
  walls.position.z = -depth;
  block.add(walls);
  const top = grow(s.hole_outline, ch);
  if (ch > 0) {
    block.add(band(s.hole_outline, -ch, top, 0, holeMat));
    const face = new THREE.Mesh(new THREE.ShapeBufferGeometry(withHole(top)), blockMat);
    block.add(face);
  }
  const bottom = new THREE.Mesh(new THREE.ShapeBufferGeometry(new THREE.Shape(s.hole_outline.map(p => new THREE.Vector2(p[0], p[1])))), holeMat);
  bottom.position.z = -depth + 0.2;
  block.add(bottom);
  // The vision estimate: the hole's outline where locate-hole puts it, dashed.
  if (s.X_WH_estimate) {
    const est = new THREE.Group();
    est.matrixAutoUpdate = false;
    est.matrix.copy(mat4(s.X_WH_estimate));
    // H's y is K's -y: the K outline mirrored, 1 mm above the face (H's z points down).
    est.add(lineLoop(s.hole_outline.map(p => new THREE.Vector3(p[0], -p[1], -1)), 0xffffff, true));
    root.add(est);
  }
  // The wrench at S, the threshold box, the ALTER offset, the contact normal (truth).
  world.force = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 1, 0xff4040, 12, 8);
  world.torque = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 1, 0xe070ff, 10, 6);
  world.alter = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 1, 0xf0c040, 8, 5);
  world.normal = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 60, 0x60ff60, 10, 6);
  // Drawn over everything (meshcat's overlays): the wrench at the tip is inside the hole when it matters.
  for (const a of [world.force, world.torque, world.alter, world.normal]) {
    a.visible = false;
    overlay(a);
    root.add(a);
  }
  world.threshold = new THREE.Group();
  world.threshold.matrixAutoUpdate = false;
  world.threshold.visible = false;
  world.thresholdKey = null;
  root.add(world.threshold);
  world.arm = [base];
  // ?camera=work: close on the block's top face instead of the whole cell (stills of a stage).
  if (new URLSearchParams(location.search).get("camera") === "work") {
    const x = s.X_WK[3], y = s.X_WK[7], z = s.X_WK[11];
    controls.target.set(x, y, z + 40);
    camera.position.set(x + 330, y - 380, z + 260);
    controls.update();
  }
  resize();
}

// DH: A_i = Rz(q) Tz(d) Tx(a) Rx(alpha); link i's group holds X_0i, its turn (in frame i-1) Rz(q_i).
function placeArm(qDeg) {
  const s = state.scene;
  const X = new THREE.Matrix4();
  for (let i = 0; i < 6; i++) {
    const q = qDeg[i] * Math.PI / 180, d = s.dh[i][0], a = s.dh[i][1], alpha = s.dh[i][2];
    X.multiply(new THREE.Matrix4().makeRotationZ(q))
      .multiply(new THREE.Matrix4().makeTranslation(a, 0, d))
      .multiply(new THREE.Matrix4().makeRotationX(alpha));
    world.links[i].matrix.copy(X);
    world.links[i].matrixWorldNeedsUpdate = true;
    world.turns[i].rotation.z = q;
  }
}

function overlay(object) {
  object.traverse(o => {
    if (o.material) { o.material.depthTest = false; o.material.transparent = true; }
    o.renderOrder = 10;
  });
}

// The active MCOMPLY's force threshold, in S: for each monitored force axis a square across it at +-threshold
// (at the arrow's scale), where the force arrow's tip crossing it stops the motion.
function buildThreshold(thr) {
  const g = world.threshold;
  while (g.children.length) g.remove(g.children[0]);
  const half = 12;
  for (let axis = 0; axis < 3; axis++) {
    if (!(Math.abs(thr[axis]) > 0)) continue;
    for (const sign of [-1, 1]) {
      const d = sign * Math.abs(thr[axis]) * FORCE_SCALE;
      const corners = [[-half, -half], [half, -half], [half, half], [-half, half]].map(([u, v]) => {
        const p = [0, 0, 0];
        p[axis] = d;
        p[(axis + 1) % 3] = u;
        p[(axis + 2) % 3] = v;
        return new THREE.Vector3(p[0], p[1], p[2]);
      });
      g.add(lineLoop(corners, 0xff9090, false));
    }
  }
  overlay(g);
}

function thresholdOf(command) {
  const m = /threshold=#\(([^)]*)\)/.exec(command || "");
  return m ? m[1].trim().split(/\s+/).map(Number) : null;
}

function setArrow(arrow, origin, v, scale) {
  const len = v.length() * scale;
  if (!(len >= 0.5)) { arrow.visible = false; return 0; }  // NaN too
  arrow.visible = true;
  arrow.position.copy(origin);
  arrow.setDirection(v.clone().normalize());
  arrow.setLength(len, Math.min(14, len * 0.4), Math.min(9, len * 0.25));
  return len;
}

// f: {t, q, X_WT, X_WS, wrench, moved, command, stage, reason, X_WT_peg?, depth?, contacts?, normal?}
function drawFrame(f) {
  const s = state.scene;
  placeArm(f.q);
  world.tool.matrix.copy(mat4(f.X_WT_peg || f.X_WT));
  world.tool.matrixWorldNeedsUpdate = true;
  const XS = mat4(f.X_WS || f.X_WT);
  const origin = new THREE.Vector3().setFromMatrixPosition(XS);
  const R = new THREE.Matrix4().extractRotation(XS);
  const force = new THREE.Vector3(f.wrench[0], f.wrench[1], f.wrench[2]).applyMatrix4(R);
  const torque = new THREE.Vector3(f.wrench[3], f.wrench[4], f.wrench[5]).applyMatrix4(R);
  const forceLen = setArrow(world.force, origin, force, FORCE_SCALE);
  setArrow(world.torque, origin, torque, TORQUE_SCALE);
  const thr = thresholdOf(f.command);
  if (thr && f.stage !== "idle") {
    const key = thr.join(" ");
    if (key !== world.thresholdKey) { buildThreshold(thr); world.thresholdKey = key; }
    world.threshold.matrix.copy(XS);
    world.threshold.matrixWorldNeedsUpdate = true;
    world.threshold.visible = true;
  } else {
    world.threshold.visible = false;
  }
  const XT = mat4(f.X_WT);
  const tipT = new THREE.Vector3().setFromMatrixPosition(XT);
  const RT = new THREE.Matrix4().extractRotation(XT);
  const moved = new THREE.Vector3(f.moved[0], f.moved[1], f.moved[2]).applyMatrix4(RT);
  setArrow(world.alter, tipT.clone().sub(moved), moved, 1);
  if (f.normal && f.contacts > 0) {
    setArrow(world.normal, new THREE.Vector3().setFromMatrixPosition(mat4(f.X_WT_peg || f.X_WT)),
             new THREE.Vector3(f.normal[0], f.normal[1], f.normal[2]), 50);
  } else {
    world.normal.visible = false;
  }
  data.forceArrow = forceLen.toFixed(2);
  data.t = f.t.toFixed(3);
  const depth = f.depth !== undefined ? f.depth : s.nominal_top_z - f.X_WT[11];
  status(f, depth);
  return depth;
}

// A number for the status line; the server writes a non-finite value (a protective stop's cause) as null.
function fmt(v, n) {
  if (v === null || !isFinite(v)) return " nan";
  return (v >= 0 ? " " : "") + v.toFixed(n === undefined ? 1 : n);
}

function status(f, depth) {
  const s = state.scene;
  const words = [s.mode === "replay" ? s.title : "live", "t=" + f.t.toFixed(3) + " s", "timing " + s.timing,
                 "stage " + (f.stage || "-"),
                 "f=(" + [0, 1, 2].map(i => fmt(f.wrench[i])).join(",") + ") N",
                 (f.depth !== undefined ? "depth " : "depth (arm) ") + fmt(depth, 2) + " mm"];
  if (f.reason) words.push("last: " + f.reason + (f.detail ? " (" + f.detail + ")" : ""));
  if (f.command) words.push(f.command);
  if (!s.truth) words.push("[no ground truth: --scoring yes shows it]");
  document.getElementById("status").textContent = words.join("  |  ");
  data.stage = f.stage || "";
  data.reason = f.reason || "";
}

// --- the strip chart: fx fy fz (left axis, N) and depth (right axis, mm) over the last seconds ---
const chart = document.getElementById("chart");
function drawChart() {
  const ctx = chart.getContext("2d");
  const w = chart.width, h = chart.height;
  ctx.fillStyle = "#16191d";
  ctx.fillRect(0, 0, w, h);
  const hist = state.history;
  if (!hist.length) return;
  const tEnd = hist[hist.length - 1].t, tStart = tEnd - CHART_SECONDS;
  let fmax = 5, dmin = 0, dmax = 1;
  for (const p of hist) {
    fmax = Math.max(fmax, Math.abs(p.f[0]), Math.abs(p.f[1]), Math.abs(p.f[2]));
    dmin = Math.min(dmin, p.d); dmax = Math.max(dmax, p.d);
  }
  const x = t => 40 + (t - tStart) / CHART_SECONDS * (w - 90);
  const yf = v => h / 2 - v / fmax * (h / 2 - 8);
  const yd = v => h - 8 - (v - dmin) / (dmax - dmin) * (h - 16);
  ctx.strokeStyle = "#39414b";
  ctx.beginPath(); ctx.moveTo(40, yf(0)); ctx.lineTo(w - 50, yf(0)); ctx.stroke();
  const series = [[p => yf(p.f[0]), "#ff5050"], [p => yf(p.f[1]), "#50e050"], [p => yf(p.f[2]), "#5090ff"], [p => yd(p.d), "#f0c040"]];
  for (const [y, color] of series) {
    ctx.strokeStyle = color;
    ctx.beginPath();
    hist.forEach((p, i) => (i ? ctx.lineTo(x(p.t), y(p)) : ctx.moveTo(x(p.t), y(p))));
    ctx.stroke();
  }
  ctx.fillStyle = "#c0c0c0";
  ctx.font = "11px monospace";
  ctx.fillText("+" + fmax.toFixed(0) + " N", 2, 12);
  ctx.fillText("-" + fmax.toFixed(0) + " N", 2, h - 4);
  ctx.fillStyle = "#f0c040";
  ctx.fillText(dmax.toFixed(1) + " mm", w - 48, 12);
  ctx.fillText(dmin.toFixed(1) + " mm", w - 48, h - 4);
  ctx.fillStyle = "#909090";
  ctx.fillText("fx fy fz, depth: last " + CHART_SECONDS + " s", 44, 12);
}

function remember(f, depth) {
  state.history.push({ t: f.t, f: f.wrench, d: depth });
  const tEnd = f.t;
  while (state.history.length && (state.history[0].t < tEnd - CHART_SECONDS || state.history[0].t > tEnd)) {
    state.history.shift();
  }
}

// --- screen regions of the arm and the block, for the tests' pixel checks ---
function screenBox(object) {
  const box = new THREE.Box3().setFromObject(object);
  if (box.isEmpty()) return null;
  const r = renderer.domElement.getBoundingClientRect();
  let x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (let i = 0; i < 8; i++) {
    const p = new THREE.Vector3(i & 1 ? box.max.x : box.min.x, i & 2 ? box.max.y : box.min.y, i & 4 ? box.max.z : box.min.z);
    p.project(camera);
    const sx = r.left + (p.x + 1) / 2 * r.width, sy = r.top + (1 - p.y) / 2 * r.height;
    x0 = Math.min(x0, sx); x1 = Math.max(x1, sx); y0 = Math.min(y0, sy); y1 = Math.max(y1, sy);
  }
  return [Math.round(x0), Math.round(y0), Math.round(x1), Math.round(y1)].join(",");
}

// Frames the page drew over the last second (data.fps): the browser's own rate, beside the server's.
const drawTimes = [];
function render() {
  renderer.render(scene3, camera);
  const now = performance.now();
  drawTimes.push(now);
  while (drawTimes.length && drawTimes[0] < now - 1000) drawTimes.shift();
  data.fps = String(drawTimes.length);
  if (state.scene) {
    data.blockBox = screenBox(world.block) || "";
    data.armBox = screenBox(world.links[2]) || "";
  }
}

// A still's size comes in its address (?size=WxH): headless Chromium's first layout may not be its window's yet.
const fixedSize = /^(\d+)x(\d+)$/.exec(new URLSearchParams(location.search).get("size") || "");
function resize() {
  const w = fixedSize ? Number(fixedSize[1]) : container.clientWidth;
  const h = fixedSize ? Number(fixedSize[2]) - 170 : container.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
  chart.width = (fixedSize ? Number(fixedSize[1]) : window.innerWidth) - 16;
}
window.addEventListener("resize", resize);

// --- live: a WebSocket from armmon serve --view ---
function live() {
  const ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws");
  ws.onmessage = (event) => {
    const m = JSON.parse(event.data);
    if (m.type === "scene") {
      state.scene = m;
      buildScene(m);
      data.scene = "1";
    } else if (m.type === "frame" && state.scene) {
      state.frame = m;
      state.frames++;
      data.frames = String(state.frames);
    }
  };
  ws.onclose = () => { document.getElementById("status").textContent = "the daemon closed the view's connection"; };
  let drawn = null;
  const loop = () => {
    if (state.frame && state.frame !== drawn) {
      drawn = state.frame;
      const depth = drawFrame(drawn);
      remember(drawn, depth);
      drawChart();
    }
    render();
    requestAnimationFrame(loop);
  };
  requestAnimationFrame(loop);
}

// --- replay: the whole trace at once from armmon view ---
function replayFrame(i) {
  const F = state.replay.frames, six = k => F[k].slice(6 * i, 6 * i + 6);
  const X = F.X_WT.slice(12 * i, 12 * i + 12);
  let cmd = null;
  for (const c of state.replay.commands) if (c.t <= F.t[i] + 1e-9) cmd = c;
  const running = cmd && (cmd.end === null || cmd.end < 0 || F.t[i] < cmd.end - 1e-9);  // its last row shows the stop
  return { t: F.t[i], q: six("q"), X_WT: X, X_WS: X, wrench: six("wrench"), moved: six("moved"),
           depth: F.depth[i], contacts: F.contacts[i], normal: F.normal.slice(3 * i, 3 * i + 3),
           command: running ? cmd.text : "", stage: running ? cmd.text.split(" ")[0] : "idle",
           reason: cmd && !running ? cmd.reason : "" };
}

function indexAt(t) {
  const T = state.replay.frames.t;
  let lo = 0, hi = T.length - 1;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (T[mid] <= t) lo = mid; else hi = mid - 1;
  }
  return lo;
}

function showReplayAt(t) {
  const T = state.replay.frames.t;
  state.t = Math.min(Math.max(t, T[0]), T[T.length - 1]);
  const i = indexAt(state.t);
  state.history = [];
  const i0 = indexAt(state.t - CHART_SECONDS);
  const step = Math.max(1, Math.floor((i - i0) / 600));
  for (let k = i0; k <= i; k += step) {
    const f = replayFrame(k);
    state.history.push({ t: f.t, f: f.wrench, d: f.depth });
  }
  drawFrame(replayFrame(i));
  drawChart();
  const slider = document.getElementById("slider");
  const span = T[T.length - 1] - T[0];
  slider.value = String(span > 0 ? Math.round((state.t - T[0]) / span * 1000) : 1000);
  document.getElementById("clock").textContent = state.t.toFixed(2) + " / " + T[T.length - 1].toFixed(2) + " s";
  data.slider = slider.value;
  data.sliderAtEnd = slider.value === slider.max ? "1" : "0";
  data.frames = String(++state.frames);
}

function replay(still) {
  fetch("replay.json").then(r => r.json()).then(m => {
    state.replay = m;
    state.scene = m.scene;
    if (still === null) document.body.classList.add("replay");
    buildScene(m.scene);
    data.scene = "1";
    const T = m.frames.t;
    data.start = String(T[0]);
    data.end = String(T[T.length - 1]);
    if (still !== null) {
      document.getElementById("legend").style.display = "block";
      showReplayAt(still);
      render();
      // Headless Chromium's --screenshot may capture before canvases are composited: show both as images.
      for (const canvas of [renderer.domElement, chart]) {
        const img = new Image();
        img.src = canvas.toDataURL("image/png");
        img.style.display = "block";
        img.style.margin = canvas === chart ? "0 8px" : "0";
        canvas.parentNode.replaceChild(img, canvas);
      }
      document.title = "ready";
      data.ready = "1";
      return;
    }
    document.getElementById("controls").style.display = "block";
    const slider = document.getElementById("slider"), play = document.getElementById("play");
    slider.addEventListener("input", () => {
      state.playing = false;
      play.textContent = "play";
      showReplayAt(T[0] + slider.value / 1000 * (T[T.length - 1] - T[0]));
    });
    play.addEventListener("click", () => {
      if (!state.playing && state.t >= T[T.length - 1]) state.t = T[0];
      state.playing = !state.playing;
      play.textContent = state.playing ? "pause" : "play";
      state.lastWall = null;
    });
    document.getElementById("speed").addEventListener("change", (e) => { state.speed = Number(e.target.value); });
    showReplayAt(T[0]);
    const loop = (wall) => {
      if (state.playing) {
        if (state.lastWall !== null) showReplayAt(state.t + (wall - state.lastWall) / 1000 * state.speed);
        state.lastWall = wall;
        if (state.t >= T[T.length - 1]) { state.playing = false; play.textContent = "play"; }
      }
      render();
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
    data.ready = "1";
  }).catch(e => { document.getElementById("status").textContent = "cannot load the trace: " + e; throw e; });
}

// Test and script hooks: play at a speed from the start; jump to a time.
window.armmonView = {
  play: (speed) => { state.speed = speed || 1; state.t = state.replay.frames.t[0]; state.playing = true; state.lastWall = null; },
  seek: (t) => showReplayAt(t),
};

resize();
const params = new URLSearchParams(location.search);
fetch("mode.json").then(r => r.json()).then(m => {
  if (m.mode === "replay") replay(params.has("still") ? Number(params.get("still")) : null);
  else live();
});
