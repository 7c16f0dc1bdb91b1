/* vdlab: the car in 3-D (the "3-D" screen, vdlab/app/animation.py).
 *
 * The server sends each run once (anim-data: frames at a reduced rate, SI units, ISO 8855 earth axes); this
 * script draws them with three.js (vendor/three, loaded from the app itself) in a requestAnimationFrame
 * loop. The scene is z-up like the run's axes: x forward, y left, z up, so positions and angles are used as
 * they are sent. Per car: a road frame (x, y, road height; yaw, the road's grade and bank), the body in it
 * (CG height above the road, roll and pitch relative to the road, scaled by the exaggeration factor about
 * their start values), four wheels at their wheel-centre heights with steer and spin, and the tire forces
 * as arrows at the contact points (horizontal Fx, Fy in the wheel axes; vertical Fz).
 *
 * The time cursor: hovering or clicking a time plot writes the store time-cursor (source "plot"), which
 * moves the cars; playing or the time slider writes it too (source "anim", at most CURSOR_WRITE_MS apart),
 * and the cursor is drawn as a vertical line on the time plots (an element over the plot, placed with the
 * plot's x axis, at most PLOT_DRAW_MS apart).
 * This script never asks the server anything.
 */
(function () {
  "use strict";

  const SCRIPT_URL = (document.currentScript && document.currentScript.src) || window.location.href;
  const THREE_URL = new URL("vendor/three/three.module.min.js", SCRIPT_URL).href;
  const PLOTS = ["anim-plot", "output-time-plot"];  // time plots that show the cursor
  const CURSOR_WRITE_MS = 200;  // the store time-cursor is written at most this often while playing
  const PLOT_DRAW_MS = 50;  // the plots' cursor line is moved at most this often
  const READOUT_MS = 100;  // the time slider and readout follow the playing time at most this often
  const COLORS = ["#1a56b0", "#d9822b"];  // car 1, car 2
  const SPEEDS = [0.1, 0.25, 0.5, 1, 2, 4];
  const EXAGGERATIONS = [1, 2, 3, 5, 10, 20];
  const CAMERAS = [["chase", "chase (behind car 1)"], ["fixed", "fixed (beside the road)"]];
  const FORCE_LENGTH = 0.8;  // m of arrow for the mean static wheel load
  const VIEW_HEIGHT = 420;  // px
  const VIEW_WIDTH = 1000;  // px at most: software WebGL (no GPU) is bound by the pixels it fills
  const MIN_FPS = 30;  // frames per second the view keeps while playing, lowering its resolution if it must
  const SCALES = [1, 0.75, 0.5, 0.35, 0.25];  // render scales (drawing-buffer pixels per CSS pixel) it may use
  const ADAPT_S = 0.5;  // s of playing over which the frame rate is taken
  const ROAD_COLOR = 0x70747b;  // unlit: the road is most of the picture, and the cheapest to fill

  const S = {
    THREE: null, renderer: null, scene: null, camera: null, world: null, error: null,
    runs: [], cars: [], t0: 0, t1: 0, time: 0, playing: false, speed: 1, exaggeration: 1, cameraMode: "chase",
    forces: true, dirty: true, frames: 0, lastTs: null, lastCursorWrite: 0, cursorPending: false,
    lastPlotDraw: 0, fixedEye: null, ui: null, glInfo: null, pending: null, scale: 1, fps: null, window: null,
    lastReadout: 0, viewWidth: 0, size: "", observed: null, resizeObserver: null,
  };

  // -- the time cursor --------------------------------------------------------------------------------

  function writeCursor(force) {
    const now = performance.now();
    if (!force && now - S.lastCursorWrite < CURSOR_WRITE_MS) { S.cursorPending = true; return; }
    S.lastCursorWrite = now;
    S.cursorPending = false;
    const dc = window.dash_clientside;
    if (dc && dc.set_props) dc.set_props("time-cursor", {data: {t: round(S.time, 4), source: "anim"}});
  }

  // The cursor on a time plot: a thin element over the plot at the time's pixel (the plot's own x axis, so
  // it follows zoom and pan), moved by a CSS transform: cheaper than a Plotly relayout at this rate.
  function drawPlotCursors(now) {
    if (now - S.lastPlotDraw < PLOT_DRAW_MS) return;
    S.lastPlotDraw = now;
    for (const id of PLOTS) {
      const box = document.getElementById(id);
      const gd = box && box.querySelector(".js-plotly-plot");
      const L = gd && gd._fullLayout, ax = L && L.xaxis;
      if (!ax || typeof ax.l2p !== "function" || !L._size) continue;
      let line = gd.querySelector(":scope > .vdlab-time-cursor");
      if (!line) {
        line = document.createElement("div");
        line.className = "vdlab-time-cursor";
        gd.appendChild(line);
      }
      const x = ax._offset + ax.l2p(S.time);
      const shown = S.runs.length > 0 && gd.data && gd.data.length > 0 && x >= ax._offset - 0.5 &&
                    x <= ax._offset + ax._length + 0.5;
      const place = `${L._size.t}/${L._size.h}`;
      if (line.dataset.place !== place) {
        line.style.top = L._size.t + "px";
        line.style.height = L._size.h + "px";
        line.dataset.place = place;
      }
      line.style.display = shown ? "block" : "none";
      line.style.transform = `translateX(${x.toFixed(1)}px)`;
      line.dataset.time = S.time.toFixed(4);
    }
  }

  // -- sampling the frames ----------------------------------------------------------------------------

  function round(v, d) { const k = Math.pow(10, d); return Math.round(v * k) / k; }

  function sample(run, name, t) {
    const f = run.frames, v = f.values[name];
    const k = (t - f.start) / f.step;
    if (!(k > 0)) return v[0];
    if (k >= f.count - 1) return v[f.count - 1];
    const i = Math.floor(k), a = k - i;
    return v[i] + a * (v[i + 1] - v[i]);
  }

  function runEnd(run) { return run.frames.start + (run.frames.count - 1) * run.frames.step; }

  // -- the scene --------------------------------------------------------------------------------------

  function material(color, opacity) {
    const T = S.THREE;
    return new T.MeshLambertMaterial({color: color, transparent: opacity < 1, opacity: opacity});
  }

  function box(size, at, mat, edges) {
    const T = S.THREE;
    const geo = new T.BoxGeometry(size[0], size[1], size[2]);
    const mesh = new T.Mesh(geo, mat);
    mesh.position.set(at[0], at[1], at[2]);
    if (edges) mesh.add(new T.LineSegments(new T.EdgesGeometry(geo), new T.LineBasicMaterial({color: edges})));
    return mesh;
  }

  // The tire forces of one car: two arrows per wheel (in the road plane; vertical), drawn as one set of line
  // segments (the shafts) and one instanced cone mesh (the heads): two draw calls for the eight arrows.
  const ARROW_COLORS = [0xc92a2a, 0x2b8a3e];  // force in the road plane, vertical load
  const HEAD = 0.22;  // m: arrowhead length (half of a shaft, for shorter arrows)

  function forceArrows(count) {
    const T = S.THREE;
    const shafts = new T.BufferGeometry(), colors = [];
    shafts.setAttribute("position", new T.Float32BufferAttribute(new Float32Array(6 * count), 3));
    for (let i = 0; i < count; i++) {
      const c = new T.Color(ARROW_COLORS[i % 2]);
      colors.push(c.r, c.g, c.b, c.r, c.g, c.b);
    }
    shafts.setAttribute("color", new T.Float32BufferAttribute(colors, 3));
    // drawn over the body and the wheels (no depth test, last): the forces are what the arrows are there for
    const lines = new T.LineSegments(shafts, new T.LineBasicMaterial({vertexColors: true, depthTest: false}));
    const heads = new T.InstancedMesh(new T.ConeGeometry(0.08, 1, 8).translate(0, -0.5, 0),
                                      new T.MeshBasicMaterial({depthTest: false}), count);
    for (const part of [lines, heads]) { part.frustumCulled = false; part.renderOrder = 10; }
    for (let i = 0; i < count; i++) heads.setColorAt(i, new T.Color(ARROW_COLORS[i % 2]));
    return {lines: lines, heads: heads, visible: new Array(count).fill(false)};
  }

  const UP = {x: 0, y: 1, z: 0};
  function setArrow(arrows, i, from, dir, length) {
    const T = S.THREE, pos = arrows.lines.geometry.attributes.position, shown = length > 0.005;
    arrows.visible[i] = shown;
    const tip = [from[0] + dir[0] * length, from[1] + dir[1] * length, from[2] + dir[2] * length];
    pos.setXYZ(2 * i, from[0], from[1], from[2]);
    pos.setXYZ(2 * i + 1, shown ? tip[0] : from[0], shown ? tip[1] : from[1], shown ? tip[2] : from[2]);
    pos.needsUpdate = true;
    const head = Math.min(HEAD, 0.5 * length);
    const m = new T.Matrix4().compose(new T.Vector3(tip[0], tip[1], tip[2]),
      new T.Quaternion().setFromUnitVectors(new T.Vector3(UP.x, UP.y, UP.z), new T.Vector3(dir[0], dir[1], dir[2])),
      shown ? new T.Vector3(1, head, 1) : new T.Vector3(0, 0, 0));
    arrows.heads.setMatrixAt(i, m);
    arrows.heads.instanceMatrix.needsUpdate = true;
  }

  function buildCar(run, index) {
    const T = S.THREE, v = run.vehicle, color = COLORS[index % COLORS.length];
    const root = new T.Group(), body = new T.Group();
    root.rotation.order = "ZYX";
    body.rotation.order = "ZYX";
    root.add(body);
    const h = v.cg_height, L = v.length, W = v.width, H = v.height;
    const mid = (v.cg_to_front_axle - v.cg_to_rear_axle) / 2;  // the middle of the wheelbase, from the CG
    const clearance = Math.min(0.15, 0.5 * Math.min(v.tire_radius_front, v.tire_radius_rear));
    const belt = 0.62 * H;
    body.add(box([L, W, belt - clearance], [mid, 0, (clearance + belt) / 2 - h], material(color, 0.5), 0x222222));
    body.add(box([0.5 * L, 0.86 * W, H - belt], [mid - 0.06 * L, 0, (belt + H) / 2 - h],
                 material(0xbfd4ea, 0.35)));
    body.add(box([0.04, 0.8 * W, 0.12], [mid + L / 2, 0, belt - 0.15 - h], material(0xfff3bf, 1)));  // the front
    body.add(new T.Mesh(new T.SphereGeometry(0.07, 12, 8), material(0x111111, 1)));  // the CG
    const wheels = [];
    const corners = {fl: [v.cg_to_front_axle, v.track_front / 2, v.tire_radius_front],
                     fr: [v.cg_to_front_axle, -v.track_front / 2, v.tire_radius_front],
                     rl: [-v.cg_to_rear_axle, v.track_rear / 2, v.tire_radius_rear],
                     rr: [-v.cg_to_rear_axle, -v.track_rear / 2, v.tire_radius_rear]};
    for (const w of ["fl", "fr", "rl", "rr"]) {
      const [x, y, r] = corners[w];
      const steer = new T.Group(), spin = new T.Group();
      steer.position.set(x, y, r);
      steer.add(spin);
      const width = 0.65 * r;
      spin.add(new T.Mesh(new T.CylinderGeometry(r, r, width, 24), material(0x2b2b2b, 1)));
      spin.add(box([1.7 * r, width + 0.01, 0.08], [0, 0, 0], material(0xd0d0d0, 1)));  // a bar: the spin shows
      root.add(steer);
      wheels.push({name: w, steer: steer, spin: spin, contact: [x, y, 0.02]});
    }
    const arrows = forceArrows(8);
    root.add(arrows.lines, arrows.heads);
    const fz0 = ["fl", "fr", "rl", "rr"].reduce((s, w) => s + run.frames.values["fz_" + w][0], 0) / 4;
    return {run: run, root: root, body: body, wheels: wheels, arrows: arrows, color: color,
            forceScale: FORCE_LENGTH / Math.max(fz0, 100),
            h0: run.frames.values.z[0] - run.frames.values.road_height[0],
            roll0: run.frames.values.roll[0] - Math.atan(run.frames.values.road_bank[0]),
            pitch0: run.frames.values.pitch[0] + Math.atan(run.frames.values.road_grade[0])};
  }

  function ribbon(road) {
    const T = S.THREE, n = road.x.length, pos = [], index = [], stripes = [], edges = [];
    for (let i = 0; i < n; i++) {
      const c = Math.cos(road.heading[i]), s = Math.sin(road.heading[i]), half = road.width[i] / 2;
      pos.push(road.x[i] - s * half, road.y[i] + c * half, road.z[i] + road.bank[i] * half,
               road.x[i] + s * half, road.y[i] - c * half, road.z[i] - road.bank[i] * half);
      if (i > 0) index.push(2 * i - 2, 2 * i - 1, 2 * i, 2 * i - 1, 2 * i + 1, 2 * i);
    }
    const geo = new T.BufferGeometry();
    geo.setAttribute("position", new T.Float32BufferAttribute(pos, 3));
    geo.setIndex(index);
    geo.computeVertexNormals();
    const group = new T.Group();
    group.add(new T.Mesh(geo, new T.MeshBasicMaterial({color: ROAD_COLOR, side: T.DoubleSide})));
    let travelled = 0;
    for (let i = 0; i < n; i++) {
      if (i > 0) travelled += Math.hypot(road.x[i] - road.x[i - 1], road.y[i] - road.y[i - 1]);
      const p = pos.slice(6 * i, 6 * i + 6);
      if (i === 0 || travelled >= 5) { stripes.push(...p.slice(0, 3), ...p.slice(3)); travelled = 0; }  // every 5 m
      if (i > 0) edges.push(...pos.slice(6 * i - 6, 6 * i - 3), ...p.slice(0, 3), ...pos.slice(6 * i - 3, 6 * i),
                            ...p.slice(3));
    }
    for (const [points, color] of [[stripes, 0xdddddd], [edges, 0xffffff]]) {
      const g = new T.BufferGeometry();
      g.setAttribute("position", new T.Float32BufferAttribute(points.map((v, k) => k % 3 === 2 ? v + 0.01 : v), 3));
      group.add(new T.LineSegments(g, new T.LineBasicMaterial({color: color})));
    }
    return group;
  }

  function flatRoad(road) {
    const T = S.THREE, group = new T.Group();
    const w = road.x1 - road.x0, d = road.y1 - road.y0;
    const plane = new T.Mesh(new T.PlaneGeometry(w, d), new T.MeshBasicMaterial({color: ROAD_COLOR}));
    plane.position.set((road.x0 + road.x1) / 2, (road.y0 + road.y1) / 2, road.z);
    group.add(plane);
    const lines = [], z = road.z + 0.005;  // a 5-m grid on the plane, so that the motion shows
    for (let x = 5 * Math.ceil(road.x0 / 5); x <= road.x1; x += 5) lines.push(x, road.y0, z, x, road.y1, z);
    for (let y = 5 * Math.ceil(road.y0 / 5); y <= road.y1; y += 5) lines.push(road.x0, y, z, road.x1, y, z);
    const grid = new T.BufferGeometry();
    grid.setAttribute("position", new T.Float32BufferAttribute(lines, 3));
    group.add(new T.LineSegments(grid, new T.LineBasicMaterial({color: 0x8d9096})));
    return group;
  }

  function coneMeshes(cones) {
    const T = S.THREE, n = cones.x.length;
    const mesh = new T.InstancedMesh(new T.ConeGeometry(0.12, 0.45, 12).rotateX(Math.PI / 2),  // axis up (z)
                                     material(0xe8590c, 1), n);
    const m = new T.Matrix4();
    for (let i = 0; i < n; i++) mesh.setMatrixAt(i, m.makeTranslation(cones.x[i], cones.y[i], cones.z[i] + 0.225));
    mesh.computeBoundingSphere();
    return mesh;
  }

  function rebuild() {
    const T = S.THREE;
    if (S.world) S.scene.remove(S.world);
    S.world = new T.Group();
    S.scene.add(S.world);
    S.cars = [];
    const drawnRoads = new Set();
    S.runs.forEach((run, i) => {
      const key = JSON.stringify(run.road) + JSON.stringify(run.cones);
      if (!drawnRoads.has(key)) {  // two runs on the same road draw it once
        drawnRoads.add(key);
        S.world.add(run.road.kind === "flat" ? flatRoad(run.road) : ribbon(run.road));
        if (run.cones) S.world.add(coneMeshes(run.cones));
      }
      const car = buildCar(run, i);
      S.world.add(car.root);
      S.cars.push(car);
    });
    S.t0 = S.runs.length ? Math.min(...S.runs.map(r => r.frames.start)) : 0;
    S.t1 = S.runs.length ? Math.max(...S.runs.map(runEnd)) : 0;
    S.time = Math.min(Math.max(S.time, S.t0), S.t1);
    S.fixedEye = fixedEye();
    S.dirty = true;
    updateUi();
  }

  function fixedEye() {
    if (!S.runs.length) return null;
    const v = S.runs[0].frames.values;
    const x0 = Math.min(...v.x), x1 = Math.max(...v.x), y0 = Math.min(...v.y), y1 = Math.max(...v.y);
    const extent = Math.max(x1 - x0, y1 - y0);
    const away = Math.min(Math.max(0.15 * extent, 12), 30);
    const z = Math.max(...v.road_height);
    return [(x0 + x1) / 2, y0 - away, z + 0.3 * away];  // beside the middle of the path, on its right
  }

  function pose(car, t) {
    const r = car.run, k = S.exaggeration;
    const at = name => sample(r, name, t);
    const bank = Math.atan(at("road_bank")), grade = -Math.atan(at("road_grade"));
    car.root.position.set(at("x"), at("y"), at("road_height"));
    car.root.rotation.set(bank, grade, at("yaw"));
    const h = at("z") - at("road_height");
    car.body.position.set(0, 0, car.h0 + k * (h - car.h0));
    car.body.rotation.set(car.roll0 + k * (at("roll") - bank - car.roll0),
                          car.pitch0 + k * (at("pitch") - grade - car.pitch0), 0);
    for (const w of car.wheels) {
      w.steer.rotation.z = at("steer_angle_" + w.name);
      w.steer.position.z = at("unsprung_z_" + w.name);
      w.spin.rotation.y = at("spin_angle_" + w.name);
    }
    car.wheels.forEach((w, i) => {
      const delta = at("steer_angle_" + w.name), fx = at("fx_" + w.name), fy = at("fy_" + w.name);
      const fz = at("fz_" + w.name), c = Math.cos(delta), s = Math.sin(delta);
      const hx = fx * c - fy * s, hy = fx * s + fy * c, size = Math.hypot(hx, hy);  // wheel axes to the road frame
      setArrow(car.arrows, 2 * i, w.contact, size > 0 ? [hx / size, hy / size, 0] : [1, 0, 0],
               S.forces && size > 1 ? size * car.forceScale : 0);
      setArrow(car.arrows, 2 * i + 1, w.contact, [0, 0, fz < 0 ? -1 : 1],
               S.forces && Math.abs(fz) > 1 ? Math.abs(fz) * car.forceScale : 0);
    });
  }

  function aim() {
    const car = S.cars[0];
    if (!car) {
      S.camera.position.set(-10, -10, 8);
      S.camera.lookAt(0, 0, 0);
      return;
    }
    const p = car.root.position, yaw = car.root.rotation.z;
    if (S.cameraMode === "chase") {
      const back = 3 + 1.5 * car.run.vehicle.length;
      S.camera.position.set(p.x - back * Math.cos(yaw), p.y - back * Math.sin(yaw), p.z + 3.6);
    } else {
      S.camera.position.set(S.fixedEye[0], S.fixedEye[1], S.fixedEye[2]);
    }
    // the fixed camera zooms as the car goes away (about 14 m of scene across the view), the chase camera does not
    const far = Math.hypot(p.x - S.camera.position.x, p.y - S.camera.position.y, p.z - S.camera.position.z);
    const fov = S.cameraMode === "chase" ? 45 : Math.min(45, Math.max(6, 2 * Math.atan(7 / far) * 180 / Math.PI));
    if (Math.abs(S.camera.fov - fov) > 1e-3) { S.camera.fov = fov; S.camera.updateProjectionMatrix(); }
    S.camera.lookAt(p.x, p.y, p.z + 0.6);
  }

  // -- the loop ---------------------------------------------------------------------------------------

  // The view's width comes from a ResizeObserver (reading it in every frame would force a layout of the page)
  function observe(view) {
    if (S.observed === view) return;
    if (S.resizeObserver) S.resizeObserver.disconnect();
    S.resizeObserver = new ResizeObserver(entries => { S.viewWidth = entries[0].contentRect.width; S.dirty = true; });
    S.resizeObserver.observe(view);
    S.observed = view;
  }

  function visibleView() {
    const c = S.renderer && S.renderer.domElement;
    return c && c.isConnected && S.viewWidth > 0;  // a screen not shown is not in the page (dcc.Tabs)
  }

  function mount() {
    const view = document.getElementById("anim-view"), controls = document.getElementById("anim-controls");
    if (controls && S.ui && S.ui.root.parentNode !== controls) controls.appendChild(S.ui.root);
    if (view && S.renderer && S.renderer.domElement.parentNode !== view) {
      view.appendChild(S.renderer.domElement);
      observe(view);
      S.dirty = true;
    }
    if (view && S.error && !view.querySelector(".anim-error")) {
      const div = document.createElement("div");
      div.className = "note note-error anim-error";
      div.id = "anim-error";
      div.textContent = S.error;
      view.appendChild(div);
    }
    const legend = document.getElementById("anim-legend");
    if (legend && legend.dataset.drawn !== String(S.runs.length) + S.runs.map(r => r.id).join()) drawLegend(legend);
  }

  function resize() {
    const w = Math.max(200, Math.min(VIEW_WIDTH, Math.floor(S.viewWidth))), h = VIEW_HEIGHT;
    const scale = S.playing ? S.scale : 1;  // a still picture is drawn at full resolution
    if (S.size !== `${w}x${h}` || S.renderer.getPixelRatio() !== scale) {
      S.size = `${w}x${h}`;
      S.renderer.setPixelRatio(scale);
      S.renderer.setSize(w, h);  // CSS size w x h; the drawing buffer w x h times the render scale
      S.camera.aspect = w / h;
      S.camera.updateProjectionMatrix();
      S.dirty = true;
    }
  }

  // The render scale follows the frame rate while playing: a browser without a GPU (software WebGL) fills
  // every pixel on the CPU, so where frames come slower than MIN_FPS the view draws fewer pixels (and
  // more again where there is time to spare). The scale in use is shown under the view.
  function adapt(ts) {
    if (!S.playing) { S.window = null; return; }
    if (!S.window) { S.window = {start: ts, frames: 0}; return; }
    S.window.frames += 1;
    const seconds = (ts - S.window.start) / 1000;
    if (seconds < ADAPT_S) return;
    const fps = S.window.frames / seconds;
    S.fps = fps;
    const k = SCALES.indexOf(S.scale);
    if (fps < MIN_FPS && k < SCALES.length - 1) S.scale = SCALES[k + 1];
    else if (fps > 1.8 * MIN_FPS && k > 0) S.scale = SCALES[k - 1];
    S.window = {start: ts, frames: 0};
    showScale();
  }

  function showScale() {
    const text = document.getElementById("anim-scale");
    if (text) text.textContent = (S.fps ? `${S.fps.toFixed(0)} frames/s` : "") +
      (S.scale < 1 ? `, drawn at ${Math.round(100 * S.scale)} % resolution to keep ${MIN_FPS} frames/s` : "");
  }

  function tick(ts) {
    requestAnimationFrame(tick);
    mount();
    if (!S.renderer) return;
    const dt = S.lastTs === null ? 0 : Math.min((ts - S.lastTs) / 1000, 0.1);
    S.lastTs = ts;
    if (S.playing && S.runs.length) {
      S.time += dt * S.speed;
      if (S.time >= S.t1) { S.time = S.t1; setPlaying(false); }
      S.dirty = true;
      writeCursor(false);
      if (ts - S.lastReadout >= READOUT_MS || !S.playing) { S.lastReadout = ts; updateTime(); }
    } else if (S.cursorPending) {
      writeCursor(false);
    }
    drawPlotCursors(ts);
    if (!visibleView()) return;
    adapt(ts);
    resize();
    if (!S.dirty) return;
    for (const car of S.cars) pose(car, S.time);
    aim();
    S.renderer.render(S.scene, S.camera);
    S.frames += 1;
    S.dirty = false;
  }

  // -- the controls -----------------------------------------------------------------------------------

  function el(tag, attrs, children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "text") e.textContent = v; else e.setAttribute(k, v);
    }
    for (const c of children || []) e.appendChild(c);
    return e;
  }

  function select(id, options, value) {
    const s = el("select", {id: id});
    for (const [v, label] of options) s.appendChild(el("option", {value: String(v), text: label}));
    s.value = String(value);
    return s;
  }

  function buildUi() {
    const play = el("button", {id: "anim-play", type: "button", "aria-pressed": "false", text: "Play"});
    const slider = el("input", {id: "anim-time", type: "range", min: "0", max: "0", step: "0.001", value: "0"});
    const readout = el("output", {id: "anim-time-text", for: "anim-time", text: "t = 0.00 s"});
    const speed = select("anim-speed", SPEEDS.map(s => [s, s + "×"]), 1);
    const exaggeration = select("anim-exaggeration", EXAGGERATIONS.map(s => [s, s + "×"]), 1);
    const camera = select("anim-camera", CAMERAS, "chase");
    const forces = el("input", {id: "anim-forces", type: "checkbox", checked: "checked"});
    const root = el("div", {class: "toolbar anim-toolbar", role: "group", "aria-label": "3-D view controls"}, [
      play,
      el("label", {for: "anim-time", text: "time"}), slider, readout,
      el("label", {for: "anim-speed", text: "speed"}), speed,
      el("label", {for: "anim-exaggeration", text: "exaggeration of roll, pitch, heave"}), exaggeration,
      el("label", {for: "anim-camera", text: "camera"}), camera,
      el("span", {}, [forces, el("label", {for: "anim-forces", text: " tire forces"})]),
      el("output", {id: "anim-scale", class: "muted"}),
      el("span", {class: "muted", text: "keys in the view: space play/pause, ← → one frame (shift: 1 s), " +
                                         "Home/End, c camera, f forces"}),
    ]);
    play.addEventListener("click", () => setPlaying(!S.playing));
    slider.addEventListener("input", () => { seek(parseFloat(slider.value)); writeCursor(false); });
    speed.addEventListener("change", () => { S.speed = parseFloat(speed.value); });
    exaggeration.addEventListener("change", () => { S.exaggeration = parseFloat(exaggeration.value); S.dirty = true; });
    camera.addEventListener("change", () => { S.cameraMode = camera.value; S.dirty = true; });
    forces.addEventListener("change", () => { S.forces = forces.checked; S.dirty = true; });
    return {root, play, slider, readout, speed, exaggeration, camera, forces};
  }

  function onKey(e) {
    if (!S.runs.length) return;
    const step = e.shiftKey ? 1 : S.runs[0].frames.step;
    const keys = {" ": () => setPlaying(!S.playing), "k": () => setPlaying(!S.playing),
                  "ArrowRight": () => seek(S.time + step), "ArrowLeft": () => seek(S.time - step),
                  "Home": () => seek(S.t0), "End": () => seek(S.t1),
                  "c": () => { S.ui.camera.value = S.cameraMode = S.cameraMode === "chase" ? "fixed" : "chase";
                               S.dirty = true; },
                  "f": () => { S.ui.forces.checked = S.forces = !S.forces; S.dirty = true; }};
    const act = keys[e.key];
    if (!act) return;
    e.preventDefault();
    act();
    if (e.key.startsWith("Arrow") || e.key === "Home" || e.key === "End") writeCursor(true);
  }

  function updateUi() {
    const ui = S.ui, none = !S.runs.length;
    for (const c of [ui.play, ui.slider, ui.speed, ui.exaggeration, ui.camera, ui.forces]) c.disabled = none;
    ui.slider.min = String(S.t0);
    ui.slider.max = String(S.t1);
    ui.slider.step = none ? "0.001" : String(S.runs[0].frames.step);
    updateTime();
  }

  function updateTime() {
    S.ui.slider.value = String(S.time);
    S.ui.readout.textContent = `t = ${S.time.toFixed(2)} s of ${S.t1.toFixed(2)} s`;
  }

  function drawLegend(legend) {
    legend.textContent = "";
    legend.dataset.drawn = String(S.runs.length) + S.runs.map(r => r.id).join();
    S.runs.forEach((run, i) => {
      const item = el("span", {class: "anim-legend-item", "data-run": run.id}, [
        el("span", {class: "anim-swatch", style: `background:${COLORS[i % COLORS.length]}`}),
        document.createTextNode(`car ${i + 1}: ${run.label}` + (run.stop_reason !== "end" ?
          ` (stopped: ${run.stop_reason})` : "")),
      ]);
      legend.appendChild(item);
    });
    if (S.runs.length) {
      legend.appendChild(el("span", {class: "muted", text: "arrows: tire force in the road plane (red) and " +
        "vertical load (green), " + FORCE_LENGTH + " m for the static wheel load"}));
    }
  }

  function setPlaying(on) {
    if (on && S.time >= S.t1) S.time = S.t0;  // play again from the start
    S.playing = on && S.runs.length > 0;
    S.ui.play.textContent = S.playing ? "Pause" : "Play";
    S.ui.play.setAttribute("aria-pressed", String(S.playing));
    if (!S.playing) { writeCursor(true); S.dirty = true; }  // redrawn at full resolution
  }

  function seek(t) {
    if (!S.runs.length || !isFinite(t)) return;
    S.time = Math.min(Math.max(t, S.t0), S.t1);
    for (const car of S.cars) pose(car, S.time);  // at once: what the page asks of the cars is their pose at t
    S.dirty = true;
    updateTime();
  }

  // -- start ------------------------------------------------------------------------------------------

  function setup(THREE) {
    S.THREE = THREE;
    S.ui = buildUi();
    const canvas = document.createElement("canvas");
    canvas.id = "anim-canvas";
    canvas.tabIndex = 0;
    canvas.setAttribute("role", "img");
    canvas.setAttribute("aria-label", "3-D view of the run: focus it to use the keys listed above");
    canvas.addEventListener("keydown", onKey);
    try {
      S.renderer = new THREE.WebGLRenderer({canvas: canvas, antialias: false, powerPreference: "high-performance"});
    } catch (err) {
      S.error = "The 3-D view needs WebGL, which this browser does not provide (" + err.message + ").";
      return;
    }
    const gl = S.renderer.getContext(), info = gl.getExtension("WEBGL_debug_renderer_info");
    S.glInfo = {webgl2: S.renderer.capabilities.isWebGL2,
                renderer: info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER)};
    S.scene = new THREE.Scene();
    S.scene.background = new THREE.Color(0xdfe8f1);
    S.scene.fog = new THREE.Fog(0xdfe8f1, 90, 400);  // the far road fades into the sky
    S.scene.add(new THREE.HemisphereLight(0xffffff, 0x80848a, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(-30, -50, 80);
    S.scene.add(sun);
    S.camera = new THREE.PerspectiveCamera(45, 2, 0.1, 3000);
    S.camera.up.set(0, 0, 1);  // z up, as the run's axes
    if (S.pending) load(S.pending); else rebuild();
    S.pending = null;
    requestAnimationFrame(tick);
  }

  function load(data) {
    const runs = Array.isArray(data) ? data.filter(r => r && r.frames && r.frames.count > 0) : [];
    if (!S.THREE || !S.renderer) { S.pending = runs; return; }
    if (S.playing) setPlaying(false);
    S.runs = runs;
    rebuild();
  }

  import(THREE_URL).then(setup).catch(err => {
    S.error = "The 3-D library (three.js) could not be loaded from the app: " + err.message;
    requestAnimationFrame(function wait() { mount(); if (!document.getElementById("anim-error")) requestAnimationFrame(wait); });
  });

  // what the page and the tests can ask
  window.vdlabAnim = {
    load: load, seek: seek, play: setPlaying,
    state: () => ({time: S.time, start: S.t0, end: S.t1, playing: S.playing, speed: S.speed,
                   exaggeration: S.exaggeration, camera: S.cameraMode, forces: S.forces, frames: S.frames,
                   gl: S.glInfo, error: S.error, scale: S.scale, fps: S.fps,
                   cars: S.cars.map(c => ({id: c.run.id, x: c.root.position.x, y: c.root.position.y,
                                           z: c.root.position.z, yaw: c.root.rotation.z,
                                           roll: c.body.rotation.x, pitch: c.body.rotation.y,
                                           heave: c.body.position.z,
                                           arrows: c.arrows.visible.filter(v => v).length}))}),
  };

  window.dash_clientside = Object.assign({}, window.dash_clientside, {vdlab_anim: {
    load: function (data) {
      load(data);
      return {runs: Array.isArray(data) ? data.length : 0};
    },
    cursor_from_plot: function () {
      const dc = window.dash_clientside, fired = (dc.callback_context && dc.callback_context.triggered) || [];
      for (const f of fired) {
        const p = f.value && f.value.points && f.value.points[0];
        if (p && typeof p.x === "number" && isFinite(p.x)) return {t: p.x, source: "plot"};
      }
      return dc.no_update;
    },
    follow_cursor: function (cursor) {
      if (cursor && cursor.source === "plot") seek(cursor.t);
      return window.dash_clientside.no_update;
    },
  }});
})();
